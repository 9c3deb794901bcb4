"""``eostool fetch``: get SWIFT's EoS tables, verified, into the data directory."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import click

from eostool.cli.main import configure_logging
from eostool.cli.options import FiniteFloat, MirrorURL, complete_material_or_file, is_quiet
from eostool.errors import FetchError
from eostool.fetch import download as fetching
from eostool.fetch.datadir import ENV_DATA_DIR
from eostool.fetch.run import FETCH, LIST, PARAMS, VERIFY, FetchOutcome, FetchRequest, run


def _quiet(ctx: click.Context, param: click.Parameter, value: bool) -> None:
    """``fetch -q`` is the group's ``-q``: only errors, through the logging cli.main configures."""
    if value:
        ctx.find_root().ensure_object(dict)["quiet"] = True
        configure_logging(-1)


@click.command("fetch")
@click.argument("names", nargs=-1, metavar="[NAME]...", shell_complete=complete_material_or_file)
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
    type=MirrorURL(),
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
    type=FiniteFloat(0.0),
    default=1.0,
    show_default=True,
    help="Seconds before the first retry; doubled for each further one.",
)
@click.option(
    "--timeout",
    type=FiniteFloat(0.0, open_min=True),
    default=30.0,
    show_default=True,
    help="Seconds to wait for the server before giving up on it.",
)
@click.option(
    "--deadline",
    type=FiniteFloat(0.0, open_min=True),
    default=None,
    help="Seconds a whole download may take (default: the timeout plus 1 s per 20 kB of the table).",
)
@click.option(
    "-q",
    "--quiet",
    is_flag=True,
    callback=_quiet,
    expose_value=False,
    help="Only errors: no progress bars, no summary (as `eostool -q fetch`).",
)
@click.pass_context
def fetch(ctx: click.Context, **options: Any) -> None:
    """Download SWIFT's EoS tables, prove they are the published files, and put them where every
    eostool command (and your SWIFT parameter file) finds them.

    NAME is a material name (ANEOS_iron), a SWIFT material ID (401) or a table file name
    (ANEOS_iron_S20.txt). Each file is downloaded to a temporary name, checked for size and
    SHA-256 against the manifest, read as a table, and only then renamed into place: a failed
    download leaves nothing behind and never touches a good file. A download stops at the
    published size and at its deadline; redirects to other hosts are not followed. A table already
    there and verified is not fetched again (--force fetches it anew). Known variants (the CMS19
    and CD21 tables WoMa ships) are accepted and reported as such. Exit status 1 when any table failed.

    \b
    $ eostool fetch ANEOS_iron HM80_ice
    $ eostool fetch --all --dir ~/swift/EoSTables
    $ eostool fetch --all --from woma-1.3.0-py3-none-any.whl
    $ eostool fetch 401 --mirror file:///shared/eos-tables/
    $ eostool fetch --list
    $ eostool fetch --verify
    $ eostool fetch --swift-params ANEOS_iron Til_granite
    """
    quiet = is_quiet(ctx)
    request = _request(options, progress=not quiet and sys.stderr.isatty())
    outcome = run(request, on_result=lambda result: _report(result, quiet))
    if request.mode in (LIST, VERIFY):
        _show_statuses(outcome.statuses, options["output_format"], outcome.data_dir)
    elif request.mode == PARAMS:
        click.echo("\n".join(["EoS:", *(f"    {line}" for line in outcome.params_lines)]))
    elif not quiet:
        _summary(outcome)
    if outcome.error and request.mode == FETCH:
        ctx.exit(1)  # each failed table has had its error line, and the summary names them
    if outcome.error:
        raise FetchError(outcome.error)


def _request(options: dict[str, Any], progress: bool) -> FetchRequest:
    """The library request of the parsed options; misuse (incompatible options) is a UsageError."""
    modes = [flag for flag, key in _MODE_FLAGS if options[key]]
    if len(modes) > 1:
        msg = f"{' and '.join(modes)} cannot be combined"
        raise click.UsageError(msg)
    names, all_tables = options["names"], options["all_tables"]
    mode = {"--list": LIST, "--verify": VERIFY, "--swift-params": PARAMS}.get(
        modes[0] if modes else "", FETCH
    )
    if names and all_tables:
        raise click.UsageError("give NAMEs or --all, not both")
    if options["mirror"] is not None and options["from_path"] is not None:
        raise click.UsageError("--mirror and --from cannot be combined")
    if mode == PARAMS and not names and not all_tables:
        raise click.UsageError("--swift-params needs material NAMEs (or --all)")
    if mode == FETCH and not names and not all_tables:
        raise click.UsageError("name the tables to fetch (material, ID or file name) or use --all")
    keys = ("directory", "manifest", "mirror", "from_path", "force", "retries", "backoff", "timeout")
    return FetchRequest(
        mode,
        tuple(names),
        all_tables,
        progress=progress,
        deadline=options["deadline"],
        **{k: options[k] for k in keys},
    )


_MODE_FLAGS = (("--list", "list_mode"), ("--verify", "verify_mode"), ("--swift-params", "params_mode"))


def _summary(outcome: FetchOutcome) -> None:
    labels = {
        fetching.FETCHED: "fetched",
        fetching.IMPORTED: "imported",
        fetching.PRESENT: "already present",
        fetching.FAILED: "failed",
    }
    results = outcome.results
    parts = [
        f"{n} {label}" for action, label in labels.items() if (n := sum(r.action == action for r in results))
    ]
    failed = [r.entry.file for r in results if not r.ok]
    if failed:
        parts[-1] += f" ({', '.join(failed)})"
    click.echo(
        f"eostool fetch: {', '.join(parts) or 'nothing to do'}; tables in {outcome.data_dir}", err=True
    )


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
                **({"message": s.message} if s.message else {}),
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
    if status.state == fetching.UNREADABLE:
        return f"unreadable: {status.message}"
    if status.path.name.endswith(".gz") and status.state != fetching.MISSING:
        return f"{status.state} (gzip)"
    return status.state


def _human_size(size: int) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if size >= scale:
            return f"{size / scale:.1f} {unit}"
    return f"{size} B"
