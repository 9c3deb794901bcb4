"""``eostool plot findings`` on an ANEOS table: CPU time and peak memory of the whole command, best of 3
(issue 23: under 3 s and 300 MB; before the draw-time images it took 6.9-8.4 s and 430-530 MB, then
2.8-4.1 s and 240-250 MB; 2.5-3.0 s and 207-215 MB since, measured on a 2-core machine shared with
other work, whose load moves CPU times by 20-30 %).

eostool's bytecode is compiled first (as ``bench_bulk`` does): a real install has it, while a sandbox
with ``PYTHONDONTWRITEBYTECODE`` would otherwise compile every module from source on every run (about
0.5 s CPU that no user sees). The command runs once untimed first, so the table's cached copy exists.
"""

from __future__ import annotations

import compileall
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from common import REPO, real_table

TARGET_CPU_S, TARGET_MB = 3.0, 300.0
REPEATS = 3


def _compile_eostool() -> None:
    compileall.compile_dir(REPO / "eostool", quiet=1)


def _run(command: list[str], env: dict[str, str]) -> tuple[float, float]:
    """CPU time (s, user + system) and peak resident set (MB) of one command, from wait4."""
    process = subprocess.Popen(command, env=env, cwd=REPO)  # -m imports from the cwd first: this repo's
    _, status, usage = os.wait4(process.pid, 0)
    process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode != 0:
        raise subprocess.CalledProcessError(process.returncode, command)
    return usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024


def bench_plot_findings_aneos() -> list[tuple[str, float, str]]:
    rows = []
    _compile_eostool()
    env = dict(os.environ, PYTHONPATH=str(REPO))
    for name in ("ANEOS_iron_S20", "ANEOS_forsterite_S19"):
        table = real_table(f"swift/{name}.txt.gz")
        if table is None:
            continue
        with tempfile.TemporaryDirectory() as folder:
            out = Path(folder) / "f.png"
            command = [sys.executable, "-m", "eostool", "-q", "plot", "findings", str(table), "-o", str(out)]
            runs = [_run([*command, "--force"], env) for _ in range(1 + REPEATS)][1:]
        cpu, peak = min(r[0] for r in runs), min(r[1] for r in runs)
        rows.append(
            (f"plot findings {name}: CPU time, best of {REPEATS} (target < {TARGET_CPU_S:g})", cpu, "s")
        )
        rows.append(
            (f"plot findings {name}: peak memory, best of {REPEATS} (target < {TARGET_MB:g})", peak, "MB")
        )
    return rows


if __name__ == "__main__":
    for label, value, unit in bench_plot_findings_aneos():
        print(f"{label}: {value:.2f} {unit}")
