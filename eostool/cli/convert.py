"""``eostool convert``: tables between formats, one file or a batch; or tabulate a material."""

from __future__ import annotations

import datetime
import logging
import sys
from pathlib import Path

import click

from eostool.api import material as load_material
from eostool.cli.options import (
    cv_option,
    data_dir_option,
    force_option,
    gamma_option,
    is_quiet,
    jobs_option,
    out_dir_option,
    table_option,
)
from eostool.convert import core as conv
from eostool.convert.tabulate import GridError, parse_grid
from eostool.errors import EosToolError, MaterialError, OutputExistsError, TableNotFoundError
from eostool.fetch.datadir import find_table
from eostool.materials import lookup

log = logging.getLogger("eostool.convert")


def _version_date(ctx: click.Context, param: click.Parameter, value: str | None) -> int | None:
    if value is None:
        return None
    try:
        datetime.datetime.strptime(value, "%Y%m%d")
    except ValueError:
        msg = f"expected a date YYYYMMDD, got {value!r}"
        raise click.BadParameter(msg) from None
    return int(value)


def _grid(text: str | None, spacing: str, hint: str) -> list[float] | None:
    if text is None:
        return None
    try:
        return [float(x) for x in parse_grid(text, spacing, name=hint)]
    except GridError as err:
        raise click.BadParameter(str(err).split(": ", 1)[-1], param_hint=hint) from None


def _spec(text: str | None, spacing: str, hint: str) -> conv.GridSpec | None:
    if _grid(text, spacing, hint) is None:
        return None
    if spacing != "log":
        raise click.BadParameter("an HM80 grid is uniform in ln: use --spacing log", param_hint=hint)
    lo, hi, num = text.split(":")  # type: ignore[union-attr]
    return float(lo), float(hi), int(num)


@click.command()
@click.argument("inputs", nargs=-1, required=True, metavar="IN...|MATERIAL")
@click.option(
    "--to",
    "to",
    type=click.Choice(("swift", "hm80", conv.TEXT, "hdf5", "lanl")),
    default=None,
    help="Output format: swift (SWIFT SESAME-style (rho, T) text), hm80 (HM80 text), text (either, "
    "by the table's kind), hdf5, lanl (LANL SESAME ASCII). Default: from the -o suffix (.h5/.hdf5 "
    "hdf5, .ses lanl, .txt text; a trailing .gz gzips the output).",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="The output file of a single input (or of a tabulation); an existing one is an error "
    "without --force.",
)
@out_dir_option
@jobs_option
@force_option
@click.option("--dry-run", is_flag=True, help="List what would be converted, skipped or fail; write nothing.")
@click.option(
    "--material-id",
    type=click.IntRange(1, 99999),  # the 6-column field of a LANL header card (a blank, 5 digits)
    default=None,
    help="LANL material ID: which material of a multi-material LANL file to convert, or the "
    "ID to give a LANL output.",
)
@click.option(
    "--rho-grid",
    metavar="MIN:MAX:N",
    default=None,
    help="Density grid, kg/m^3: for tabulating, or for resampling onto an HM80 grid.",
)
@click.option(
    "--T-grid",
    "T_grid",
    metavar="MIN:MAX:N",
    default=None,
    help="Temperature grid, K: tabulate on (rho, T) as a SWIFT custom table (after rho = 0 and "
    "T = 0 placeholder nodes, as in SWIFT's own tables).",
)
@click.option(
    "--u-grid",
    metavar="MIN:MAX:N",
    default=None,
    help="Specific internal energy grid, J/kg: tabulate or resample onto an HM80 grid.",
)
@click.option(
    "--spacing",
    type=click.Choice(["log", "lin"]),
    default="log",
    show_default=True,
    help="Spacing of the grid nodes (HM80 grids are always log).",
)
@click.option(
    "--hm80-material",
    type=click.Choice(["HM80_HHe", "HM80_ice", "HM80_rock"]),
    default=None,
    help="For HM80 output: the SWIFT HM80 material the table stands in for (its # Material line, "
    "which fixes the sound-speed rule); required unless the source is one. With an HM80 input "
    "and -o, it rewrites the input's # Material line.",
)
@click.option(
    "--version-date",
    callback=_version_date,
    metavar="YYYYMMDD",
    default=None,
    help="version_date (YYYYMMDD) of a tabulated, resampled or LANL-converted table (default: today; "
    "HM80: the date SWIFT demands).",
)
@table_option
@data_dir_option
@gamma_option
@cv_option
@click.pass_context
def convert(
    ctx: click.Context,
    inputs: tuple[str, ...],
    to: str | None,
    output: Path | None,
    out_dir: Path | None,
    jobs: int,
    force: bool,
    dry_run: bool,
    material_id: int | None,
    rho_grid: str | None,
    T_grid: str | None,
    u_grid: str | None,
    spacing: str,
    hm80_material: str | None,
    version_date: int | None,
    table: Path | None,
    data_dir: Path | None,
    gamma: float | None,
    c_v: float | None,
) -> None:
    """Convert EoS tables between SWIFT text, HM80 text, HDF5 and LANL SESAME, or tabulate a material.

    Inputs are files, globs or directories (their table files); formats are detected from content.
    Outputs are written under a temporary name and renamed. An existing -o output is an error without
    --force; in a batch an existing output is skipped, as is an input already in the target format
    (LANL -> LANL converts with --material-id) and an input whose output an earlier one claims.
    Output paths go to stdout, the summary to stderr; the exit code is 1 if any input failed.
    Units are SI: rho kg/m^3, T K, u J/kg, P Pa, c m/s, s J/K/kg. docs/formats.md says what each
    conversion keeps and loses.

    \b
    $ eostool convert SESAME_iron_2140.txt -o iron.h5
    $ eostool convert tables/ --to hdf5 --out-dir h5/ -j 2
    $ eostool convert h5/ --to text --out-dir txt/
    $ eostool convert matr_009999.ses --to swift --material-id 9999 -o he.txt
    $ eostool convert SESAME_iron_2140.txt --to hm80 --u-grid 1e4:1e9:100 --hm80-material HM80_rock
    $ eostool convert Til_iron --to swift --rho-grid 780:31200:40 --T-grid 100:1e5:32 -o iron.txt
    """
    quiet = is_quiet(ctx)
    if output is not None and len(inputs) > 1:
        raise click.UsageError("-o names the output of one input; use --out-dir for several")
    if output is not None and out_dir is not None:
        raise click.UsageError("give -o (the output file) or --out-dir (a directory for them), not both")
    if T_grid is not None and u_grid is not None:
        raise click.UsageError("give --T-grid (a SWIFT (rho, T) table) or --u-grid (HM80), not both")
    try:
        fmt = conv.target_format(to, output)
    except EosToolError as err:
        raise click.UsageError(str(err)) from None
    mode, resolved = _resolve_inputs(inputs, rho_grid, T_grid, u_grid, data_dir)
    if mode == "tabulate":
        _tabulate(resolved[0], fmt, output, out_dir, ctx.params)
        return
    if mode == "fetched" and output is None and out_dir is None:
        out_dir = Path()  # never write into the data directory unasked
    if T_grid is not None:
        raise click.UsageError("--T-grid tabulates a material (give its name, not a file)")
    if (rho_grid or u_grid) and fmt != "hm80":
        raise click.UsageError(
            "--rho-grid/--u-grid with input files resample onto an HM80 grid: add --to hm80"
        )
    options = conv.ConvertOptions(
        to=fmt,
        material_id=material_id,
        rho_grid=_spec(rho_grid, spacing, "--rho-grid"),
        u_grid=_spec(u_grid, spacing, "--u-grid"),
        hm80_material=hm80_material,
        version_date=version_date,
        force=force,
    )
    plan = conv.plan_batch(resolved, options, out_dir=out_dir, output=output)
    if dry_run:
        for item in plan:
            prefix = {"convert": "convert", "skipped": "skip", "failed": "fail"}[item.status]
            click.echo(f"{prefix} {item.describe()}")
        line, _ = conv.summarise(plan, dry_run=True)
        click.echo(f"eostool: {line}", err=True)
        return
    results = _run(plan, options, jobs, quiet)
    for item in results:
        for warning in item.warnings:
            if warning.startswith(f"{item.source}: "):
                log.warning("%s", warning)  # it names the file already
            else:
                log.warning("%s: %s", item.source, warning)
        if item.status == conv.CONVERTED:
            click.echo(str(item.output))
    line, details = conv.summarise(results)
    for detail in details:
        click.echo(f"eostool: {detail}", err=True)
    if not quiet and len(results) > 1:
        click.echo(f"eostool: {line}", err=True)
    if any(item.status == conv.FAILED for item in results):
        ctx.exit(1)


def _run(
    plan: list[conv.Outcome], options: conv.ConvertOptions, jobs: int, quiet: bool
) -> list[conv.Outcome]:
    """Run the plan with a progress bar on stderr when it is a terminal and -q is not given."""
    todo = sum(1 for item in plan if item.status == conv.CONVERT)
    if quiet or todo < 2 or not sys.stderr.isatty():
        return conv.run_batch(plan, options, jobs=jobs)
    with click.progressbar(length=todo, label="converting", file=sys.stderr) as bar:
        return conv.run_batch(plan, options, jobs=jobs, on_result=lambda _: bar.update(1))


def _resolve_inputs(
    inputs: tuple[str, ...],
    rho_grid: str | None,
    T_grid: str | None,
    u_grid: str | None,
    data_dir: Path | None,
) -> tuple[str, list[str]]:
    """``("files", inputs)`` for files and globs; ``("tabulate", [name])`` for a material name with a
    grid; ``("fetched", [path])`` for a tabulated material's table in the data directory."""
    if len(inputs) != 1 or Path(inputs[0]).exists() or any(c in inputs[0] for c in "*?["):
        return "files", list(inputs)
    try:
        info = lookup(inputs[0])
    except MaterialError:
        return "files", list(inputs)  # reported as "no such file" by the batch
    if rho_grid or T_grid or u_grid:
        return "tabulate", [info.name]
    found = find_table(info, data_dir)
    if found is not None:
        return "fetched", [str(found)]
    if info.table_file:
        msg = (
            f"{inputs[0]} is not a file, and {info.name}'s table {info.table_file} is not in the data "
            f"directory: run `eostool fetch {info.name}`, or give the file"
        )
        raise TableNotFoundError(msg)
    msg = (
        f"{inputs[0]} is not a file; to tabulate the material give --rho-grid and --T-grid "
        "(SWIFT table) or --u-grid (HM80 table)"
    )
    raise click.UsageError(msg)


def _tabulate(name: str, fmt: str, output: Path | None, out_dir: Path | None, params: dict) -> None:
    """Tabulate material ``name`` on the grids in the command's ``params`` and write it."""
    rho_grid, T_grid, u_grid = params["rho_grid"], params["T_grid"], params["u_grid"]
    spacing, force = params["spacing"], params["force"]
    if rho_grid is None or (T_grid is None and u_grid is None):
        msg = (
            f"tabulating {name} needs --rho-grid and --T-grid (SWIFT (rho, T) table) or --u-grid (HM80 table)"
        )
        raise click.UsageError(msg)
    if fmt == "hm80" and T_grid is not None:
        raise click.UsageError("an HM80 table is on (rho, u): give --u-grid, not --T-grid")
    if fmt == "swift" and u_grid is not None:
        raise click.UsageError("a SWIFT SESAME-style table is on (rho, T): give --T-grid")
    if T_grid is not None:
        grids = {"rho_T": (_grid(rho_grid, spacing, "--rho-grid"), _grid(T_grid, spacing, "--T-grid"))}
        kind = "custom"
    else:
        grids = {"hm80_grid": (_spec(rho_grid, spacing, "--rho-grid"), _spec(u_grid, spacing, "--u-grid"))}
        kind = "hm80"
    if output is None:
        output = (out_dir or Path()) / f"{name}_{kind}{conv.OUTPUT_SUFFIXES[fmt]}"
    if params["dry_run"]:
        click.echo(f"tabulate {name} -> {output} ({fmt})")
        return
    if output.exists() and not force:
        msg = f"{output} exists; use --force to overwrite it"
        raise OutputExistsError(msg)
    options = conv.ConvertOptions(to=fmt, hm80_material=params["hm80_material"], force=force)
    eos = load_material(
        name, params["table"], data_dir=params["data_dir"], gamma=params["gamma"], c_v=params["c_v"]
    )
    conv.tabulate_material(eos, output, options, version_date=params["version_date"], **grids)  # type: ignore[arg-type]
    click.echo(str(output))
