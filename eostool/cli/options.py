"""Options that several subcommands share, defined once and reused as decorators."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import click

force_option = click.option("--force", is_flag=True, help="Overwrite existing output files.")

#: The most workers of ``-j``: more than any machine eostool runs on has cores (each holds chunks).
MAX_JOBS = 256


class FiniteFloat(click.FloatRange):
    """A float option that must be finite (``nan`` and ``inf`` are usage errors), optionally in a range."""

    name = "finite float"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        result = super().convert(value, param, ctx)
        if not math.isfinite(result):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return result


FINITE = FiniteFloat()
FINITE_POSITIVE = FiniteFloat(min=0, min_open=True)
FINITE_NON_NEGATIVE = FiniteFloat(min=0)


def dash_is_stdout(ctx: click.Context, param: click.Parameter, value: Path | None) -> Path | None:
    """``-o -`` is standard output (the default), never a file named ``-``; a command that has no
    default output (``query --snapshot``) reads ``ctx.meta["output_is_stdout"]``."""
    if value is not None and str(value) == "-":
        ctx.meta["output_is_stdout"] = True
        return None
    return value


def files_only(ctx: click.Context, param: click.Parameter, value: Path | None) -> Path | None:
    """``-o -`` where the output can only be a file (a figure, a converted table): a usage error,
    never a file named ``-``."""
    if value is not None and str(value) == "-":
        msg = "this command writes a file, not standard output: name the file (./- for a file named '-')"
        raise click.BadParameter(msg, ctx=ctx, param=param)
    return value


output_option = click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    callback=dash_is_stdout,
    help="Write to this file instead of standard output (- is standard output).",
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
    type=click.IntRange(min=1, max=MAX_JOBS),
    default=1,
    show_default=True,
    help="Worker processes.",
)


def is_quiet(ctx: click.Context) -> bool:
    """Whether -q was given to the eostool group."""
    root = ctx.find_root()
    return bool((root.obj or {}).get("quiet", False))


gamma_option = click.option(
    "--gamma", type=FINITE, default=None, help="Adiabatic index of the ideal gas (default 5/3)."
)

cv_option = click.option(
    "--cv",
    "c_v",
    type=FINITE_POSITIVE,
    default=None,
    metavar="J/K/kg",
    help="Heat capacity giving the ideal gas a temperature T = u / c_v (SWIFT's has none).",
)


precision_option = click.option(
    "--precision",
    type=click.Choice(["float32", "float64"]),
    default=None,
    help="float32 computes as SWIFT does, its numbers to the last digit (the default for tables); "
    "float64 runs the same algorithm in double precision (the default for Tillotson and the ideal gas).",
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


# --- figures (eostool plot and its subcommands) ------------------------------------------------------
FIGURE_TYPES = ("png", "svg", "pdf")


def _parse_range(ctx: click.Context, param: click.Parameter, text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        lo, hi = (float(p) for p in text.split(":"))
    except ValueError:
        msg = f"expected MIN:MAX (two numbers, SI units), got {text!r}"
        raise click.BadParameter(msg, ctx=ctx, param=param) from None
    if not (0 < lo < hi < float("inf")):
        msg = f"expected 0 < MIN < MAX (the axes are logarithmic), got {text!r}"
        raise click.BadParameter(msg, ctx=ctx, param=param)
    return lo, hi


def _parse_values(ctx: click.Context, param: click.Parameter, text: str | None) -> list[float] | None:
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        msg = f"expected numbers separated by commas, got {text!r}"
        raise click.BadParameter(msg, ctx=ctx, param=param) from None
    if not values or any(not (0 <= v < float("inf")) for v in values):
        msg = f"expected one or more finite, non-negative numbers, got {text!r}"
        raise click.BadParameter(msg, ctx=ctx, param=param)
    return values


def _parse_size(ctx: click.Context, param: click.Parameter, text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        width, height = (float(v) for v in re.split(r"\s*[x,]\s*", text.strip().lower()))
    except ValueError:
        msg = f"expected WIDTHxHEIGHT (or WIDTH,HEIGHT) in inches, e.g. 6.4x4.8, got {text!r}"
        raise click.BadParameter(msg, ctx=ctx, param=param) from None
    if not (0.5 <= width <= 100 and 0.5 <= height <= 100):
        msg = f"width and height must be between 0.5 and 100 inches, got {text!r}"
        raise click.BadParameter(msg, ctx=ctx, param=param)
    return width, height


figure_output_option = click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    callback=files_only,
    help="The figure file; its suffix (.png, .svg, .pdf) sets the type.",
)
figure_format_option = click.option(
    "--format",
    "fmt",
    type=click.Choice(FIGURE_TYPES),
    default=None,
    help="Figure type with --out-dir (default png).",
)
dpi_option = click.option(
    "--dpi",
    type=click.IntRange(10, 1200),
    default=200,
    show_default=True,
    help="Resolution of PNG figures and of the rasterised layers of SVG and PDF.",
)
figsize_option = click.option(
    "--figsize", callback=_parse_size, metavar="WxH", help="Figure size in inches, e.g. 6.4x4.8 or 6.4,4.8."
)


def _parse_units(ctx: click.Context, param: click.Parameter, text: str | None) -> dict[str, str]:
    if text is None:
        return {}
    from eostool.errors import EosToolError
    from eostool.plot.units import parse_units  # matplotlib only when the option is given

    try:
        return parse_units(text)
    except EosToolError as err:
        raise click.BadParameter(str(err), ctx=ctx, param=param) from None


units_option = click.option(
    "--units",
    callback=_parse_units,
    metavar="P=GPa,rho=g/cm^3",
    help="Axis units: P in Pa or GPa, rho in kg/m^3 or g/cm^3 (default SI: Pa, kg/m^3).",
)
style_option = click.option(
    "--style",
    default=None,
    metavar="NAME|FILE",
    help="A matplotlib style name (e.g. ggplot) or .mplstyle file.",
)
title_option = click.option(
    "--title", default=None, help="Figure title (default: says what is drawn, naming the file)."
)
rho_range_option = click.option(
    "--rho-range", "rho_range", callback=_parse_range, metavar="MIN:MAX", help="Density range, kg/m^3."
)
T_range_option = click.option(
    "--T-range",
    "T_range",
    callback=_parse_range,
    metavar="MIN:MAX",
    help="Temperature range, K (the (rho, T) plane).",
)
u_range_option = click.option(
    "--u-range",
    "u_range",
    callback=_parse_range,
    metavar="MIN:MAX",
    help="Specific internal energy range, J/kg (the (rho, u) plane).",
)
T_values_option = click.option(
    "--T",
    "T_values",
    callback=_parse_values,
    metavar="T[,T...]",
    help="Isotherm temperatures, K (default: round ones).",
)
u_values_option = click.option(
    "--u",
    "u_values",
    callback=_parse_values,
    metavar="U[,U...]",
    help="Curves at these internal energies, J/kg.",
)
resolution_option = click.option(
    "--resolution",
    type=click.IntRange(8, 2000),
    default=None,
    help="Points per axis where values are evaluated (default 160 for maps, 200 for curves).",
)
yscale_option = click.option(
    "--yscale",
    type=click.Choice(("log", "symlog", "linear")),
    default="log",
    show_default=True,
    help="Value axis; on log, floors and values <= 0 sit in a shaded band.",
)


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
    type=click.IntRange(min=1, max=20_000),  # eostool.shock.curve.MAX_STATES (not imported: --help is fast)
    default=100,
    show_default=True,
    help="Number of states (rows), geometrically spaced in density (at most 20000).",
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


class FiniteFloat(click.ParamType):
    """A finite float (no nan, no inf) of at least ``minimum`` (``open`` excludes it)."""

    name = "float"

    def __init__(self, minimum: float = 0.0, *, open_min: bool = False):
        self.minimum = minimum
        self.open_min = open_min

    def convert(self, value: object, param: click.Parameter | None, ctx: click.Context | None) -> float:
        try:
            number = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number", param, ctx)
        if number != number or number in (float("inf"), float("-inf")):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        if number < self.minimum or (self.open_min and number == self.minimum):
            bound = ">" if self.open_min else ">="
            self.fail(f"{value!r} is not {bound} {self.minimum:g}", param, ctx)
        return number


class MirrorURL(click.ParamType):
    """An http://, https:// or file:// base URL, checked for form (host, port) when parsed."""

    name = "url"

    def convert(self, value: object, param: click.Parameter | None, ctx: click.Context | None) -> str:
        from eostool.errors import FetchError
        from eostool.fetch.sources import check_url

        try:
            return check_url(str(value))
        except FetchError as err:
            self.fail(str(err).removeprefix("mirror "), param, ctx)


# --gamma, checked by click: a finite number > 1, as the ideal gas needs (misuse, exit 2). It replaces
# the plain float option above; kept here, at the end, to stay clear of other edits to this file.
gamma_option = click.option(
    "--gamma",
    type=FiniteFloat(1.0, open_min=True),
    default=None,
    help="Adiabatic index of the ideal gas, > 1 (default 5/3).",
)


def text_format(fmt: str | None, output: Path | None) -> str:
    """The text format of a command's data: ``fmt`` if given, else what the -o suffix names (.csv,
    .json), else an aligned table."""
    if fmt is not None:
        return fmt
    suffix = output.suffix.lower() if output is not None else ""
    return {".csv": "csv", ".json": "json"}.get(suffix, "table")


def one_figure_options(func: Any) -> Any:
    """The options of the plot kinds that draw one figure file (hugoniot, phase, particles): a required
    ``-o FILE`` (its suffix sets the type), ``--title``, ``--dpi``, ``--figsize``, ``--style``,
    ``--units`` and ``--force``, as every kind has them."""
    output = click.option(
        "-o",
        "--output",
        type=click.Path(dir_okay=False, path_type=Path),
        required=True,
        callback=files_only,
        help="The figure file; its suffix (.png, .svg, .pdf) sets the type.",
    )
    for option in reversed(
        (output, title_option, dpi_option, figsize_option, style_option, units_option, force_option)
    ):
        func = option(func)
    return func
