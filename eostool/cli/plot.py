"""``eostool plot``: maps, isotherms, comparisons, validation findings and grid coverage as figures."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from eostool.cli.options import (
    data_dir_option,
    force_option,
    is_quiet,
    material_option,
    out_dir_option,
    table_option,
)
from eostool.errors import OutputExistsError
from eostool.formats.registry import table_files_in

KINDS = ("map", "isotherms", "compare", "findings", "coverage")
VARIABLES = ("P", "u", "c", "s", "T")
FIGURE_TYPES = ("png", "svg", "pdf")

#: The options each kind uses (beyond inputs, outputs and material look-up).
APPLIES = {
    "map": {"var", "plane", "rho_range", "T_range", "u_range", "levels", "resolution"},
    "isotherms": {"var", "T_values", "u_values", "rho_range", "resolution"},
    "compare-overlay": {"var", "mode", "T_values", "u_values", "rho_range", "resolution"},
    "compare-difference": {"var", "mode", "plane", "rho_range", "T_range", "u_range", "levels", "resolution"},
    "findings": {"var", "rho_range", "T_range", "u_range"},
    "coverage": {"rho_range", "T_range", "u_range"},
}


def _range(ctx: click.Context, param: click.Parameter, text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    parts = text.split(":")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        msg = f"expected MIN:MAX (two numbers, SI units), got {text!r}"
        raise click.BadParameter(msg, ctx=ctx, param=param) from None
    if not (lo > 0 and hi > lo):
        msg = f"expected 0 < MIN < MAX (the axes are logarithmic), got {text!r}"
        raise click.BadParameter(msg, ctx=ctx, param=param)
    return lo, hi


def _values(ctx: click.Context, param: click.Parameter, text: str | None) -> list[float] | None:
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        msg = f"expected numbers separated by commas, got {text!r}"
        raise click.BadParameter(msg, ctx=ctx, param=param) from None
    if not values or any(v < 0 for v in values):
        msg = f"expected one or more non-negative numbers, got {text!r}"
        raise click.BadParameter(msg, ctx=ctx, param=param)
    return values


def _levels(ctx: click.Context, param: click.Parameter, text: str | None) -> Any:
    if text is None:
        return None
    try:
        if "," not in text and "." not in text and "e" not in text.lower():
            count = int(text)
            if count < 1:
                raise ValueError
            return count
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        msg = f"expected a number of levels (N) or level values (V1,V2,...), got {text!r}"
        raise click.BadParameter(msg, ctx=ctx, param=param) from None
    return values


def _expand_directories(inputs: tuple[str, ...]) -> tuple[str, ...]:
    """Inputs with each directory replaced by the table files in it (as validate and convert do)."""
    expanded: list[str] = []
    for name in inputs:
        path = Path(name)
        if path.is_dir():
            found = table_files_in(path)
            if not found:
                msg = f"{name}: no table files in this directory"
                raise click.BadParameter(msg, param_hint="MATERIAL_OR_FILE")
            expanded += [str(p) for p in found]
        else:
            expanded.append(name)
    return tuple(expanded)


def _stem(name: str) -> str:
    base = Path(name).name
    for suffix in (".gz", ".txt", ".h5", ".hdf5", ".ses"):
        base = base.removesuffix(suffix)
    return base


def _outputs(
    kind: str, inputs: tuple[str, ...], output: Path | None, out_dir: Path | None, fmt: str | None
) -> list[tuple[tuple[str, ...], Path]]:
    """Pairs (inputs of one figure, its file)."""
    if (output is None) == (out_dir is None):
        raise click.UsageError("give -o FILE for one figure or --out-dir DIR for one per input")
    if kind == "compare" and len(inputs) != 2:
        msg = f"compare draws two inputs against each other; got {len(inputs)}"
        raise click.UsageError(msg)
    if output is not None:
        if fmt is not None:
            raise click.BadParameter("with -o the suffix sets the type", param_hint="--format")
        if output.suffix.lower().lstrip(".") not in FIGURE_TYPES:
            msg = f"{output}: the suffix must be .png, .svg or .pdf"
            raise click.BadParameter(msg, param_hint="-o/--output")
        if len(inputs) > 1 and kind not in ("compare", "coverage"):
            msg = f"{kind} draws one input per figure; give --out-dir DIR for {len(inputs)} inputs"
            raise click.UsageError(msg)
        return [(inputs, output)]
    fmt = fmt or "png"
    if kind == "compare":
        groups = [inputs]
        names = [f"{_stem(inputs[0])}_vs_{_stem(inputs[1])}_compare.{fmt}"]
    else:
        groups = [(name,) for name in inputs]
        names = [f"{_stem(name)}_{kind}.{fmt}" for name in inputs]
    if len(set(names)) != len(names):
        raise click.UsageError("two inputs have the same name, so their figures would collide")
    return [(group, out_dir / name) for group, name in zip(groups, names, strict=True)]


@click.command()
@click.argument("kind", type=click.Choice(KINDS), metavar="KIND")
@click.argument("inputs", nargs=-1, required=True, metavar="MATERIAL_OR_FILE...")
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="The figure file; its suffix (.png, .svg, .pdf) sets the type.",
)
@out_dir_option
@click.option(
    "--format",
    "fmt",
    type=click.Choice(FIGURE_TYPES),
    default=None,
    help="Figure type with --out-dir (default png).",
)
@click.option(
    "--var",
    type=click.Choice(VARIABLES),
    default=None,
    help="P (Pa, the default), u (J/kg), c (m/s), s (J/K/kg) or T (K).",
)
@click.option(
    "--plane",
    type=click.Choice(("rho-T", "rho-u")),
    default=None,
    help="Map over (rho, T) or (rho, u); default: (rho, T) for SESAME-style tables.",
)
@click.option("--rho-range", "rho_range", callback=_range, metavar="MIN:MAX", help="Density range, kg/m^3.")
@click.option(
    "--T-range",
    "T_range",
    callback=_range,
    metavar="MIN:MAX",
    help="Temperature range, K (the (rho, T) plane).",
)
@click.option(
    "--u-range",
    "u_range",
    callback=_range,
    metavar="MIN:MAX",
    help="Specific internal energy range, J/kg (the (rho, u) plane).",
)
@click.option(
    "--T",
    "T_values",
    callback=_values,
    metavar="T[,T...]",
    help="Isotherm temperatures, K (default: five of the table's).",
)
@click.option(
    "--u",
    "u_values",
    callback=_values,
    metavar="U[,U...]",
    help="Curves at these specific internal energies, J/kg.",
)
@click.option(
    "--levels",
    callback=_levels,
    metavar="N|V1,V2,...",
    help="Contours: a number of levels, or their values (SI units).",
)
@click.option(
    "--mode",
    type=click.Choice(("overlay", "difference")),
    default=None,
    help="compare: curves of both on one axes, or the map of (B - A)/|A|.",
)
@click.option(
    "--resolution",
    type=click.IntRange(8, 2000),
    default=None,
    help="Points per axis where values are evaluated (default 160 for maps).",
)
@click.option("--title", default=None, help="Figure title (default: says what is drawn).")
@click.option(
    "--dpi",
    type=click.IntRange(10, 1200),
    default=100,
    show_default=True,
    help="Resolution of PNG figures (and of the rasterised maps in SVG and PDF).",
)
@table_option
@material_option
@data_dir_option
@force_option
@click.pass_context
def plot(
    ctx: click.Context,
    kind: str,
    inputs: tuple[str, ...],
    output: Path | None,
    out_dir: Path | None,
    fmt: str | None,
    table: Path | None,
    material_name: str | None,
    data_dir: Path | None,
    force: bool,
    title: str | None,
    dpi: int,
    **options: Any,
) -> None:
    """Draw a KIND figure of materials or table files, to PNG, SVG or PDF (from the suffix).

    \b
    KIND is one of:
      map        VAR as colours over (rho, T) (SESAME-style tables) or (rho, u) (any material)
      isotherms  VAR against rho at chosen T (--T), or at chosen u (--u)
      compare    two inputs: curves on one axes, or --mode difference for (B - A)/|A|
      findings   the points `eostool validate` flags, marked by check, on the table
      coverage   the grid nodes in the (rho, T) and (rho, u) planes

    Inputs are SWIFT material names or IDs (--table FILE gives a material's table), or table
    files. Units are SI: rho kg/m^3, T K, u J/kg, P Pa, c m/s, s J/K/kg; ranges are MIN:MAX.

    \b
    $ eostool plot map SESAME_iron_2140.txt --var P --levels 6 -o iron_P.png
    $ eostool plot map Til_iron --var T --u-range 1e4:1e8 -o til_iron_T.svg
    $ eostool plot isotherms HM80_ice.txt --material HM80_ice --u 1e5,1e6,1e7 -o ice.pdf
    $ eostool plot compare Til_iron Til_granite --u 1e6 -o iron_granite.png
    $ eostool plot findings tables/*.txt --out-dir figures/
    """
    from eostool.plot import figures

    given = {name for name, value in options.items() if value is not None}
    if kind == "compare":
        options["mode"] = options["mode"] or "overlay"
    elif options["mode"] is not None:
        raise click.UsageError("--mode applies to plot compare")
    key = f"compare-{options['mode']}" if kind == "compare" else kind
    misplaced = sorted(given - APPLIES[key] - {"mode"})
    options["var"] = options["var"] or "P"
    if misplaced:
        flags = ", ".join("--" + m.replace("_values", "").replace("_", "-") for m in misplaced)
        what = f"compare --mode {options['mode']}" if kind == "compare" else kind
        msg = f"{flags}: not used by plot {what}"
        raise click.UsageError(msg)
    if table is not None and len(inputs) != 1:
        raise click.UsageError("--table gives the table of a single material input")
    levels = options.get("levels")
    if isinstance(levels, list) and any(v <= 0 for v in levels) and options["mode"] != "difference":
        msg = "level values must be positive on a log colour scale"
        raise click.BadParameter(msg, param_hint="--levels")
    if options.get("T_values") is not None and options.get("u_values") is not None:
        raise click.UsageError("give temperatures (--T) or internal energies (--u), not both")
    inputs = _expand_directories(inputs)
    jobs = _outputs(kind, inputs, output, out_dir, fmt)
    existing = [str(path) for _, path in jobs if path.exists()]
    if existing and not force:
        msg = f"{', '.join(existing)} {'exists' if len(existing) == 1 else 'exist'}; use --force to overwrite"
        raise OutputExistsError(msg)
    for group, path in jobs:
        if kind == "findings":
            fig = figures.findings_figure(
                group[0],
                var=options["var"],
                material=material_name,
                table=table,
                data_dir=data_dir,
                title=title,
                **_ranges(options),
            )
        else:
            sources = [
                figures.resolve(name, table=table, material=material_name, data_dir=data_dir)
                for name in group
            ]
            fig = _draw(figures, kind, sources, title, options)
        figures.save_figure(fig, path, dpi=dpi, force=force)
        if not is_quiet(ctx):
            click.echo(f"wrote {path}", err=True)


def _ranges(options: dict[str, Any]) -> dict[str, Any]:
    return {k: options[k] for k in ("rho_range", "T_range", "u_range")}


def _draw(figures: Any, kind: str, sources: list[Any], title: str | None, options: dict[str, Any]) -> Any:
    ranges = _ranges(options)
    curves = {"T": options["T_values"], "u": options["u_values"], "rho_range": ranges["rho_range"]}
    evaluated = {} if options["resolution"] is None else {"resolution": options["resolution"]}
    if kind == "map":
        return figures.map_figure(
            sources[0],
            options["var"],
            plane=options["plane"],
            levels=options["levels"],
            title=title,
            **ranges,
            **evaluated,
        )
    if kind == "isotherms":
        return figures.isotherms_figure(sources[0], options["var"], title=title, **curves, **evaluated)
    if kind == "compare":
        mode = options["mode"]
        extra = (
            {"plane": options["plane"], "levels": options["levels"], **ranges}
            if mode == "difference"
            else curves
        )
        return figures.compare_figure(
            sources[0], sources[1], options["var"], mode=mode, title=title, **extra, **evaluated
        )
    return figures.coverage_figure(*sources, title=title, **ranges)


# `eostool plot hugoniot` lives in its own module (issue 15); this hooks it in
from eostool.cli.plot_hugoniot import with_hugoniot  # noqa: E402

plot = with_hugoniot(plot)
