"""The small tables eostool ships in ``tables/``, all made by eostool itself: ``make tables``.

``python tables/make_tables.py`` regenerates them (Tillotson materials tabulated on (rho, T) grids as SWIFT
custom tables, an HM80-style resampling of one, their HDF5 versions, and ``tables/README.md``);
``--check`` regenerates them in a temporary directory and compares byte for byte with what is there.
Everything is deterministic: fixed grids and a fixed version_date, no timestamps.
"""

from __future__ import annotations

import argparse
import filecmp
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from eostool.api import material as load_material
from eostool.convert.core import ConvertOptions, read_source, tabulate_material, write_converted
from eostool.convert.tabulate import parse_grid
from eostool.files import atomic_path

REPO = Path(__file__).resolve().parent.parent
TABLES = REPO / "tables"
#: SWIFT does not check a custom table's version_date; a fixed one keeps the files reproducible.
VERSION_DATE = 20250101
#: Files in tables/ that are not generated (the fetch manifest, the scripts); --check leaves them alone.
NOT_GENERATED = ("manifest.json", "make_tables.py", "demo.py", "__pycache__")

#: (rho grid kg/m^3, T grid K) per Tillotson material: 0.1 to 4 times the reference density.
TILLOTSON_GRIDS = {
    "Til_iron": ("780:31200:40", "100:1e5:32"),
    "Til_granite": ("270:10800:40", "100:1e5:32"),
    "Til_basalt": ("270:10800:40", "100:1e5:32"),
    "Til_water": ("100:4000:40", "100:1e5:32"),
}
#: The HM80-style resampling: Til_water's custom table standing in for SWIFT's HM80_ice slot.
HM80_SOURCE, HM80_MATERIAL = "Til_water", "HM80_ice"
HM80_RHO_GRID, HM80_U_GRID = "100:1000:50", "5e5:4e8:50"


@dataclass(frozen=True)
class Bundled:
    """One generated file: its name, what it is, the ``eostool`` command that makes it, and how."""

    name: str
    description: str
    command: str
    make: Callable[[Path], None]


def _custom(name: str) -> Bundled:
    rho_grid, T_grid = TILLOTSON_GRIDS[name]
    filename = f"{name}_custom.txt"

    def make(out_dir: Path) -> None:
        options = ConvertOptions(to="swift", force=True)
        tabulate_material(
            load_material(name),
            out_dir / filename,
            options,
            rho_T=(parse_grid(rho_grid, name="rho_grid"), parse_grid(T_grid, name="T_grid")),
            version_date=VERSION_DATE,
        )

    rho_lo, rho_hi, n_rho = rho_grid.split(":")
    T_lo, T_hi, n_T = T_grid.split(":")
    return Bundled(
        filename,
        f"{name} (Tillotson) on a (rho, T) grid of {int(n_rho) + 1} x {int(n_T) + 1} nodes, "
        f"counting the zero first node of each grid: rho 0 then {n_rho} nodes from {rho_lo} to "
        f"{rho_hi} kg/m^3, T 0 then {n_T} nodes from {T_lo} to {T_hi} K, both log-spaced. It holds "
        "u(rho, T), P(rho, T), c(rho, u) and s = 0 (Tillotson has no entropy). Load it in SWIFT "
        "as a custom table (custom_0..9, IDs 900-909).",
        f"eostool convert {name} --to swift --rho-grid {rho_grid} --T-grid {T_grid} "
        f"--version-date {VERSION_DATE} -o tables/{filename}",
        make,
    )


def _converted(
    source: str, filename: str, to: str, description: str, extra: str = "", **options: object
) -> Bundled:
    def make(out_dir: Path) -> None:
        table, _ = read_source(out_dir / source)
        if "source" in table.meta:  # as `eostool convert tables/...` run in the repo records it
            table.meta["source"] = f"tables/{source}"
        write_converted(table, out_dir / filename, ConvertOptions(to=to, force=True, **options))  # type: ignore[arg-type]

    command = f"eostool convert tables/{source} --to {to}{extra} -o tables/{filename}"
    return Bundled(filename, description, command, make)


def _hm80() -> Bundled:
    source = f"{HM80_SOURCE}_custom.txt"
    lo_rho, hi_rho, n_rho = HM80_RHO_GRID.split(":")
    lo_u, hi_u, n_u = HM80_U_GRID.split(":")
    return _converted(
        source,
        f"{HM80_SOURCE}_hm80.txt",
        "hm80",
        f"{source} resampled through SWIFT's SESAME look-ups onto a uniform (ln rho, ln u) grid of "
        f"{n_rho} x {n_u} nodes (rho {lo_rho}:{hi_rho} kg/m^3, u {lo_u}:{hi_u} J/kg): P(rho, u) and "
        f"T(rho, u), as an HM80-style table for SWIFT's {HM80_MATERIAL} slot (its sound speed rule).",
        f" --rho-grid {HM80_RHO_GRID} --u-grid {HM80_U_GRID} --hm80-material {HM80_MATERIAL}",
        rho_grid=(float(lo_rho), float(hi_rho), int(n_rho)),
        u_grid=(float(lo_u), float(hi_u), int(n_u)),
        hm80_material=HM80_MATERIAL,
    )


def bundled_tables() -> list[Bundled]:
    """Every generated file, in the order they are made (sources before what is made from them)."""
    entries = [_custom(name) for name in TILLOTSON_GRIDS]
    entries.append(_hm80())
    texts = [e.name for e in entries]
    for text in texts:
        h5 = text.removesuffix(".txt") + ".h5"
        entries.append(
            _converted(
                text,
                h5,
                "hdf5",
                f"{text} in eostool's HDF5 layout "
                "(docs/formats.md); converts back to the same text byte for byte.",
            )
        )
    return entries


def readme(entries: list[Bundled]) -> str:
    """``tables/README.md``: what each file is and the command that made it."""
    lines = [
        "# tables/: small tables eostool generates",
        "",
        "Every file here except `manifest.json` is made by eostool itself and regenerated, byte for "
        "byte, by `make tables` (`python tables/make_tables.py`); `python tables/make_tables.py --check` "
        "verifies that they are up to date. They are small enough to ship and feed `make demo` and "
        "the plot gallery. Units are SI (kg/m^3, K, J/kg, Pa, m/s, J/K/kg); the version_date of each "
        f"table is fixed at {VERSION_DATE} so that the files are reproducible (SWIFT does not check it "
        "for custom tables; the HM80-style table carries the date SWIFT demands of HM80 files).",
        "",
        "`manifest.json` is the fetch manifest (the published tables `eostool fetch` downloads).",
        "",
        "| file | what it is | command that made it |",
        "|---|---|---|",
    ]
    for entry in entries:
        lines.append(f"| `{entry.name}` | {entry.description} | `{entry.command}` |")
    lines.append("")
    return "\n".join(lines)


def generate(out_dir: str | Path) -> list[Path]:
    """Write every bundled file into ``out_dir``; return their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    entries = bundled_tables()
    for entry in entries:
        entry.make(out_dir)
    with atomic_path(out_dir / "README.md", force=True) as tmp:
        tmp.write_text(readme(entries), encoding="utf-8")
    return [out_dir / e.name for e in entries] + [out_dir / "README.md"]


def check(tables_dir: str | Path = TABLES) -> list[str]:
    """Regenerate in a temporary directory; return one message per file that is missing, differs, or
    sits in ``tables_dir`` without being generated (other than the fetch manifest)."""
    tables_dir = Path(tables_dir)
    problems = []
    with tempfile.TemporaryDirectory(prefix="eostool-bundled-") as tmp:
        generated = generate(tmp)
        for fresh in generated:
            there = tables_dir / fresh.name
            if not there.exists():
                problems.append(f"{there} is missing")
            elif not filecmp.cmp(fresh, there, shallow=False):
                problems.append(f"{there} differs from what eostool generates now")
    names = {p.name for p in generated} | set(NOT_GENERATED)
    if tables_dir.is_dir():
        problems += [
            f"{p} is not made by tables/make_tables.py (remove it, or add it to tables/make_tables.py)"
            for p in sorted(tables_dir.iterdir())
            if p.is_file() and p.name not in names
        ]
    return problems


def main(argv: list[str] | None = None) -> int:
    """``python tables/make_tables.py [--check] [--out DIR]``."""
    parser = argparse.ArgumentParser(prog="python tables/make_tables.py", description=__doc__.split("\n")[0])
    parser.add_argument(
        "--check", action="store_true", help="regenerate in a temporary directory and compare with DIR"
    )
    parser.add_argument(
        "--out", type=Path, default=TABLES, help="the tables directory (default: %(default)s)"
    )
    args = parser.parse_args(argv)
    if args.check:
        problems = check(args.out)
        for problem in problems:
            print(f"make_tables: {problem}", file=sys.stderr)
        if problems:
            print("make_tables: run `make tables` to regenerate", file=sys.stderr)
            return 1
        print(f"make_tables: {args.out} is up to date", file=sys.stderr)
        return 0
    for path in generate(args.out):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
