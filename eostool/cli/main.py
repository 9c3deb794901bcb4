"""The ``eostool`` command group: logging, lazy subcommands, and the one place errors become exit codes.

Exit codes: 0 success; 1 an eostool error (bad file, unknown material, failed download, validation
errors); 2 misuse (click's UsageError / BadParameter). Tracebacks are shown only with ``-vv``.
"""

from __future__ import annotations

import contextlib
import importlib
import logging
import os
import signal
import sys
from typing import Any

import click

from eostool._version import __version__
from eostool.errors import EosToolError

#: Subcommand name -> "module:attribute"; modules are imported only when their command runs.
SUBCOMMANDS = {
    "convert": "eostool.cli.convert:convert",
    "fetch": "eostool.cli.fetch:fetch",
    "hugoniot": "eostool.cli.hugoniot:hugoniot",
    "isentrope": "eostool.cli.isentrope:isentrope",
    "plot": "eostool.cli.plot:plot",
    "query": "eostool.cli.query:query",
    "validate": "eostool.cli.validate:validate",
}


class _StderrHandler(logging.Handler):
    """Writes ``eostool: <level>: <message>`` to whatever stderr is when the record arrives."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            click.echo(f"eostool: {record.levelname.lower()}: {record.getMessage()}", err=True)
        except Exception:  # a logging handler must never raise
            self.handleError(record)


def configure_logging(verbosity: int) -> None:
    """Send eostool's log records to stderr: warnings by default, more with -v, fewer with -q.

    Records still propagate, so an application (or pytest) that configures the root logger sees them.
    """
    level = {-1: logging.ERROR, 0: logging.WARNING, 1: logging.INFO}.get(verbosity, logging.DEBUG)
    logger = logging.getLogger("eostool")
    for handler in [h for h in logger.handlers if isinstance(h, _StderrHandler)]:
        logger.removeHandler(handler)
    logger.addHandler(_StderrHandler())
    logger.setLevel(level)


class EosToolGroup(click.Group):
    """A click group that imports subcommands lazily and turns library errors into one-line messages."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(SUBCOMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        target = SUBCOMMANDS.get(cmd_name)
        if target is None:
            return None
        module_name, attribute = target.split(":")
        return getattr(importlib.import_module(module_name), attribute)

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except BrokenPipeError:
            # the reader of our output went away (`eostool ... | head`): stop quietly
            sys.stderr = open(os.devnull, "w")  # noqa: SIM115 - silence the flush at exit
            ctx.exit(1)
        except (EosToolError, OSError) as err:
            if (ctx.obj or {}).get("verbosity", 0) >= 2:
                raise
            from eostool.cli.options import OPTION_NAMES

            message = err.render(OPTION_NAMES) if isinstance(err, EosToolError) else str(err)
            click.echo(f"eostool: error: {message or type(err).__name__}", err=True)
            ctx.exit(1)


@click.group(cls=EosToolGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.option("-v", "--verbose", count=True, help="More messages; -vv also shows tracebacks.")
@click.option("-q", "--quiet", is_flag=True, help="Only errors; no progress bars.")
@click.version_option(__version__, prog_name="eostool")
@click.pass_context
def cli(ctx: click.Context, verbose: int, quiet: bool) -> None:
    """Fetch, validate, convert, query and plot the EoS tables of SWIFT's planetary equations of state.

    All quantities are SI: rho in kg/m^3, T in K, u in J/kg, P in Pa, c in m/s, s in J/K/kg.

    \b
    $ eostool query Til_iron --rho 7800 --u 1e6
    $ eostool fetch ANEOS_iron
    $ eostool validate tables/*.txt
    """
    verbosity = -1 if quiet else verbose
    ctx.ensure_object(dict)
    ctx.obj["verbosity"] = verbosity
    ctx.obj["quiet"] = quiet
    configure_logging(verbosity)


def _exit_on_sigterm() -> None:
    """Make SIGTERM raise SystemExit, so that ``finally`` blocks remove temporary files on ``kill``."""

    def handler(signum: int, frame: Any) -> None:
        raise SystemExit(128 + signum)

    with contextlib.suppress(ValueError):  # not the main thread: leave the handler alone
        signal.signal(signal.SIGTERM, handler)


def main() -> None:
    """Entry point for ``python -m eostool`` and the ``eostool`` script."""
    _exit_on_sigterm()
    cli(prog_name="eostool")
