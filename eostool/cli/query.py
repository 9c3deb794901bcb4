"""``eostool query``: P, c, T, s of a material at given (rho, u) or (rho, T), in SI units."""

from __future__ import annotations

import logging
from pathlib import Path

import click
import numpy as np

from eostool.api import material as load_material
from eostool.cli.options import (
    cv_option,
    data_dir_option,
    force_option,
    gamma_option,
    material_option,
    output_option,
    precision_option,
)
from eostool.errors import OutputExistsError
from eostool.files import atomic_path
from eostool.query import (
    RENDERERS,
    QueryResult,
    check_domain,
    density_points,
    evaluate_points,
    parse_values,
    read_points_csv,
)


def _values(ctx: click.Context, param: click.Parameter, text: str | None) -> np.ndarray | None:
    if text is None:
        return None
    try:
        values = parse_values(text, param.name)
        check_domain(param.name, values)
    except ValueError as err:
        raise click.BadParameter(str(err).split(": ", 1)[-1], ctx=ctx, param=param) from None
    return values


@click.command()
@click.argument("material", metavar="MATERIAL")
@click.option(
    "--table",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Table (or Til_custom parameter) file to use instead of the data directory's.",
)
@material_option
@click.option("--rho", callback=_values, metavar="R[,R...]", help="Density, kg/m^3.")
@click.option("--u", "u", callback=_values, metavar="U[,U...]", help="Specific internal energy, J/kg.")
@click.option("--T", "T", callback=_values, metavar="T[,T...]", help="Temperature, K.")
@click.option("--P", "P", callback=_values, metavar="P[,P...]", help="Pressure, Pa: find rho from (P, u).")
@click.option(
    "--rho-ref", callback=_values, metavar="R[,R...]", help="With --P: density to search from, kg/m^3."
)
@click.option(
    "--rho-sph", callback=_values, metavar="R[,R...]", help="With --P: density where no root is found."
)
@click.option("--grid", is_flag=True, help="Evaluate every combination of the --rho and --u/--T values.")
@click.option(
    "--input",
    "input_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="CSV of points with a header naming rho and u (or rho and T).",
)
@click.option(
    "--quantities",
    default=None,
    metavar="Q[,Q...]",
    help="Only these outputs (P, c, T, s from (rho, u); P, u, s from (rho, T)).",
)
@gamma_option
@cv_option
@precision_option
@click.option(
    "--flags",
    "with_flags",
    is_flag=True,
    help="Add a column saying which rule fixed each value (outside the table, fall-back, floor).",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(sorted(RENDERERS)),
    default=None,
    help="Output format (default: from the -o suffix, .csv or .json, else table).",
)
@output_option
@force_option
@data_dir_option
def query(
    material: str,
    table: Path | None,
    material_name: str | None,
    rho: np.ndarray | None,
    u: np.ndarray | None,
    T: np.ndarray | None,
    P: np.ndarray | None,
    rho_ref: np.ndarray | None,
    rho_sph: np.ndarray | None,
    grid: bool,
    input_path: Path | None,
    quantities: str | None,
    gamma: float | None,
    c_v: float | None,
    precision: str | None,
    with_flags: bool,
    fmt: str | None,
    output: Path | None,
    force: bool,
    data_dir: Path | None,
) -> None:
    """Evaluate MATERIAL at (rho, u) or (rho, T), as SWIFT's planetary EoS code does.

    MATERIAL is a SWIFT material name (any case) or ID, or a table file. Inputs and outputs are SI:
    rho in kg/m^3, u in J/kg, T in K; P in Pa, c in m/s, s in J/K/kg. Lists pair up element by
    element (a single value is repeated); --grid takes every combination.

    \b
    $ eostool query Til_iron --rho 7800 --u 1e6
    $ eostool query ANEOS_iron --rho 7000,8000 --T 2000 --format csv
    $ eostool query SESAME_iron --table SESAME_iron_2140.txt --input points.csv --flags -o out.csv

    With --P, --u and --rho-ref it finds rho instead, as SWIFT's
    gas_density_from_pressure_and_internal_energy does (rho_sph, or nan, where it finds none):

    \b
    $ eostool query Til_granite --P 1e9 --u 1e6 --rho-ref 2700 --flags
    """
    density = _density_inputs(P, u, rho_ref, rho_sph, rho, T, input_path, grid)
    if density is not None:
        rho, u = density[2], density[1]  # rho_ref stands in for rho in the checks below
    if input_path is not None:
        if rho is not None or u is not None or T is not None:
            raise click.UsageError("give either --input or --rho with --u/--T, not both")
        numeric, extra, order = read_points_csv(input_path)
        rho = numeric.pop("rho")
        ((second, values),) = numeric.items()
    else:
        if rho is None:
            raise click.UsageError("give --rho with --u or --T (or --input FILE)")
        if (u is None) == (T is None):
            raise click.UsageError("give exactly one of --u and --T")
        extra, order = {}, None
        second, values = ("u", u) if u is not None else ("T", T)
        if grid:
            rho, values = (a.ravel() for a in np.meshgrid(rho, values, indexing="ij"))
        elif rho.size != values.size and 1 not in (rho.size, values.size):
            msg = (
                f"--rho has {rho.size} values and --{second} has {values.size}; give lists of one "
                "length, a single value, or --grid"
            )
            raise click.UsageError(msg)
        rho, values = np.broadcast_arrays(rho, values)
    if output is not None and output.exists() and not force:
        msg_0 = f"{output} exists; use --force to overwrite it"
        raise OutputExistsError(msg_0)  # before any work is done
    if table is not None and not table.is_file():
        msg_0 = f"{table}: no such file"
        raise click.BadParameter(msg_0, param_hint="--table")
    if table is not None and material_name is not None:
        raise click.UsageError("--material names the material of MATERIAL's file; use one of them")
    name = material_name if material_name is not None else material
    eos = load_material(
        name,
        table=table if table is not None else (Path(material) if material_name is not None else None),
        data_dir=data_dir,
        gamma=gamma,
        c_v=c_v,
        precision=precision,
    )
    if density is not None:
        _render(density_points(eos, *density, with_flags=with_flags), fmt, output, force)
        return
    chosen = [q.strip() for q in quantities.split(",")] if quantities else None
    available = eos.quantities_rho_u if second == "u" else eos.quantities_rho_T
    if chosen and any(q not in available for q in chosen):
        msg_0 = (
            f"{', '.join(q for q in chosen if q not in available)}: {eos.name} gives "
            f"{', '.join(available) or 'nothing'} from (rho, {second})"
        )
        raise click.BadParameter(msg_0, param_hint="--quantities")
    kwargs = {second: np.ascontiguousarray(values)}
    result = evaluate_points(
        eos, np.ascontiguousarray(rho), quantities=chosen, with_flags=with_flags, **kwargs
    )
    result.extra, result.order = extra, order
    _warn_about_non_finite(result, eos)
    _render(result, fmt, output, force)


def _render(result: QueryResult, fmt: str | None, output: Path | None, force: bool) -> None:
    if fmt is None:
        suffix = output.suffix.lower() if output is not None else ""
        fmt = {".csv": "csv", ".json": "json"}.get(suffix, "table")
    text = RENDERERS[fmt](result)
    if output is None:
        click.echo(text, nl=False)
        return
    with atomic_path(output, force=force) as tmp:
        tmp.write_text(text, encoding="utf-8")
    points = "point" if len(result) == 1 else "points"
    click.echo(f"wrote {len(result)} {points} to {output}", err=True)


def _density_inputs(
    P: np.ndarray | None,
    u: np.ndarray | None,
    rho_ref: np.ndarray | None,
    rho_sph: np.ndarray | None,
    rho: np.ndarray | None,
    T: np.ndarray | None,
    input_path: Path | None,
    grid: bool,
) -> tuple[np.ndarray, ...] | None:
    """(P, u, rho_ref[, rho_sph]) broadcast to one length when --P asks for rho(P, u), else None."""
    if P is None and rho_ref is None and rho_sph is None:
        return None
    if P is None or u is None or rho_ref is None:
        raise click.UsageError("finding rho needs --P, --u and --rho-ref (and optionally --rho-sph)")
    if rho is not None or T is not None or input_path is not None or grid:
        raise click.UsageError("--P finds rho from (P, u): give no --rho, --T, --input or --grid with it")
    given = [a for a in (P, u, rho_ref, rho_sph) if a is not None]
    sizes = {a.size for a in given} - {1}
    if len(sizes) > 1:
        raise click.UsageError("--P, --u, --rho-ref and --rho-sph need lists of one length or single values")
    return tuple(np.ascontiguousarray(a) for a in np.broadcast_arrays(*given))


def _warn_about_non_finite(result: QueryResult, eos: object) -> None:
    """One warning when any output is inf or NaN: far extrapolation, or beyond float32's range."""
    points = np.zeros(len(result), dtype=bool)
    for values in result.outputs.values():
        points |= ~np.isfinite(values)
    if not points.any():
        return
    hint = "far outside the table, or values beyond float32's range"
    if getattr(eos, "precision", None) == "float32":
        hint += " (SWIFT computes in float32 too; --precision float64 shows the double-precision values)"
    logging.getLogger("eostool").warning(
        "%d of %d points give inf or nan: %s", int(points.sum()), len(result), hint
    )
