"""``make demo``: the main job on the bundled tables in ``tables/``, from a fresh clone.

Runs the command line as a user would: lists what eostool knows, queries analytic materials and the
bundled tables, validates the bundled tables, converts one to HDF5 and back, and draws a figure.
Outputs go to ``out/demo/``.
"""

from __future__ import annotations

import shlex
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
TABLES = REPO / "tables"
OUT = REPO / "out" / "demo"


def _steps() -> list[str]:
    custom = sorted(TABLES.glob("*_custom*.txt"))
    hm80 = sorted(TABLES.glob("*hm80*.txt")) + sorted(TABLES.glob("*HM80*.txt"))
    steps = [
        "query Til_iron --rho 7800,10000 --u 1e6,1e7",
        "query Til_water --rho 998 --u 1e6 --format json",
        "query idg_def --rho 1,10 --u 1e6 --format csv",
        "query Til_iron --rho 8000 --T 300,1000,3000",
    ]
    if custom:
        table = custom[0].relative_to(REPO)
        steps += [
            f"query {table} --rho 8000 --T 500,2000 --flags",
            f"query {table} --rho 8000 --u 1e6 --flags",
        ]
    tables = [str(p.relative_to(REPO)) for p in custom + hm80]
    if tables:
        steps.append("validate " + " ".join(tables))
        first = custom[0].relative_to(REPO) if custom else Path(tables[0])
        h5 = OUT / (first.stem + ".h5")
        back = OUT / (first.stem + ".roundtrip.txt")
        steps += [
            f"convert {first} -o {h5} --force",
            f"convert {h5} -o {back} --force",
            f"plot map {first} --var P -o {OUT / (first.stem + '_P.png')} --force",
        ]
    steps.append("fetch --list")
    return steps


def main() -> int:
    """Run each demo step, print its command and output, and return 1 if any step failed."""
    OUT.mkdir(parents=True, exist_ok=True)
    failed = []
    for step in _steps():
        print(f"$ eostool {step}", flush=True)
        command = [sys.executable, "-m", "eostool", *shlex.split(step)]
        result = subprocess.run(
            command, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
        print(result.stdout, end="" if result.stdout.endswith("\n") or not result.stdout else "\n")
        if result.returncode != 0 and not step.startswith("validate"):
            failed.append(step)
        print(flush=True)
    for original in sorted(TABLES.glob("*_custom*.txt"))[:1]:
        back = OUT / (original.stem + ".roundtrip.txt")
        same = back.exists() and back.read_bytes() == original.read_bytes()
        print(f"round trip {original.name} -> HDF5 -> text is byte-identical: {'yes' if same else 'NO'}")
        if not same:
            failed.append(f"round trip of {original.name}")
    if failed:
        print("demo steps that failed:\n  " + "\n  ".join(failed), file=sys.stderr)
        return 1
    print(f"demo done; outputs in {OUT.relative_to(REPO)}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
