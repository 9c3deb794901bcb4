"""The hostile corpus: files, options, outputs and servers meant to break eostool, run against the
real command line (``python -m eostool`` in subprocesses, several at a time).

Each case asserts the exit code, one error line that says what is wrong and names the file, no
traceback, no ``.part`` file left anywhere, and that the files it must not touch are unchanged (the
same bytes, still regular files; devices, FIFOs and symlinks are still what they were). The HTTP
cases run against :class:`hostile_helpers.HostileServer` on 127.0.0.1, one per module; every
subprocess has a timeout, so no case can hang the suite.
"""

from __future__ import annotations

import gzip
import json
import os
import stat
import subprocess
import sys
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
from fetch_helpers import hm80_text, make_manifest, sesame_text
from hostile_helpers import (
    HostileServer,
    gzip_bomb,
    hostile_hdf5,
    sesame_with_counts,
    sesame_with_value,
)

TABLE = sesame_text("SESAME_iron").encode()
HM80 = hm80_text("HM80_ice").encode()
SERVED = {"HM80_ice.txt": HM80, "SESAME_iron_2140.txt": TABLE}
TIMEOUT = 40  # s, for one subprocess: far more than any case needs, so a hang fails instead of stalling
QUICK = ["--retries", "0", "--timeout", "2"]
QUERY_T = ["--rho", "1500", "--T", "500"]
PLOT13 = "plot's own checks of its options and of tables it cannot draw are issue 13's (another branch)"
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
# The corpus

T = {"t.txt": TABLE}
MANIFEST = {"manifest.json": _manifest()}
FETCH = ["fetch", "--dir", "{d}/data", "--manifest", "{d}/manifest.json", *QUICK]

CASES = [
    # --- downloads -----------------------------------------------------------------------------
    Case(
        "fetch-forever",
        [*FETCH, "HM80_ice", "--mirror", "{url}forever/"],
        1,
        "sends more than 867 bytes for HM80_ice.txt",
        "HM80_ice.txt",
        MANIFEST,
    ),
    Case(
        "fetch-gzip-bomb",
        [*FETCH, "HM80_ice", "--mirror", "{url}gzipbomb/"],
        1,
        "sends more than 867 bytes for HM80_ice.txt",
        "HM80_ice.txt",
        MANIFEST,
    ),
    Case(
        "fetch-huge-content-length",
        [*FETCH, "HM80_ice", "--mirror", "{url}huge/"],
        1,
        "sends more than 867 bytes for HM80_ice.txt",
        "HM80_ice.txt",
        MANIFEST,
    ),
    Case(
        "fetch-slow-drip",
        [*FETCH, "HM80_ice", "--mirror", "{url}slow/", "--deadline", "1.5"],
        1,
        "did not send HM80_ice.txt within 1.5 s",
        "HM80_ice.txt",
        MANIFEST,
    ),
    Case(
        "fetch-slow-drip-default-deadline",
        [*FETCH, "HM80_ice", "--mirror", "{url}slow/", "--timeout", "1"],
        1,
        "did not send HM80_ice.txt within",
        "HM80_ice.txt",
        MANIFEST,
    ),
    Case(
        "fetch-redirect-off-host",
        [*FETCH, "HM80_ice", "--mirror", "{url}offhost/"],
        1,
        "redirects to another host",
        "HM80_ice.txt",
        MANIFEST,
    ),
    Case(
        "fetch-redirect-loop",
        [*FETCH, "HM80_ice", "--mirror", "{url}loop/"],
        1,
        "more than 5 redirects",
        "HM80_ice.txt",
        MANIFEST,
    ),
    Case(
        "fetch-password-not-printed",
        [*FETCH, "HM80_ice", "--mirror", "http://user:secret@127.0.0.1:9/"],
        1,
        "cannot connect to 127.0.0.1:9",
        "HM80_ice.txt",
        MANIFEST,
    ),
    Case(
        "fetch-password-wrong-not-printed",
        [*FETCH, "HM80_ice", "--mirror", "{userurl}nope/"],
        1,
        "HTTP 404",
        "HM80_ice.txt",
        MANIFEST,
    ),
    Case(
        "fetch-bad-ipv6-mirror",
        [*FETCH, "HM80_ice", "--mirror", "http://[::1"],
        2,
        "is not a valid URL",
        "--mirror",
        MANIFEST,
    ),
    Case(
        "fetch-bad-port-mirror",
        [*FETCH, "HM80_ice", "--mirror", "http://u:secret@h:x/"],
        2,
        "is not a valid URL",
        "--mirror",
        MANIFEST,
    ),
    Case(
        "fetch-hostless-mirror",
        [*FETCH, "HM80_ice", "--mirror", "http:///x"],
        2,
        "names no host",
        "--mirror",
        MANIFEST,
    ),
    Case(
        "fetch-timeout-nan",
        [*FETCH, "HM80_ice", "--timeout", "nan"],
        2,
        "not a finite number",
        "--timeout",
        MANIFEST,
    ),
    Case(
        "fetch-timeout-inf",
        [*FETCH, "HM80_ice", "--timeout", "inf"],
        2,
        "not a finite number",
        "--timeout",
        MANIFEST,
    ),
    Case(
        "fetch-backoff-inf",
        [*FETCH, "HM80_ice", "--backoff", "inf"],
        2,
        "not a finite number",
        "--backoff",
        MANIFEST,
    ),
    Case(
        "fetch-backoff-negative",
        [*FETCH, "HM80_ice", "--backoff", "-1"],
        2,
        "is not >= 0",
        "--backoff",
        MANIFEST,
    ),
    Case(
        "fetch-manifest-parent-dir",
        [*FETCH, "--all", "--mirror", "{url}ok/"],
        1,
        "is not a plain file name",
        "manifest.json",
        {"manifest.json": _manifest(**{"HM80_ice.txt": {"file": "../escaped.txt"}})},
    ),
    Case(
        "fetch-manifest-absolute",
        [*FETCH, "--all", "--mirror", "{url}ok/"],
        1,
        "is not a plain file name",
        "manifest.json",
        {"manifest.json": _manifest(**{"HM80_ice.txt": {"file": "/tmp/escaped.txt"}})},
    ),
    Case(
        "fetch-manifest-hidden",
        [*FETCH, "--all", "--mirror", "{url}ok/"],
        1,
        "is not a plain file name",
        "manifest.json",
        {"manifest.json": _manifest(**{"HM80_ice.txt": {"file": ".bashrc"}})},
    ),
    Case(
        "fetch-manifest-subdir",
        [*FETCH, "--all", "--mirror", "{url}ok/"],
        1,
        "is not a plain file name",
        "manifest.json",
        {"manifest.json": _manifest(**{"HM80_ice.txt": {"file": "a/HM80_ice.txt"}})},
    ),
    Case(
        "fetch-manifest-newline",
        [*FETCH, "--all", "--mirror", "{url}ok/"],
        1,
        "is not a plain file name",
        "manifest.json",
        {"manifest.json": _manifest(**{"HM80_ice.txt": {"file": "HM80\nice.txt"}})},
    ),
    Case(
        "fetch-manifest-not-json",
        [*FETCH, "--all"],
        1,
        "manifest is not valid JSON",
        "manifest.json",
        {"manifest.json": b'{"url_base": '},
    ),
    Case(
        "fetch-manifest-bad-size",
        [*FETCH, "--all"],
        1,
        "malformed manifest",
        "manifest.json",
        {"manifest.json": _manifest(**{"HM80_ice.txt": {"size": "big"}})},
    ),
    Case(
        "fetch-from-zip-declared-too-large",
        [*FETCH, "HM80_ice", "--from", "{d}/bomb.zip"],
        1,
        "declares",
        "bomb.zip",
        {**MANIFEST, "bomb.zip": _zip({"HM80_ice.txt": HM80 + b" " * (1 << 20)})},
    ),
    Case(
        "fetch-from-zip-gz-member-inflates",
        [*FETCH, "SESAME_iron", "--from", "{d}/bomb.zip"],
        1,
        "holds more than 1136 bytes",
        "bomb.zip",
        {**MANIFEST, "bomb.zip": _zip({"SESAME_iron_2140.txt.gz": gzip_bomb(4 << 20)})},
    ),
    Case(
        "fetch-from-dir-too-large",
        [*FETCH, "HM80_ice", "--from", "{d}/src"],
        1,
        "holds more than 867 bytes",
        "HM80_ice.txt",
        {**MANIFEST, "src/HM80_ice.txt": HM80 * 50},
    ),
    Case(
        "fetch-from-truncated-gz",
        [*FETCH, "HM80_ice", "--from", "{d}/src"],
        1,
        "cannot read",
        "HM80_ice.txt.gz",
        {**MANIFEST, "src/HM80_ice.txt.gz": gzip.compress(HM80)[:-12]},
    ),
    Case(
        "fetch-from-not-an-archive",
        [*FETCH, "HM80_ice", "--from", "{d}/x.bin"],
        1,
        "is not a zip archive (or wheel), nor a directory",
        "x.bin",
        {**MANIFEST, "x.bin": b"\0" * 64},
    ),
    Case(
        "fetch-list-truncated-gz",
        ["fetch", "--list", "--dir", "{d}/data", "--manifest", "{d}/manifest.json"],
        0,
        "unreadable: ",
        "HM80_ice.txt.gz",
        {**MANIFEST, "data/HM80_ice.txt.gz": gzip.compress(HM80)[:-12], "data/SESAME_iron_2140.txt": TABLE},
        stdout=True,
    ),
    Case(
        "fetch-verify-truncated-gz",
        ["fetch", "--verify", "--dir", "{d}/data", "--manifest", "{d}/manifest.json"],
        1,
        "unreadable (truncated or corrupt): HM80_ice.txt",
        "HM80_ice.txt",
        {**MANIFEST, "data/HM80_ice.txt.gz": gzip.compress(HM80)[:-12], "data/SESAME_iron_2140.txt": TABLE},
    ),
    Case(
        "fetch-swift-params-newline-dir",
        ["fetch", "--swift-params", "ANEOS_iron", "--dir", "{d}/a\nplanetary_x: 1"],
        1,
        "has a line break",
        "planetary_x",
    ),
    Case(
        "fetch-swift-params-hash-dir",
        ["fetch", "--swift-params", "ANEOS_iron", "--dir", "{d}/a # b"],
        1,
        "or '#'",
        "a # b",
    ),
    Case(
        "fetch-unknown-material",
        [*FETCH, "ANEOS_irn"],
        1,
        "unknown material 'ANEOS_irn'",
        "ANEOS_irn",
        MANIFEST,
    ),
    Case(
        "fetch-manifest-missing",
        ["fetch", "HM80_ice", "--manifest", "{d}/none.json"],
        2,
        "does not exist",
        "none.json",
    ),
    Case(
        "fetch-redirect-same-host",
        [*FETCH, "HM80_ice", "--mirror", "{url}samehost/"],
        0,
        "HM80_ice.txt: fetched from",
        None,
        MANIFEST,
    ),
    Case(
        "fetch-password-accepted-not-printed",
        [*FETCH, "HM80_ice", "--mirror", "{userurl}auth/"],
        0,
        "HM80_ice.txt: fetched from http://127.0.0.1:",
        None,
        MANIFEST,
    ),
    Case(
        "fetch-password-refused-not-printed",
        [*FETCH, "HM80_ice", "--mirror", "{url}auth/"],
        1,
        "HTTP 401",
        "HM80_ice.txt",
        MANIFEST,
    ),
    # --- outputs ---------------------------------------------------------------------------------
    Case(
        "convert-to-dev-null",
        ["convert", "{d}/t.txt", "--to", "swift", "-o", "/dev/null", "--force"],
        1,
        "is not a regular file",
        "/dev/null",
        T,
    ),
    Case(
        "convert-to-fifo",
        ["convert", "{d}/t.txt", "--to", "swift", "-o", "{d}/f.txt", "--force"],
        1,
        "is not a regular file",
        "f.txt",
        {**T, "f.txt": _fifo},
        ("f.txt",),
    ),
    Case(
        "convert-to-symlink",
        ["convert", "{d}/t.txt", "--to", "swift", "-o", "{d}/l.txt", "--force"],
        1,
        "is a symbolic link",
        "l.txt",
        {**T, "keep.txt": b"keep", "l.txt": _symlink_to("keep.txt")},
        ("keep.txt", "l.txt"),
    ),
    Case(
        "convert-to-directory",
        ["convert", "{d}/t.txt", "--to", "hdf5", "-o", "{d}/out.h5", "--force"],
        2,
        "is a directory",
        "out.h5",
        {**T, "out.h5": _directory},
    ),
    Case(
        "convert-under-a-file",
        ["convert", "{d}/t.txt", "-o", "{d}/afile/x.h5"],
        1,
        "is not a directory",
        "afile/x.h5",
        {**T, "afile": b"x"},
        ("afile",),
    ),
    Case(
        "convert-onto-its-input",
        ["convert", "{d}/t.txt", "--to", "swift", "-o", "{d}/t.txt", "--force"],
        1,
        "would overwrite the input",
        "t.txt",
        T,
        ("t.txt",),
    ),
    Case(
        "convert-onto-its-input-via-link",
        ["convert", "{d}/t.txt", "--to", "swift", "-o", "{d}/hard.txt", "--force"],
        1,
        "is an input of this command",
        "hard.txt",
        {**T, "hard.txt": "hardlink:t.txt"},
        ("t.txt", "hard.txt"),
    ),
    Case(
        "convert-exists-without-force",
        ["convert", "{d}/t.txt", "-o", "{d}/x.h5"],
        1,
        "exists; use --force",
        "x.h5",
        {**T, "x.h5": b"old"},
        ("x.h5",),
    ),
    Case(
        "convert-file-too-large",
        ["convert", "{d}/t.txt", "--to", "swift", "-o", "{d}/x.txt"],
        1,
        "cannot write",
        "x.txt",
        T,
        fsize=256,
    ),
    Case(
        "convert-h5-file-too-large",
        ["convert", "{d}/t.txt", "-o", "{d}/x.h5"],
        1,
        "x.h5",
        "x.h5",
        T,
        fsize=1024,
    ),
    Case(
        "query-to-dev-null",
        ["query", "SESAME_iron", "--table", "{d}/t.txt", *QUERY_T, "-o", "/dev/null", "--force"],
        1,
        "is not a regular file",
        "/dev/null",
        T,
    ),
    Case(
        "query-to-fifo",
        ["query", "SESAME_iron", "--table", "{d}/t.txt", *QUERY_T, "-o", "{d}/f.csv", "--force"],
        1,
        "is not a regular file",
        "f.csv",
        {**T, "f.csv": _fifo},
        ("f.csv",),
    ),
    Case(
        "query-to-symlink",
        ["query", "SESAME_iron", "--table", "{d}/t.txt", *QUERY_T, "-o", "{d}/l.csv", "--force"],
        1,
        "is a symbolic link",
        "l.csv",
        {**T, "keep": b"keep", "l.csv": _symlink_to("keep")},
        ("keep", "l.csv"),
    ),
    Case(
        "query-onto-its-table",
        ["query", "SESAME_iron", "--table", "{d}/t.txt", *QUERY_T, "-o", "{d}/t.txt", "--force"],
        1,
        "is an input of this command",
        "t.txt",
        T,
        ("t.txt",),
    ),
    Case(
        "query-onto-its-table-argument",
        ["query", "{d}/t.txt", "--material", "SESAME_iron", *QUERY_T, "-o", "{d}/t.txt", "--force"],
        1,
        "is an input of this command",
        "t.txt",
        T,
        ("t.txt",),
    ),
    Case(
        "query-onto-its-points",
        ["query", "Til_iron", "--input", "{d}/p.csv", "-o", "{d}/p.csv", "--force"],
        1,
        "is an input of this command",
        "p.csv",
        {"p.csv": b"rho,u\n7800,1e6\n"},
        ("p.csv",),
    ),
    Case(
        "query-under-a-file",
        ["query", "Til_iron", "--rho", "7800", "--u", "1e6", "-o", "{d}/afile/q.csv"],
        1,
        "is not a directory",
        "afile/q.csv",
        {"afile": b"x"},
        ("afile",),
    ),
    Case(
        "query-file-too-large",
        ["query", "Til_iron", "--rho", ",".join(["7800"] * 200), "--u", "1e6", "-o", "{d}/q.csv"],
        1,
        "File too large",
        "q.csv",
        fsize=512,
    ),
    Case(
        "validate-to-dev-null",
        ["validate", "{d}/t.txt", "-o", "/dev/null", "--force"],
        2,
        "is not a regular file",
        "/dev/null",
        T,
    ),
    Case(
        "validate-to-fifo",
        ["validate", "{d}/t.txt", "-o", "{d}/r.txt", "--force"],
        2,
        "is not a regular file",
        "r.txt",
        {**T, "r.txt": _fifo},
        ("r.txt",),
    ),
    Case(
        "validate-to-symlink",
        ["validate", "{d}/t.txt", "-o", "{d}/r.txt", "--force"],
        2,
        "is a symbolic link",
        "r.txt",
        {**T, "keep": b"keep", "r.txt": _symlink_to("keep")},
        ("keep", "r.txt"),
    ),
    Case(
        "validate-onto-its-input",
        ["validate", "{d}/t.txt", "-o", "{d}/t.txt", "--force"],
        2,
        "is one of the files to validate",
        "t.txt",
        T,
        ("t.txt",),
    ),
    Case(
        "validate-junit-onto-its-input",
        ["validate", "{d}/t.txt", "-f", "junit", "-o", "{d}/t.txt", "--force"],
        2,
        "is one of the files to validate",
        "t.txt",
        T,
        ("t.txt",),
    ),
    Case(
        "plot-to-dev-null",
        ["plot", "isotherms", "{d}/t.txt", "-o", "/dev/null", "--force"],
        2,
        "the suffix must be .png, .svg or .pdf",
        "/dev/null",
        T,
    ),
    Case(
        "plot-to-fifo",
        ["plot", "isotherms", "{d}/t.txt", "-o", "{d}/f.png", "--force"],
        1,
        "is not a regular file",
        "f.png",
        {**T, "f.png": _fifo},
        ("f.png",),
    ),
    Case(
        "plot-to-symlink",
        ["plot", "isotherms", "{d}/t.txt", "-o", "{d}/l.png", "--force"],
        1,
        "is a symbolic link",
        "l.png",
        {**T, "keep": b"keep", "l.png": _symlink_to("keep")},
        ("keep", "l.png"),
    ),
    Case(
        "plot-onto-its-input",
        ["plot", "isotherms", "{d}/t.png", "--material", "SESAME_iron", "-o", "{d}/t.png", "--force"],
        1,
        "is an input of this command",
        "t.png",
        {"t.png": TABLE},
        ("t.png",),
    ),
    Case(
        "query-dash-is-stdout",
        ["query", "Til_iron", "--rho", "7800", "--u", "1e6", "-o", "-", "--format", "csv"],
        0,
        "rho",
        None,
        stdout=True,
        absent=("wrote",),
    ),
    Case(
        "validate-dash-is-stdout",
        ["validate", "{d}/t.txt", "-o", "-", "-f", "json"],
        0,
        '"check"',
        None,
        T,
        stdout=True,
    ),
    Case(
        "fetch-force-onto-a-fifo",
        [*FETCH, "HM80_ice", "--mirror", "{url}ok/", "--force"],
        1,
        "is not a regular file",
        "HM80_ice.txt",
        {**MANIFEST, "data/HM80_ice.txt": _fifo},
        ("data/HM80_ice.txt",),
    ),
    Case(
        "fetch-force-onto-a-symlink",
        [*FETCH, "HM80_ice", "--mirror", "{url}ok/", "--force"],
        1,
        "is a symbolic link",
        "HM80_ice.txt",
        {**MANIFEST, "keep.txt": b"keep", "data/HM80_ice.txt": _symlink_to("../keep.txt")},
        ("keep.txt", "data/HM80_ice.txt"),
    ),
    # --- sizes before allocation -----------------------------------------------------------------
    Case(
        "query-huge-counts",
        ["query", "SESAME_iron", "--table", "{d}/h.txt", *QUERY_T],
        1,
        "more than the 445 bytes after them could hold",
        "h.txt",
        {"h.txt": sesame_with_counts("71000000", "37000000").encode()},
    ),
    Case(
        "plot-huge-counts",
        ["plot", "isotherms", "{d}/h.txt", "--material", "SESAME_iron", "-o", "{d}/h.png"],
        1,
        "more than the 445 bytes after them could hold",
        "h.txt",
        {"h.txt": sesame_with_counts("71000000", "37000000").encode()},
    ),
    Case(
        "convert-huge-counts",
        ["convert", "{d}/h.txt", "-o", "{d}/h.h5"],
        1,
        "more than the 445 bytes after them could hold",
        "h.txt",
        {"h.txt": sesame_with_counts("71000000", "37000000").encode()},
    ),
    Case(
        "validate-huge-counts",
        ["validate", "{d}/h.txt"],
        1,
        "the grid sizes on line 14 imply",
        "h.txt",
        {"h.txt": sesame_with_counts("71000000", "37000000").encode()},
        stdout=True,
    ),
    Case(
        "query-negative-counts",
        ["query", "SESAME_iron", "--table", "{d}/h.txt", *QUERY_T],
        1,
        "num_rho must be positive",
        "h.txt",
        {"h.txt": sesame_with_counts("-3", "2").encode()},
    ),
    Case(
        "query-count-one",
        ["query", "SESAME_iron", "--table", "{d}/h.txt", *QUERY_T],
        1,
        "must be at least 2",
        "h.txt",
        {"h.txt": sesame_with_counts("1", "2").encode()},
    ),
    Case(
        "query-gzip-bomb",
        ["query", "SESAME_iron", "--table", "{d}/b.txt.gz", *QUERY_T],
        1,
        "raise it with EOSTOOL_MAX_BYTES",
        "b.txt.gz",
        {"b.txt.gz": gzip_bomb(3 << 20)},
        env={"EOSTOOL_MAX_BYTES": "1M"},
    ),
    Case(
        "validate-gzip-bomb",
        ["validate", "{d}/b.txt.gz"],
        1,
        "decompresses to more than 1 MiB",
        "b.txt.gz",
        {"b.txt.gz": gzip_bomb(3 << 20)},
        env={"EOSTOOL_MAX_BYTES": "1M"},
        stdout=True,
    ),
    Case(
        "convert-gzip-bomb",
        ["convert", "{d}/b.txt.gz", "-o", "{d}/b.h5"],
        1,
        "raise it with EOSTOOL_MAX_BYTES",
        "b.txt.gz",
        {"b.txt.gz": gzip_bomb(3 << 20)},
        env={"EOSTOOL_MAX_BYTES": "1M"},
    ),
    Case(
        "plot-gzip-bomb",
        ["plot", "isotherms", "{d}/b.txt.gz", "--material", "SESAME_iron", "-o", "{d}/b.png"],
        1,
        "raise it with EOSTOOL_MAX_BYTES",
        "b.txt.gz",
        {"b.txt.gz": gzip_bomb(3 << 20)},
        env={"EOSTOOL_MAX_BYTES": "1M"},
    ),
    Case(
        "hm80-gzip-bomb",
        ["query", "HM80_ice", "--table", "{d}/i.txt.gz", "--rho", "1000", "--u", "1e5"],
        1,
        "raise it with EOSTOOL_MAX_BYTES",
        "i.txt.gz",
        {"i.txt.gz": gzip.compress(HM80 + b" " * (3 << 20))},
        env={"EOSTOOL_MAX_BYTES": "1M"},
    ),
    Case(
        "query-truncated-gz",
        ["query", "SESAME_iron", "--table", "{d}/t.txt.gz", *QUERY_T],
        1,
        "not a valid gzip file",
        "t.txt.gz",
        {"t.txt.gz": gzip.compress(TABLE)[:-20]},
    ),
    Case("validate-dev-zero", ["validate", "/dev/zero"], 2, "not a regular file", "/dev/zero", stdout=True),
    Case(
        "validate-fifo",
        ["validate", "{d}/f.txt"],
        2,
        "not a regular file",
        "f.txt",
        {"f.txt": _fifo},
        stdout=True,
    ),
    Case(
        "query-table-dev-zero",
        ["query", "SESAME_iron", "--table", "/dev/zero", *QUERY_T],
        2,
        "not a regular file",
        "/dev/zero",
    ),
    Case(
        "query-table-fifo",
        ["query", "SESAME_iron", "--table", "{d}/f.txt", *QUERY_T],
        2,
        "not a regular file",
        "f.txt",
        {"f.txt": _fifo},
    ),
    Case(
        "query-input-fifo",
        ["query", "Til_iron", "--input", "{d}/f.csv"],
        1,
        "not a regular file",
        "f.csv",
        {"f.csv": _fifo},
    ),
    Case(
        "convert-dev-zero", ["convert", "/dev/zero", "-o", "{d}/z.h5"], 1, "not a regular file", "/dev/zero"
    ),
    Case(
        "plot-fifo",
        ["plot", "isotherms", "{d}/f.txt", "--material", "SESAME_iron", "-o", "{d}/f.png"],
        1,
        "not a regular file",
        "f.txt",
        {"f.txt": _fifo},
    ),
    Case(
        "query-grid-too-large",
        ["query", "Til_iron", "--rho", GRID_10K, "--u", GRID_10K, "--grid"],
        1,
        "raise it with EOSTOOL_MAX_BYTES",
        "grid",
    ),
    Case(
        "convert-tabulation-too-large",
        [
            "convert",
            "Til_iron",
            "--to",
            "swift",
            "--rho-grid",
            "780:31200:100000",
            "--T-grid",
            "100:1e5:100000",
            "-o",
            "{d}/big.txt",
        ],
        1,
        "raise it with EOSTOOL_MAX_BYTES",
        "grid",
    ),
    *[
        Case(
            f"hdf5-{kind}-{command}",
            args,
            1,
            message if command != "validate" else "an HDF5 file, but eostool cannot read it",  # report: brief
            f"{kind}.h5",
            {f"{kind}.h5": _hdf5(kind)},
            stdout=command == "validate",
        )
        for kind, message in (
            ("huge", "points need about"),
            ("string", "holds |S1 data, expected numbers"),
            ("compound", "data, expected numbers"),
            ("string-attr", "malformed eostool HDF5 file"),
            ("loop", "malformed eostool HDF5 file"),
            ("layout", "malformed eostool HDF5 file"),
        )
        for command, args in (
            ("query", ["query", "SESAME_iron", "--table", f"{{d}}/{kind}.h5", *QUERY_T]),
            (
                "plot",
                ["plot", "isotherms", f"{{d}}/{kind}.h5", "--material", "SESAME_iron", "-o", "{d}/x.png"],
            ),
            ("validate", ["validate", f"{{d}}/{kind}.h5"]),
        )
    ],
    # --- warnings and plots ------------------------------------------------------------------------
    Case(
        "plot-findings-small-table", ["plot", "findings", "{d}/t.txt", "-o", "{d}/f.png"], 0, "wrote", None, T
    ),
    Case(
        "query-overflow-no-raw-warning",
        ["query", "Til_iron", "--rho", "1e300,1e-300", "--u", "1e6,1e300"],
        0,
        "points give inf or nan",
        None,
    ),
    Case(
        "plot-isotherms-nan-temperature",
        ["plot", "isotherms", "Til_iron", "--T", "nan", "-o", "{d}/i.png"],
        2,
        "--T",
        "--T",
        absent=("unexpected", "Warning:"),
    ),
    Case(
        "plot-map-equal-levels",
        ["plot", "map", "Til_iron", "--levels", "1,1,1", "-o", "{d}/m.png"],
        2,
        "--levels",
        "--levels",
        absent=("unexpected", "Warning:"),
    ),
    Case(
        "plot-map-bad-mathtext",
        ["plot", "map", "Til_iron", "--title", "$x^$", "-o", "{d}/m.png"],
        1,
        "is not valid matplotlib mathtext",
        "title",
        absent=("unexpected", "Warning:"),
    ),
    Case(
        "plot-map-extreme-range",
        ["plot", "map", "Til_iron", "--rho-range", "1e-300:1e300", "-o", "{d}/m.png"],
        1,
        "spans 600 decades",
        "rho range",
        absent=("unexpected", "Warning:"),
    ),
    Case(
        "plot-isotherms-all-nan-table",
        ["plot", "isotherms", "{d}/n.txt", "--material", "SESAME_iron", "-o", "{d}/i.png"],
        1,
        "n.txt",
        "n.txt",
        {"n.txt": _all_nan_table()},
        xfail=PLOT13,
        absent=("unexpected", "Warning:"),
    ),
    # --- query --input -----------------------------------------------------------------------------
    Case(
        "csv-latin-1",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 3: not UTF-8 text",
        "p.csv",
        {"p.csv": "rho,u\n7800,1e6\n\xe9,1\n".encode("latin-1")},
    ),
    Case(
        "csv-128k-field",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 2: column rho",
        "p.csv",
        {"p.csv": b"rho,u\n" + b"1" * 131_073 + b",1\n"},
    ),
    Case(
        "csv-multiline-record",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 5: column rho: 'x'",
        "p.csv",
        {"p.csv": b'rho,u,note\n7800,1e6,"a\nb"\n7800,1e6,c\nx,1e6,d\n'},
    ),
    Case(
        "csv-nul-bytes",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "p.csv",
        "p.csv",
        {"p.csv": b"rho,u\n7800,1e6\n\0\0,1\n"},
    ),
    Case(
        "csv-empty",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "empty points file",
        "p.csv",
        {"p.csv": b""},
    ),
    Case(
        "csv-header-only",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "no points after the header row",
        "p.csv",
        {"p.csv": b"rho,u\n"},
    ),
    Case(
        "csv-no-rho",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "must include rho and u, or rho and T",
        "p.csv",
        {"p.csv": b"density,u\n7800,1e6\n"},
    ),
    Case(
        "csv-ragged",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 3: expected 2 columns",
        "p.csv",
        {"p.csv": b"rho,u\n7800,1e6\n7800\n"},
    ),
    Case(
        "csv-nan",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 2: column rho",
        "p.csv",
        {"p.csv": b"rho,u\nnan,1e6\n"},
    ),
    Case(
        "csv-negative-density",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 3: column rho",
        "p.csv",
        {"p.csv": b"rho,u\n7800,1e6\n-1,1e6\n"},
    ),
    Case(
        "csv-gzip-bomb",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "not UTF-8 text",
        "p.csv",
        {"p.csv": gzip.compress(b"rho,u\n" + b"7800,1e6\n" * 300_000)},
        env={"EOSTOOL_MAX_BYTES": "1M"},
    ),
    Case(
        "csv-directory",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        2,
        "is a directory",
        "p.csv",
        {"p.csv": _directory},
    ),
    # --- options that are misuse (exit 2) -----------------------------------------------------------
    Case(
        "query-gamma-one",
        ["query", "idg_def", "--rho", "1", "--u", "1", "--gamma", "1"],
        2,
        "is not > 1",
        "--gamma",
    ),
    Case(
        "query-gamma-nan",
        ["query", "idg_def", "--rho", "1", "--u", "1", "--gamma", "nan"],
        2,
        "not a finite number",
        "--gamma",
    ),
    Case(
        "query-gamma-inf",
        ["query", "idg_def", "--rho", "1", "--u", "1", "--gamma", "inf"],
        2,
        "not a finite number",
        "--gamma",
    ),
    Case("query-rho-nan", ["query", "Til_iron", "--rho", "nan", "--u", "1"], 2, "finite", "--rho"),
    Case("query-rho-text", ["query", "Til_iron", "--rho", "lots", "--u", "1"], 2, "lots", "--rho"),
    Case(
        "convert-material-id-huge",
        ["convert", "{d}/t.txt", "--to", "lanl", "--material-id", "99999999999999999999", "-o", "{d}/x.ses"],
        2,
        "is not in the range 1<=x<=99999",
        "--material-id",
        T,
    ),
    Case(
        "convert-material-id-negative",
        ["convert", "{d}/t.txt", "--to", "lanl", "--material-id", "-5", "-o", "{d}/x.ses"],
        2,
        "is not in the range 1<=x<=99999",
        "--material-id",
        T,
    ),
    Case(
        "convert-material-id-zero",
        ["convert", "{d}/t.txt", "--to", "lanl", "--material-id", "0", "-o", "{d}/x.ses"],
        2,
        "is not in the range 1<=x<=99999",
        "--material-id",
        T,
    ),
    # --- bad tables, and what is said about them ------------------------------------------------------
    Case(
        "query-nan-table-warns",
        ["query", "SESAME_iron", "--table", "{d}/n.txt", *QUERY_T],
        0,
        "the table has non-finite values: P[2, 0] is nan",
        "n.txt",
        {"n.txt": sesame_with_value(2, 1, "nan").encode()},
    ),
    Case(
        "query-inf-table-warns",
        ["query", "SESAME_iron", "--table", "{d}/n.txt", *QUERY_T],
        0,
        "the table has non-finite values: u[0, 1] is inf",
        "n.txt",
        {"n.txt": sesame_with_value(3, 0, "inf").encode()},
    ),
    Case(
        "query-overflow-one-warning",
        ["query", "Til_iron", "--rho", "1e300", "--u", "1e6"],
        0,
        "1 of 1 points give inf or nan",
        None,
    ),
    Case(
        "query-binary-table",
        ["query", "SESAME_iron", "--table", "{d}/x.txt", *QUERY_T],
        1,
        "not a table eostool recognises",
        "x.txt",
        {"x.txt": bytes(range(256)) * 4},
    ),
    Case(
        "query-empty-table",
        ["query", "SESAME_iron", "--table", "{d}/x.txt", *QUERY_T],
        1,
        "x.txt",
        "x.txt",
        {"x.txt": b""},
    ),
    Case(
        "query-table-words",
        ["query", "SESAME_iron", "--table", "{d}/x.txt", *QUERY_T],
        1,
        "expected a number",
        "x.txt",
        {"x.txt": sesame_with_value(1, 2, "banana").encode()},
    ),
    Case(
        "query-table-truncated",
        ["query", "SESAME_iron", "--table", "{d}/x.txt", *QUERY_T],
        1,
        "x.txt",
        "x.txt",
        {"x.txt": TABLE[: len(TABLE) // 2]},
    ),
    Case(
        "validate-binary",
        ["validate", "{d}/x.txt"],
        1,
        "x.txt",
        "x.txt",
        {"x.txt": bytes(range(256)) * 4},
        stdout=True,
    ),
    Case(
        "convert-binary",
        ["convert", "{d}/x.txt", "-o", "{d}/x.h5"],
        1,
        "not a table eostool recognises",
        "x.txt",
        {"x.txt": bytes(range(256)) * 4},
    ),
    Case(
        "convert-truncated-gz",
        ["convert", "{d}/t.txt.gz", "-o", "{d}/x.h5"],
        1,
        "t.txt.gz",
        "t.txt.gz",
        {"t.txt.gz": gzip.compress(TABLE)[:-20]},
    ),
    Case(
        "query-directory-table",
        ["query", "SESAME_iron", "--table", "{d}/dir", *QUERY_T],
        2,
        "not a regular file",
        "dir",
        {"dir": _directory},
    ),
    Case("validate-missing", ["validate", "{d}/none.txt"], 2, "No such file", "none.txt", stdout=True),
    Case(
        "query-missing-table",
        ["query", "SESAME_iron", "--table", "{d}/none.txt", *QUERY_T],
        2,
        "none.txt",
        "none.txt",
    ),
    # --- file names that are not UTF-8 ------------------------------------------------------------------
    *[
        Case(
            f"non-utf8-name-{fmt}",
            ["validate", "{bad}", "-f", fmt, "-o", f"{{d}}/r.{fmt}"],
            0,
            "wrote the",
            f"r.{fmt}",
            {"bad\udcff.txt": TABLE},
        )
        for fmt in ("text", "junit", "github", "json")
    ],
    Case(
        "non-utf8-name-convert-h5",
        ["convert", "{bad}", "-o", "{d}/x.h5"],
        0,
        "",
        None,
        {"bad\udcff.txt": TABLE},
    ),
    Case(
        "non-utf8-name-query",
        ["query", "SESAME_iron", "--table", "{bad}", *QUERY_T],
        0,
        "",
        None,
        {"bad\udcff.txt": TABLE},
    ),
    Case(
        "non-utf8-name-bad-table",
        ["query", "SESAME_iron", "--table", "{bad}", *QUERY_T],
        1,
        "not a table eostool recognises",
        "bad",
        {"bad\udcff.txt": b"nonsense\n"},
    ),
]


# --------------------------------------------------------------------------------------------------
# Running


def _make(d: Path, name: str, spec: Any) -> None:
    path = d / name
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(spec, bytes):
        path.write_bytes(spec)
    elif isinstance(spec, str) and spec.startswith("hardlink:"):
        os.link(d / spec.removeprefix("hardlink:"), path)
    else:
        spec(path)


def _snapshot(path: Path) -> tuple:
    info = os.lstat(path)
    kind = stat.S_IFMT(info.st_mode)
    if stat.S_ISLNK(info.st_mode):
        return kind, os.readlink(path)
    if stat.S_ISREG(info.st_mode):
        return kind, path.read_bytes()
    return (kind,)


def _part_files(d: Path) -> list[str]:
    return sorted(str(p) for p in d.rglob("*.part"))


RUNNER = Path(__file__).with_name("hostile_runner.py")


def _prepare(case: Case, d: Path, servers: dict[str, str]) -> dict[str, Any]:
    """Make the case's files; the run (for hostile_runner.py) and what to compare afterwards."""
    d.mkdir(parents=True)
    for name, spec in case.files.items():
        _make(d, name, spec)
    values = {"d": str(d), "data": str(d / "data"), "bad": _bad_utf8_name(d), **servers}
    env = {
        **os.environ,
        "EOSTOOL_DATA_DIR": str(d / "data"),
        "NO_PROXY": "127.0.0.1",
        "no_proxy": "127.0.0.1",
    }
    for key in ("EOSTOOL_MIRROR", "EOSTOOL_DEBUG", "EOSTOOL_MAX_BYTES"):
        env.pop(key, None)
    env.update(case.env)
    return {
        "argv": [a.format(**values) for a in case.args],
        "cwd": str(d),
        "env": env,
        "fsize": case.fsize,
        "timeout": TIMEOUT,
        "stdout": str(d.parent / f"{d.name}.out"),
        "stderr": str(d.parent / f"{d.name}.err"),
        "before": {name: _snapshot(d / name) for name in case.unchanged},
    }


def _result(case: Case, d: Path, run: dict[str, Any], code: int) -> dict[str, Any]:
    after = {name: _snapshot(d / name) if os.path.lexists(d / name) else None for name in case.unchanged}
    return {
        "code": code,
        "stderr": Path(run["stderr"]).read_bytes().decode("utf-8", "backslashreplace"),
        "stdout": Path(run["stdout"]).read_bytes().decode("utf-8", "backslashreplace"),
        "parts": _part_files(d),
        "changed": [name for name in case.unchanged if run["before"][name] != after[name]],
    }


def _run_cases(cases: list[Case], root: Path, servers: dict[str, str], *, forked: bool) -> dict[str, Any]:
    """Run ``cases``: with ``forked``, as children of one warmed-up interpreter (hostile_runner.py,
    four at a time); else each as ``python -m eostool``, one after the other."""
    dirs = [root / f"case{i:03d}" for i in range(len(cases))]
    runs = [_prepare(case, d, servers) for case, d in zip(cases, dirs, strict=True)]
    if forked:
        payload = json.dumps([{k: v for k, v in r.items() if k != "before"} for r in runs])
        proc = subprocess.run(
            [sys.executable, str(RUNNER), "--jobs", "4"],
            input=payload.encode(),
            capture_output=True,
            timeout=TIMEOUT * 4,
            check=True,
        )
        codes = json.loads(proc.stdout)
    else:
        codes = []
        for run in runs:
            with open(run["stdout"], "wb") as out, open(run["stderr"], "wb") as err:
                codes.append(
                    subprocess.run(
                        [sys.executable, "-m", "eostool", *run["argv"]],
                        stdout=out,
                        stderr=err,
                        cwd=run["cwd"],
                        env=run["env"],
                        timeout=TIMEOUT,
                        check=False,
                    ).returncode
                )
    return {
        case.id: _result(case, d, run, code)
        for case, d, run, code in zip(cases, dirs, runs, codes, strict=True)
    }


@pytest.fixture(scope="module")
def servers():
    """The hostile server, and the other host its ``offhost/`` redirects point to."""
    with HostileServer(SERVED) as other, HostileServer(SERVED, redirect_to=other.url) as server:
        yield {"url": server.url, "userurl": server.url.replace("http://", "http://user:secret@")}, other


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory, servers):
    """Every case run once."""
    urls, other = servers
    results = _run_cases(CASES, tmp_path_factory.mktemp("hostile"), urls, forked=True)
    results["<off-host requests>"] = list(other.requests)
    return results


def test_the_corpus_has_at_least_100_cases():
    assert len(CASES) >= 100
    assert len({c.id for c in CASES}) == len(CASES)


def _param(case: Case) -> Any:
    marks = [pytest.mark.xfail(reason=case.xfail, strict=False)] if case.xfail else []
    return pytest.param(case, id=case.id, marks=marks)


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_hostile_case(case, outcomes):
    _check(case, outcomes[case.id])


def _check(case: Case, result: dict[str, Any]) -> None:
    stderr = result["stderr"]
    said = result["stdout"] if case.stdout else stderr
    assert "Traceback" not in stderr, stderr
    assert result["code"] == case.code, stderr
    assert case.message in said, said
    errors = [
        line
        for line in stderr.splitlines()
        if line.startswith(("eostool: error", "Error:", "eostool: failed"))
    ]
    assert len(errors) <= 1, stderr
    if case.names is not None:
        named = errors[0] if errors and not case.stdout else said
        assert case.names in named, said
    assert "secret" not in stderr + result["stdout"]
    assert not [text for text in case.absent if text in stderr], stderr
    assert result["parts"] == []
    assert result["changed"] == []


def test_no_redirect_reached_the_other_host(outcomes):
    assert outcomes["<off-host requests>"] == []


#: Cases also run as plain ``python -m eostool`` processes: the fork runner must change nothing.
PLAIN = ("fetch-gzip-bomb", "convert-to-fifo", "query-huge-counts", "csv-latin-1", "non-utf8-name-junit")


def test_plain_processes_behave_as_the_forked_ones(tmp_path, servers):
    urls, _ = servers
    cases = [c for c in CASES if c.id in PLAIN]
    plain = _run_cases(cases, tmp_path, urls, forked=False)
    for case in cases:
        _check(case, plain[case.id])
