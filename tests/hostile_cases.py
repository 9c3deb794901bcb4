"""The hostile corpus, part 0: what a case is, and the builders of hostile files the cases share
(the cases are in hostile_cases_net.py, hostile_cases_out.py and hostile_cases_in.py; they are run
by test_hostile.py).

Each case asserts the exit code, one error line that says what is wrong and names the file, no
traceback, no ``.part`` file left anywhere, and that the files it must not touch are unchanged (the
same bytes, still regular files; devices, FIFOs and symlinks are still what they were). The HTTP
cases run against :class:`hostile_helpers.HostileServer` on 127.0.0.1, one per module; every
subprocess has a timeout, so no case can hang the suite.
"""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fetch_helpers import hm80_text, make_manifest, sesame_text
from hostile_helpers import (
    hostile_hdf5,
)

TABLE = sesame_text("SESAME_iron").encode()
HM80 = hm80_text("HM80_ice").encode()
SERVED = {"HM80_ice.txt": HM80, "SESAME_iron_2140.txt": TABLE}
TIMEOUT = 40  # s, for one subprocess: far more than any case needs, so a hang fails instead of stalling
QUICK = ["--retries", "0", "--timeout", "2"]
QUERY_T = ["--rho", "1500", "--T", "500"]
GRID_10K = ",".join(["1000"] * 10_000)


@dataclass
class Case:
    """One hostile run: ``args`` (``{d}`` is the case's directory, ``{url}`` the hostile server,
    ``{data}`` the data directory), the exit ``code``, a ``message`` the error says, the ``names``
    it must name, the ``files`` made first, those that must stay ``unchanged``, extra ``env``."""

    id: str
    args: list[str]
    code: int
    message: str
    names: str | None = None
    files: dict[str, Any] = field(default_factory=dict)
    unchanged: tuple[str, ...] = ()
    env: dict[str, str] = field(default_factory=dict)
    fsize: int | None = None
    stdout: bool = False  # the message is on stdout (a validate report), not stderr
    absent: tuple[str, ...] = ("Warning:", "warnings.warn")  # never on stderr (raw Python warnings)
    xfail: str | None = None  # why the case is known to fail still (another issue's work)


def _manifest(**overrides: Any) -> bytes:
    data = make_manifest(SERVED, "http://127.0.0.1:9/")
    for item in data["tables"]:
        item.update(overrides.get(item["file"], {}))
    return json.dumps(data).encode()


def _zip(members: dict[str, bytes], declared: dict[str, int] | None = None) -> bytes:
    import io

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def _fifo(path: Path) -> None:
    os.mkfifo(path)


def _symlink_to(target: str):
    def make(path: Path) -> None:
        path.symlink_to(target)

    return make


def _directory(path: Path) -> None:
    path.mkdir()


def _hdf5(kind: str):
    return lambda path: hostile_hdf5(path, kind)


def _all_nan_table() -> bytes:
    text = sesame_text("SESAME_iron")
    lines = text.splitlines()
    start = len(lines) - 6  # the six u P c s rows
    for i in range(start, len(lines)):
        lines[i] = "nan nan nan nan "
    return ("\n".join(lines) + "\n").encode()


def _bad_utf8_name(d: Path) -> str:
    return os.fsdecode(bytes(d) + b"/bad\xff.txt")


# --------------------------------------------------------------------------------------------------
# Shared pieces of the cases

T = {"t.txt": TABLE}
MANIFEST = {"manifest.json": _manifest()}
FETCH = ["fetch", "--dir", "{d}/data", "--manifest", "{d}/manifest.json", *QUICK]
