"""``eostool validate``: check tables the way SWIFT will read them and the way a physicist would."""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

import click

from eostool import materials
from eostool.cli.options import data_dir_option, force_option, is_quiet, material_option, output_option
from eostool.errors import EosToolError
from eostool.fetch.datadir import find_table
from eostool.files import atomic_path
from eostool.validate import (
    CHECKS,
    DEFAULT_THRESHOLDS,
    FORMATS,
    GROUPS,
    chosen_checks,
    exit_status,
    expand_paths,
    render,
    validate_files,
)


def _checks_option(ctx: click.Context, param: click.Parameter, value: tuple[str, ...]) -> tuple:
    try:
        chosen_checks(value or None)
    except EosToolError as err:
        raise click.BadParameter(str(err)) from err
    return value


def _thresholds_option(
    ctx: click.Context, param: click.Parameter, value: tuple[str, ...]
) -> dict[str, float]:
    result: dict[str, float] = {}
    for item in value:
        name, sep, number = item.partition("=")
        if not sep:
            msg = f"expected CHECK=VALUE, got {item!r}"
            raise click.BadParameter(msg)
        try:
            result[name.strip()] = float(number)
        except ValueError as err:
            msg = f"{name.strip()}: {number!r} is not a number"
            raise click.BadParameter(msg) from err
    try:
        from eostool.validate.findings import resolve_thresholds

        resolve_thresholds(result)
    except EosToolError as err:
        raise click.BadParameter(str(err)) from err
    return result


def _tables_of_materials(paths: tuple[Path, ...], data_dir: Path | None) -> list[Path]:
    """Paths, with a name that is no file but a material replaced by its table in the data directory."""
    resolved = []
    for path in paths:
        info = None
        if not path.exists():
            try:
                info = materials.lookup(str(path))
            except EosToolError:
                info = None
        if info is not None and info.table_file is None:
            kind = "reads a file you provide" if info.user_file else "is analytic"
            click.echo(
                f"eostool: warning: {path}: no such file; {info.name} {kind} and has no "
                "published table to validate",
                err=True,
            )
            info = None
        table = find_table(info, data_dir) if info is not None else None
        if info is not None and table is None:
            click.echo(
                f"eostool: warning: {path}: no such file, and no {info.name} table in the data "
                f"directory (eostool fetch {info.name})",
                err=True,
            )
        resolved.append(table or path)
    return resolved


#: How many files of a directory that are not tables the note names one by one.
_MAX_LEFT_OUT = 10
#: The report format an output file's suffix implies when --format is not given.
_FORMAT_OF_SUFFIX = {".json": "json", ".xml": "junit"}


def _report_format(given: str | None, output: Path | None) -> str:
    """--format when given, else the one the -o suffix implies (.json, .xml), else text."""
    if given is not None:
        return given
    return _FORMAT_OF_SUFFIX.get(output.suffix.lower(), "text") if output is not None else "text"


def _check_selection(select: tuple[str, ...], ignore: tuple[str, ...]) -> None:
    """A usage error, naming the options, when --select and --ignore leave no check."""
    try:
        chosen_checks(select or None, ignore or None)
    except EosToolError as err:
        given = [f"--select {item}" for item in select] + [f"--ignore {item}" for item in ignore]
        msg = f"{' '.join(given)} leaves no check to run"
        raise click.UsageError(msg, ctx=click.get_current_context()) from err


def _list_checks() -> str:
    lines = []
    for group in GROUPS:
        lines.append(f"{group}:")
        for check in CHECKS.values():
            if check.group == group:
                kinds = "" if len(check.kinds) == 2 else " (SESAME-style only)"
                lines.append(f"  {check.id:<19} {check.summary}{kinds}")
    lines.append(
        "thresholds (--threshold NAME=VALUE): "
        + ", ".join(f"{k}={v:g}" for k, v in DEFAULT_THRESHOLDS.items())
    )
    return "\n".join(lines) + "\n"


@click.command("validate")
@click.argument("paths", nargs=-1, type=click.Path(path_type=Path))
@material_option
@click.option(
    "-f",
    "--format",
    "output_format",
    type=click.Choice(FORMATS),
    default=None,
    help="Report format: text for people (the default), json, junit (XML for CI dashboards) or github "
    "(workflow annotations). With -o and no --format: json for .json, junit for .xml, else text.",
)
@click.option("--strict", is_flag=True, help="Warnings fail too (exit 1).")
@click.option(
    "--select",
    multiple=True,
    callback=_checks_option,
    metavar="CHECKS",
    help="Only these checks (IDs or groups: structure, grids, values, physics; comma-separated or repeated).",
)
@click.option(
    "--ignore",
    multiple=True,
    callback=_checks_option,
    metavar="CHECKS",
    help="Leave out these checks (IDs or groups).",
)
@click.option(
    "--threshold",
    "thresholds",
    multiple=True,
    callback=_thresholds_option,
    metavar="NAME=VALUE",
    help="Change a threshold, e.g. sound-speed=0.2 (relative "
    "residual), max-fraction=0.1, outliers=8 (decades); see --list-checks.",
)
@click.option(
    "--color/--no-color",
    default=None,
    help="Colour the text report (default: only on a terminal, and not when NO_COLOR is set).",
)
@click.option("--list-checks", is_flag=True, help="List the check IDs and thresholds, then exit.")
@output_option
@force_option
@data_dir_option
@click.pass_context
def validate(
    ctx: click.Context,
    paths: tuple[Path, ...],
    material_name: str | None,
    output_format: str | None,
    strict: bool,
    select: tuple[str, ...],
    ignore: tuple[str, ...],
    thresholds: dict[str, float],
    color: bool | None,
    list_checks: bool,
    output: Path | None,
    force: bool,
    data_dir: Path | None,
) -> None:
    """Check EoS table files the way SWIFT will read them and the way a physicist would.

    For each file: whether SWIFT loads it, as which material ID, and every finding (structure,
    grids, values, thermodynamic consistency) with its check ID, severity and place. Directories
    stand for the table files in them (READMEs and other files are named on stderr, not checked);
    a material name (ANEOS_iron) stands for its table in the data directory, where `eostool fetch`
    puts it. Quantities are SI (kg/m^3, K, J/kg, Pa, m/s, J/K/kg).

    Exit status: 0 when no file has an error (with --strict: nor a warning), 1 when any has,
    2 when it could not run (bad option, an output that exists without --force, unreadable file).

    \b
    $ eostool validate tables/*.txt
    $ eostool validate -o validate.xml tables/     # junit XML, from the suffix
    $ eostool validate --select physics --threshold sound-speed=0.2 ANEOS_iron_S20.txt
    """
    if list_checks:
        click.echo(_list_checks(), nl=False)
        return
    if not paths:
        raise click.UsageError("give at least one table file (or --list-checks)")
    if material_name is not None:
        try:
            materials.lookup(material_name)
        except EosToolError as err:
            raise click.BadParameter(str(err), param_hint="--material") from err
    _check_selection(select, ignore)
    if output is not None and output.exists() and not force:
        msg = f"{output} exists; use --force to overwrite it"
        raise click.BadParameter(msg, param_hint="'-o' / '--output'")
    output_format = _report_format(output_format, output)
    if color is None:
        color = output is None and sys.stdout.isatty() and "NO_COLOR" not in os.environ
    left_out: list[Path] = []
    files = expand_paths(_tables_of_materials(paths, data_dir), left_out)
    if left_out and not is_quiet(ctx):
        names = ", ".join(str(p) for p in left_out[:_MAX_LEFT_OUT])
        more = f" and {len(left_out) - _MAX_LEFT_OUT} more" if len(left_out) > _MAX_LEFT_OUT else ""
        click.echo(
            f"eostool: note: not validated, not recognised as tables: {names}{more}",
            err=True,
        )
    reports = validate_files(
        files,
        material=material_name,
        select=select or None,
        ignore=ignore or None,
        **thresholds,
    )
    text = render(
        reports,
        output_format,
        color=bool(color) and output_format == "text",
        strict=strict,
        quiet=is_quiet(ctx),
    )
    text = _valid_text(text, output_format)
    output = None if output is not None and str(output) == "-" else output  # -o - is stdout
    if output is None:
        click.echo(text, nl=False, color=bool(color))
    else:
        try:
            with atomic_path(output, force=force, inputs=files) as tmp:
                tmp.write_text(text, encoding="utf-8")
        except (EosToolError, OSError) as err:  # e.g. it appeared meanwhile: could not run, not "errors"
            click.echo(f"eostool: error: cannot write the report: {err}", err=True)
            ctx.exit(2)
        click.echo(
            f"eostool: wrote the {output_format} report on {len(reports)} file"
            f"{'s' if len(reports) != 1 else ''} to {output}",
            err=True,
        )
    ctx.exit(exit_status(reports, strict))


_XML_FORBIDDEN = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f]")


def _valid_text(text: str, output_format: str) -> str:
    """The report as valid UTF-8: bytes of file names that are not UTF-8 (surrogates) become
    ``\\xNN``, and in JUnit XML so do the control characters XML 1.0 cannot hold at all."""
    text = text.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
    if output_format == "junit":
        text = _XML_FORBIDDEN.sub(lambda m: f"\\x{ord(m.group()):02x}", text)
    return text
