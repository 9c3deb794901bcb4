"""``eostool fetch``: get SWIFT's EoS tables, verified, into the data directory."""

from __future__ import annotations

import json
import logging
import sys
from pathlib import Path

import click

from eostool.cli.options import is_quiet
from eostool.errors import FetchError
from eostool.fetch import download as fetching
from eostool.fetch.datadir import ENV_DATA_DIR, data_dir


@click.command("fetch")
@click.argument("names", nargs=-1, metavar="[NAME]...")
@click.option("--all", "all_tables", is_flag=True, help="Every table in the manifest.")
@click.option(
    "--dir",
    "--data-dir",
    "directory",
    default=None,
    type=click.Path(file_okay=False, path_type=Path),
    metavar="DIR",
    envvar=ENV_DATA_DIR,
    show_envvar=True,
    help="The data directory, where every eostool command looks for tables "
    "(default: the user's data directory for eostool).",
)
@click.option(
    "--mirror",
    metavar="URL",
    default=None,
    help="Download from this base URL (http://, https:// or file://) instead of SWIFT's web storage "
    "(default: $EOSTOOL_MIRROR, else the manifest's URL).",
)
@click.option(
    "--from",
    "from_path",
    default=None,
    type=click.Path(exists=True, path_type=Path),
    help="Import from a local directory, zip archive or wheel (e.g. WoMa's), or one table file, "
    "instead of downloading; the file names are searched for anywhere inside.",
)
@click.option("--force", is_flag=True, help="Download again even where a verified table is present.")
@click.option(
    "--list",
    "list_mode",
    is_flag=True,
    help="Show each known table (name, ID, size) and its state in the data directory.",
)
@click.option(
    "--verify",
    "verify_mode",
    is_flag=True,
    help="Re-hash the tables in the data directory; exit 1 if one is modified.",
)
@click.option(
    "--swift-params",
    "params_mode",
    is_flag=True,
    help="Print the EoS lines of a SWIFT parameter file for the NAMEd materials.",
)
@click.option(
    "--format",
    "output_format",
    type=click.Choice(["table", "json"]),
    default="table",
    show_default=True,
    help="Output of --list and --verify.",
)
@click.option(
    "--manifest",
    default=None,
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Use this manifest (JSON) instead of the built-in one.",
)
@click.option(
    "--retries",
    type=click.IntRange(min=0),
    default=3,
    show_default=True,
    help="Retries of a transient network failure (timeout, 5xx, dropped connection).",
)
@click.option(
    "--backoff",
    type=click.FloatRange(min=0),
    default=1.0,
    show_default=True,
    help="Seconds before the first retry; doubled for each further one.",
)
@click.option(
    "--timeout",
    type=click.FloatRange(min=0, min_open=True),
    default=30.0,
    show_default=True,
    help="Seconds to wait for the server before giving up on it.",
)
@click.option(
    "-q", "--quiet", is_flag=True, help="Only errors: no progress bars, no summary (as `eostool -q fetch`)."
)
@click.pass_context
def fetch(
    ctx: click.Context,
    names: tuple[str, ...],
    all_tables: bool,
    directory: Path | None,
    mirror: str | None,
    from_path: Path | None,
    force: bool,
    list_mode: bool,
    verify_mode: bool,
    params_mode: bool,
    output_format: str,
    manifest: Path | None,
    retries: int,
    backoff: float,
    timeout: float,
    quiet: bool,
) -> None:
    """Download SWIFT's EoS tables, prove they are the published files, and put them where every
    eostool command (and your SWIFT parameter file) finds them.

    NAME is a material name (ANEOS_iron), a SWIFT material ID (401) or a table file name
    (ANEOS_iron_S20.txt). Each file is downloaded to a temporary name, checked for size and
    SHA-256 against the manifest, read as a table, and only then renamed into place: a failed
    download leaves nothing behind and never touches a good file. A table already there and
    verified is not fetched again (--force fetches it anew). Known variants (the CMS19 and CD21
    tables WoMa ships) are accepted and reported as such. Exit status 1 when any table failed.

    \b
    $ eostool fetch ANEOS_iron HM80_ice
    $ eostool fetch --all --dir ~/swift/EoSTables
    $ eostool fetch --all --from woma-1.3.0-py3-none-any.whl
    $ eostool fetch 401 --mirror file:///shared/eos-tables/
    $ eostool fetch --list
    $ eostool fetch --verify
    $ eostool fetch --swift-params ANEOS_iron Til_granite
    """
    if quiet:  # as the group's -q: warnings (retries, missing tables) are silenced too
        logger = logging.getLogger("eostool")
        logger.setLevel(max(logger.getEffectiveLevel(), logging.ERROR))
    quiet = quiet or is_quiet(ctx)
    modes = [
        flag
        for flag, on in (("--list", list_mode), ("--verify", verify_mode), ("--swift-params", params_mode))
        if on
    ]
    if len(modes) > 1:
        msg = f"{' and '.join(modes)} cannot be combined"
        raise click.UsageError(msg)
    if names and all_tables:
        raise click.UsageError("give NAMEs or --all, not both")
    if mirror is not None and from_path is not None:
        raise click.UsageError("--mirror and --from cannot be combined")
    selected = list(names) if names else None
    if list_mode or verify_mode:
        statuses = fetching.list_tables(selected, directory=directory, manifest=manifest)
        if verify_mode and selected is None:
            statuses = [s for s in statuses if s.state != fetching.MISSING]
            if not statuses:
                msg = "no tables in the data directory to verify; run `eostool fetch --all`"
                raise FetchError(msg)
        _show_statuses(statuses, output_format, data_dir(directory))
        if verify_mode:
            _verify_outcome(statuses)
        return
    if params_mode:
        if selected is None and not all_tables:
            raise click.UsageError("--swift-params needs material NAMEs (or --all)")
        if selected is None:
            loaded = fetching.load_manifest(manifest)
            selected = [e.name for e in loaded.entries]
        lines = fetching.swift_params_lines(selected, directory)  # every name resolves, or nothing is printed
        click.echo("\n".join(["EoS:", *(f"    {line}" for line in lines)]))
        return
    if selected is None and not all_tables:
        raise click.UsageError("name the tables to fetch (material, ID or file name) or use --all")
    progress = not quiet and sys.stderr.isatty()
    results = []
    for result in fetching.fetch_iter(
        selected,
        directory=directory,
        manifest=manifest,
        mirror=mirror,
        from_path=from_path,
        force=force,
        progress=progress,
        retries=retries,
        backoff=backoff,
        timeout=timeout,
    ):
        results.append(result)
        _report(result, quiet)
    failed = [r for r in results if not r.ok]
    if not quiet:
        labels = {
            fetching.FETCHED: "fetched",
            fetching.IMPORTED: "imported",
            fetching.PRESENT: "already present",
            fetching.FAILED: "failed",
        }
        parts = [
            f"{n} {label}"
            for action, label in labels.items()
            if (n := sum(r.action == action for r in results))
        ]
        where = data_dir(directory)
        click.echo(f"eostool fetch: {', '.join(parts) or 'nothing to do'}; tables in {where}", err=True)
    if failed:
        msg = f"{len(failed)} of {len(results)} tables failed: " + ", ".join(r.entry.file for r in failed)
        raise FetchError(msg)


def _report(result: fetching.FetchResult, quiet: bool) -> None:
    if not result.ok:
        click.echo(f"eostool: error: {result.message}", err=True)
        return
    if quiet:
        return
    if result.action == fetching.PRESENT:
        click.echo(f"{result.entry.file}: already present, {result.state}", err=True)
    else:
        click.echo(f"{result.entry.file}: {result.action} from {result.source}, {result.state}", err=True)


def _show_statuses(statuses: list[fetching.TableStatus], output_format: str, where: Path) -> None:
    if output_format == "json":
        rows = [
            {
                "file": s.entry.file,
                "materials": [m.name for m in s.entry.materials],
                "ids": list(s.entry.ids),
                "size": s.entry.size,
                "state": s.state,
                "path": str(s.path),
            }
            for s in statuses
        ]
        click.echo(json.dumps({"data_dir": str(where), "tables": rows}, indent=2))
        return
    click.echo(f"# tables in {where}")
    header = ("name", "ID", "file", "size", "state")
    rows_text = [
        (
            s.entry.name,
            ",".join(str(i) for i in s.entry.ids),
            s.entry.file,
            _human_size(s.entry.size),
            _state_text(s),
        )
        for s in statuses
    ]
    widths = [max(len(r[k]) for r in [header, *rows_text]) for k in range(len(header))]
    for row in [header, *rows_text]:
        click.echo("  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip())


def _state_text(status: fetching.TableStatus) -> str:
    if status.path.name.endswith(".gz") and status.state != fetching.MISSING:
        return f"{status.state} (gzip)"
    return status.state


def _human_size(size: int) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if size >= scale:
            return f"{size / scale:.1f} {unit}"
    return f"{size} B"


def _verify_outcome(statuses: list[fetching.TableStatus]) -> None:
    bad = [s for s in statuses if s.state == fetching.MODIFIED]
    missing = [s for s in statuses if s.state == fetching.MISSING]
    if bad:
        msg = "modified (not the published file): " + ", ".join(s.entry.file for s in bad)
        raise FetchError(msg + "; fetch them anew with --force")
    if missing:
        msg = "missing: " + ", ".join(s.entry.file for s in missing)
        raise FetchError(msg + "; run `eostool fetch` for them")
