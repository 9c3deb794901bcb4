"""Errors raised by eostool's library code.

Every error the library raises on bad input derives from :class:`EosToolError`. The command line turns
them into one-line messages and exit code 1; nothing here knows about click.
"""

from __future__ import annotations

import importlib
import logging
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any


class EosToolError(Exception):
    """Base class of every error eostool raises on bad input or an impossible request.

    ``argument`` names the Python argument (or a tuple of them) the message refers to, written
    ``name=VALUE`` or ``name=`` in the text, so that a front end can name its own option instead:
    see :meth:`render`.
    """

    def __init__(self, *args: object, argument: str | tuple[str, ...] | None = None):
        super().__init__(*args)
        self.argument = argument

    def render(self, option_names: Mapping[str, str]) -> str:
        """The message in a front end's words: see :func:`name_argument`."""
        return name_argument(str(self) or type(self).__name__, self.argument, option_names)


def name_argument(text: str, argument: str | tuple[str, ...] | None, option_names: Mapping[str, str]) -> str:
    """``text`` with each ``argument=VALUE`` written as the front end's option: ``table=FILE`` becomes
    ``--table FILE``, ``force=True`` and a bare ``rho_grid=`` become ``--force`` and ``--rho-grid``
    when ``option_names`` maps ``table`` to ``--table`` and so on."""
    names = (argument,) if isinstance(argument, str) else argument or ()
    for name in names:
        option = option_names.get(name)
        if option is None:
            continue
        text = re.sub(rf"\b{re.escape(name)}=(True\b|(?=[\s,;)]|$))", option, text)
        text = re.sub(rf"\b{re.escape(name)}=", f"{option} ", text)
    return text


def warn(notes: list[str] | None, message: str) -> None:
    """A warning for the user: added to ``notes`` when the caller collects them (to show as data, next
    to the file it concerns), else logged on the ``eostool`` logger."""
    if notes is not None:
        notes.append(message)
    else:
        logging.getLogger("eostool").warning("%s", message)


class MaterialError(EosToolError):
    """An unknown material name or ID, or a material used in a way it does not support."""


class TableNotFoundError(EosToolError):
    """A material needs a table file that is not where eostool looks for it."""


class FormatError(EosToolError):
    """A file that does not parse as the format it is read as.

    ``path`` and ``line`` (1-based, or None) are kept so that callers can report them; the message
    already names both, e.g. ``SESAME_iron_2140.txt, line 17: expected 4 numbers, found 3``.
    """

    def __init__(
        self,
        message: str,
        path: str | Path | None = None,
        line: int | None = None,
        *,
        argument: str | tuple[str, ...] | None = None,
    ):
        self.path = None if path is None else Path(path)
        self.line = line
        self.reason = message
        where = ""
        if path is not None:
            where = f"{self.path}"
            if line is not None:
                where += f", line {line}"
            where += ": "
        super().__init__(where + message, argument=argument)


class InputError(EosToolError, ValueError):
    """Values passed to an evaluation function that are not numbers or do not broadcast together."""


class UnsupportedError(EosToolError):
    """A quantity or conversion the chosen EoS or format does not provide."""


class FetchError(EosToolError):
    """A table could not be downloaded, imported or verified."""


class OutputExistsError(EosToolError):
    """An output file already exists and ``force`` was not given."""


def require(module: str, extra: str, feature: str) -> Any:
    """Import an optional dependency, or say in one line which extra installs it."""
    try:
        return importlib.import_module(module)
    except ImportError:
        msg = f"{feature} needs {module.split('.')[0]}: pip install 'eostool[{extra}]'"
        raise UnsupportedError(msg) from None


class OutputError(EosToolError):
    """An output that cannot be written: not a regular file, an input of the same run, a full disk,
    or a file another process created meanwhile. The message names the user's path."""
