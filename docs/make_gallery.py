"""``make gallery`` (and ``make docs``): draw one figure of each ``eostool plot`` kind from ``tables/``.

Each figure is drawn by running the command shown beside it in ``docs/gallery.md``, through the
command line itself (in process), so the page shows exactly what a user types. The tables come from
``make tables`` (``python tables/make_tables.py``). Figures go to ``docs/gallery/*.png`` at 100 dpi.
"""

from __future__ import annotations

import shlex
import sys
from dataclasses import dataclass
from pathlib import Path

from click.testing import CliRunner

from eostool.cli.main import cli

REPO = Path(__file__).resolve().parent.parent
DOCS = REPO / "docs"
GALLERY = DOCS / "gallery"
PAGE = DOCS / "gallery.md"
NEEDED = (
    "Til_iron_custom.txt",
    "Til_granite_custom.txt",
    "Til_basalt_custom.txt",
    "Til_water_custom.txt",
    "Til_water_hm80.txt",
)


@dataclass(frozen=True)
class Entry:
    """One figure: its file name, a heading, what it shows, and the ``eostool plot`` arguments."""

    name: str
    heading: str
    text: str
    args: str

    @property
    def command(self) -> str:
        return f"eostool plot {self.args} -o docs/gallery/{self.name}"


ENTRIES = (
    Entry(
        "map.png",
        "map: a table's own values over (rho, T)",
        "Pressure of the bundled Tillotson iron table at its own nodes (the rho = 0 row and the "
        "T = 0 column are off the log axes), with contours at 1, 10, 100 and 1000 GPa. The dark "
        "block is Tillotson's floor P_min = 0.01 Pa in cold, expanded states. Cells with P <= 0 "
        "would be grey, with a legend entry of their own: a log colour scale cannot show them, "
        "and they are not left blank.",
        "map tables/Til_iron_custom.txt --var P --levels 1e9,1e10,1e11,1e12",
    ),
    Entry(
        "map_rho_u.png",
        "map: evaluated over (rho, u), with the table's extent",
        "Temperature from SWIFT's SESAME-style look-up of the same table, over (rho, u), in a "
        "window that reaches past the table on purpose. The dashed outline is the table's grid "
        "(its lowest and highest isotherms); outside it the values are the look-up's "
        "extrapolation. Grey is T <= 0 (u below the cold curve); the arrows on the colour bar say "
        "that a few extrapolated values lie beyond its range and take its end colours.",
        "map tables/Til_iron_custom.txt --var T --rho-range 300:6e4 --u-range 1e4:3e9",
    ),
    Entry(
        "isotherms.png",
        "isotherms: P against rho at table temperatures",
        "Pressure of the Tillotson granite table along five of its temperatures; circles are the "
        "table's nodes and colour rises with T. Below the reference density the cold isotherms "
        "drop to the P_min floor. (Where a curve reaches zero or below, the value axis turns "
        "symmetric-logarithmic, with a line at zero.)",
        "isotherms tables/Til_granite_custom.txt --var P",
    ),
    Entry(
        "compare.png",
        "compare: two tables on the same axes",
        "Granite (solid, circles at its nodes) and basalt (dashed, squares) at the same "
        "temperatures. 1e4 K is not a node of either table, so those curves are interpolated by "
        "the look-up and carry no markers.",
        "compare tables/Til_granite_custom.txt tables/Til_basalt_custom.txt --T 100,1e4,1e5",
    ),
    Entry(
        "compare_difference.png",
        "compare: relative difference on a common grid",
        "How far SWIFT's look-up of the bundled water table (B) strays from the Tillotson model it "
        "was tabulated from (A): (B - A)/|A| of P on a log grid over the table's extent in "
        "(rho, u). White is agreement, red the table above the model, blue below; the title "
        "gives the median and the largest difference.",
        "compare Til_water tables/Til_water_custom.txt --mode difference --var P",
    ),
    Entry(
        "findings.png",
        "findings: where `eostool validate` flags the table",
        "The iron table's P in grey, with each grid point that a check flags marked by that "
        "check (the commonest underneath in small markers, the rarest on top). The legend gives "
        "each check's severity and count, the findings that concern the file rather than points, "
        "and how many flagged points lie at rho = 0 or T = 0, off the log axes.",
        "findings tables/Til_iron_custom.txt",
    ),
    Entry(
        "coverage.png",
        "coverage: grid nodes in both planes",
        "Where the nodes of the (rho, T) water table (dots) and of its HM80-style "
        "(ln rho, ln u) resampling (crosses) lie, in each plane: the (rho, T) grid maps to the "
        "curved region in (rho, u) that SWIFT's look-up covers.",
        "coverage tables/Til_water_custom.txt tables/Til_water_hm80.txt",
    ),
)


def page(entries: tuple[Entry, ...]) -> str:
    """The text of ``docs/gallery.md``."""
    lines = [
        "# eostool plot: gallery",
        "",
        "One figure of each kind `eostool plot` draws, from the tables bundled in `tables/`. Each "
        "was drawn by the command above it; `make gallery` (`python docs/make_gallery.py`) redraws "
        "them all. The same figures are one call away in Python: `eostool.plot.map_figure`, "
        "`isotherms_figure`, `compare_figure`, `findings_figure`, `coverage_figure` return "
        "matplotlib Figures and `eostool.plot.save_figure(fig, path)` writes them.",
        "",
        "Units are SI throughout (kg/m^3, K, J/kg, Pa, m/s, J/K/kg). Axes are logarithmic; colour "
        "scales are logarithmic too, except the relative difference, which is symmetric-logarithmic.",
        "",
    ]
    for entry in entries:
        lines += [
            f"## {entry.heading}",
            "",
            "```sh",
            entry.command,
            "```",
            "",
            entry.text,
            "",
            f"![{entry.heading}](gallery/{entry.name})",
            "",
        ]
    return "\n".join(lines)


def main() -> int:
    """Draw every figure and write the page; 1 when a table is missing or a command fails."""
    missing = [name for name in NEEDED if not (REPO / "tables" / name).is_file()]
    if missing:
        print(
            f"make_gallery: missing {', '.join(missing)} in tables/; run `make tables` first", file=sys.stderr
        )
        return 1
    GALLERY.mkdir(parents=True, exist_ok=True)
    runner = CliRunner()
    failed = 0
    for entry in ENTRIES:
        args = [*shlex.split(entry.command)[1:], "--force"]
        # Paths in the commands are relative to the repository, as a user there would type them.
        result = runner.invoke(
            cli, [str(REPO / a) if a.startswith(("tables/", "docs/")) else a for a in args]
        )
        print(f"$ {entry.command}\n{result.output}", end="", flush=True)
        if result.exit_code != 0:
            failed += 1
            if result.exception is not None and not isinstance(result.exception, SystemExit):
                print(f"make_gallery: failed: {result.exception!r}", file=sys.stderr)
    PAGE.write_text(page(ENTRIES), encoding="utf-8")
    print(f"wrote {PAGE.relative_to(REPO)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
