"""Start-up: the wall time of a one-point ``eostool query`` of each family beside ``python -c "import
numpy"``, best of ``REPEATS`` alternated runs, from compiled bytecode as an installed eostool starts
(bench_bulk's ``cli_env``). The issue's target: within 0.15 s of ``import numpy``. Families whose
table is absent are left out. The compiled kernels are never loaded for one point.
"""

from __future__ import annotations

import subprocess
import sys
import time

from bench_bulk import _compile_eostool, cli_env
from common import real_table

REPEATS = 7
QUERIES = (
    ("Til_iron", None, ["Til_iron", "--rho", "7800", "--u", "1e6"]),
    ("idg_def", None, ["idg_def", "--rho", "1", "--u", "1e6"]),
    ("HM80_rock", "swift/HM80_rock.txt", ["HM80_rock", "--rho", "3000", "--u", "1e6"]),
    ("ANEOS_iron", "swift/ANEOS_iron_S20.txt.gz", ["ANEOS_iron", "--rho", "7800", "--u", "1e6"]),
)


def _wall(command: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(command, env=cli_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - start


def bench_startup() -> list[tuple[str, float, str]]:
    """Rows: the best wall time of ``import numpy`` and of each one-point query, and the difference."""
    _compile_eostool()
    commands = {"import numpy": [sys.executable, "-c", "import numpy"]}
    for label, table, args in QUERIES:
        extra = []
        if table is not None:
            path = real_table(table)
            if path is None:
                continue
            extra = ["--table", str(path)]
        commands[label] = [sys.executable, "-m", "eostool", "query", *args, *extra]
    for command in commands.values():  # warm up: caches (cold curve, tables) and the file system
        _wall(command)
    best = dict.fromkeys(commands, float("inf"))
    for _ in range(REPEATS):
        for label, command in commands.items():
            best[label] = min(best[label], _wall(command))
    rows = [("python -c 'import numpy'", best.pop("import numpy"), "s")]
    for label, seconds in best.items():
        rows.append((f"eostool query {label}, one point", seconds, "s"))
        rows.append((f"eostool query {label}, one point, beyond import numpy", seconds - rows[0][1], "s"))
    return rows


if __name__ == "__main__":
    for label, value, unit in bench_startup():
        print(f"{label:<60} {value:10.4g} {unit}", flush=True)
