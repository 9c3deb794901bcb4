"""Options that several subcommands share, defined once and reused as decorators."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

force_option = click.option("--force", is_flag=True, help="Overwrite existing output files.")

output_option = click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Write to this file instead of standard output.",
)

out_dir_option = click.option(
    "--out-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Directory for the outputs, one per input.",
)

table_option = click.option(
    "--table",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    default=None,
    help="The table file to use instead of the one in the data directory.",
)

material_option = click.option(
    "--material",
    "material_name",
    default=None,
    metavar="NAME|ID",
    help="The SWIFT material (name or ID) that the file holds, when its name does not say.",
)

data_dir_option = click.option(
    "--data-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    envvar="EOSTOOL_DATA_DIR",
    show_envvar=True,
    help="Where fetched tables live (default: the user's data directory for eostool).",
)

jobs_option = click.option(
    "-j",
    "--jobs",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="Worker processes.",
)


def is_quiet(ctx: click.Context) -> bool:
    """Whether -q was given to the eostool group."""
    root = ctx.find_root()
    return bool((root.obj or {}).get("quiet", False))


gamma_option = click.option(
    "--gamma", type=float, default=None, help="Adiabatic index of the ideal gas (default 5/3)."
)

cv_option = click.option(
    "--cv",
    "c_v",
    type=click.FloatRange(min=0, min_open=True),
    default=None,
    metavar="J/K/kg",
    help="Heat capacity giving the ideal gas a temperature T = u / c_v (SWIFT's has none).",
)


precision_option = click.option(
    "--precision",
    type=click.Choice(["float32", "float64"]),
    default=None,
    help="Tables: float32 computes as SWIFT does (the default, its numbers to the last digit); "
    "float64 runs the same algorithm in double precision.",
)


#: How the command line names the library's arguments, for messages (see EosToolError.render).
OPTION_NAMES = {
    "table": "--table",
    "to": "--to",
    "material": "--material",
    "material_id": "--material-id",
    "force": "--force",
    "precision": "--precision",
    "spacing": "--spacing",
    "rho_grid": "--rho-grid",
    "T_grid": "--T-grid",
    "u_grid": "--u-grid",
    "hm80_material": "--hm80-material",
    "data_dir": "--data-dir",
    "c_v": "--cv",
    "gamma": "--gamma",
}


def material_names(kind: str | None = None) -> list[str]:
    """The SWIFT material names (of one kind, e.g. ``materials.HM80``), for choices and completion."""
    from eostool import materials

    return [m.name for m in materials.MATERIALS if kind is None or m.kind == kind]


def complete_material_or_file(ctx: click.Context, param: click.Parameter, incomplete: str) -> list[Any]:
    """Shell completion of an input: material names that start with what is typed, then files."""
    from click.shell_completion import CompletionItem

    names = [n for n in material_names() if n.lower().startswith(incomplete.lower())]
    return [CompletionItem(n) for n in names] + [CompletionItem(incomplete, type="file")]


curve_format_option = click.option(
    "--format",
    "fmt",
    type=click.Choice(["table", "csv", "json"]),
    default=None,
    help="Output format (default: from the -o suffix, .csv or .json, else table).",
)

points_option = click.option(
    "-n",
    "num_points",
    type=click.IntRange(min=1),
    default=100,
    show_default=True,
    help="Number of states (rows), geometrically spaced in density.",
)

#: The shock commands' options (hugoniot, isentrope, plot hugoniot), for messages.
OPTION_NAMES.update(
    {
        "rho0": "--rho0",
        "T0": "--T0",
        "u0": "--u0",
        "rho_max": "--rho-max",
        "P_max": "--P-max",
        "rho_min": "--rho-min",
        "P_min": "--P-min",
        "rho": "--rho",
        "T": "--T",
        "u": "--u",
        "n": "-n",
        "method": "--method",
    }
)
