"""The one grammar of SWIFT's text tables (SESAME-style and HM80): a lenient scan with located diagnostics.

SWIFT v2026.04 reads a SESAME-style table by skipping 12 lines with ``getc`` (``skip_lines`` in
``src/equation_of_state/planetary/sesame.h``, no length limit) and then taking whitespace-separated
numbers with ``fscanf`` (``load_table_SESAME``); it reads an HM80 table's 11 header lines with
``fgets(buffer, 100, f)`` before its ``fscanf`` calls (``load_table_HM80`` in ``hm80.h``), so a
header line longer than 98 characters is split in two. :func:`scan_text` models both readers: it
finds the header and the numbers where the file has them, builds the table and records every
problem as a :class:`~eostool.formats.swift_body.Diagnostic` (line, column, what was expected, what
was found, and whether SWIFT fails on it too). The strict readers (:func:`eostool.formats.swift.read`,
:func:`eostool.formats.hm80.read`) raise on the first error (:func:`raise_first_error`); validation
reports them all. Every header rule and constant of the two formats is defined here.
"""

from __future__ import annotations

import datetime
import re
from pathlib import Path

from eostool.errors import FormatError
from eostool.files import HEAD_BYTES, read_buffer, read_head
from eostool.formats.swift_body import (
    HM80_KIND,
    MAX_LISTED,
    SESAME_KIND,
    Diagnostic,
    TextScan,
    Token,
    scan_hm80_body,
    scan_sesame_body,
    show_token,
)
from eostool.formats.swift_numbers import PAD

__all__ = ["HM80_KIND", "SESAME_KIND", "Diagnostic", "TextScan"]

#: Header lines SWIFT skips before the version_date (``load_table_SESAME``: ``skip_lines(f, 12)``).
SESAME_HEADER_LINES = 12
#: Header lines SWIFT reads with fgets before the version_date (``load_table_HM80``).
HM80_HEADER_LINES = 11
HEADER_LINES = {SESAME_KIND: SESAME_HEADER_LINES, HM80_KIND: HM80_HEADER_LINES}
#: SWIFT's ``char buffer[100]`` for ``fgets(buffer, 100, f)`` (``load_table_HM80``).
SWIFT_LINE_BUFFER = 100
#: Bytes one fgets call takes, the line end included.
FGETS_BYTES = SWIFT_LINE_BUFFER - 1
#: Longest HM80 header line (characters, without the line end) that SWIFT's fgets reads whole.
MAX_HEADER_CHARS = FGETS_BYTES - 1
#: Bytes read to recognise a file whose first 4 KB end inside the header (long comment lines).
IDENTIFY_BYTES = 1 << 20
#: Lines searched for the first number (the version_date) by the lenient scan.
SCAN_LINES = 200
_INT = re.compile(rb"[+-]?\d+")
_TOKEN = re.compile(rb"\S+")
_NUMBER = re.compile(rb"[+-]?(\d+\.?\d*([eE][+-]?\d+)?|\.\d+([eE][+-]?\d+)?|nan|inf(inity)?)", re.IGNORECASE)
_KIND_NAME = {SESAME_KIND: "SESAME", HM80_KIND: "HM80"}
_HOW_SWIFT_SKIPS = {
    SESAME_KIND: "skips exactly 12 lines",
    HM80_KIND: "reads 11 header lines with fgets into a 100-byte buffer",
}


def is_real_date(value: int) -> bool:
    """Whether ``value`` is an 8-digit YYYYMMDD calendar date (the form of SWIFT's version_date)."""
    text = str(value)
    if len(text) != 8:
        return False
    try:
        datetime.date(int(text[:4]), int(text[4:6]), int(text[6:]))
    except ValueError:
        return False
    return True


def decode_header_line(raw: bytes, kind: str) -> str:
    """A header line as the readers keep it: UTF-8 (undecodable bytes kept) for SESAME-style
    tables, latin-1 for HM80 (as the writers encode them), without a ``\\r`` line end."""
    raw = bytes(raw).removesuffix(b"\r")
    return raw.decode("utf-8", "surrogateescape") if kind == SESAME_KIND else raw.decode("latin-1")


# --- lines ---------------------------------------------------------------------------------------


def _first_lines(buf: bytes | bytearray, size: int, count: int) -> list[tuple[int, int]]:
    """(start, end) byte offsets of the first ``count`` lines (end excludes the newline)."""
    spans = []
    pos = 0
    while pos < size and len(spans) < count:
        end = buf.find(b"\n", pos, size)
        if end < 0:
            end = size
        spans.append((pos, end))
        pos = end + 1
    return spans


def _line_number(buf: bytes | bytearray, offset: int) -> int:
    return buf.count(b"\n", 0, offset) + 1


def _data_start(buf: bytes | bytearray, spans: list[tuple[int, int]]) -> int | None:
    """Index of the first line whose first token is a number (the version_date line)."""
    for index, (start, end) in enumerate(spans):
        tokens = bytes(buf[start:end]).split(maxsplit=1)
        if tokens and _NUMBER.fullmatch(tokens[0]):
            return index
    return None


def _head_tokens(buf: bytes | bytearray, offset: int, size: int, count: int) -> list[Token]:
    """Up to ``count`` tokens from ``offset``: (token, line, column, end offset)."""
    tokens: list[Token] = []
    line = _line_number(buf, offset)
    for match in _TOKEN.finditer(buf, offset, size):
        line += buf.count(b"\n", offset, match.start())
        offset = match.start()
        column = offset - (buf.rfind(b"\n", 0, offset) + 1) + 1
        tokens.append((match.group(0), line, column, match.end()))
        if len(tokens) == count:
            break
    return tokens


def _swift_skip(buf: bytes | bytearray, size: int, kind: str) -> int | None:
    """Where SWIFT's reader starts its fscanf calls after the header; None if its header read fails."""
    pos = 0
    if kind == SESAME_KIND:
        for _ in range(SESAME_HEADER_LINES):
            end = buf.find(b"\n", pos, size)
            pos = size if end < 0 else end + 1
        return pos
    for _ in range(HM80_HEADER_LINES):
        if pos >= size:
            return None
        end = buf.find(b"\n", pos, min(pos + FGETS_BYTES, size))
        pos = min(pos + FGETS_BYTES, size) if end < 0 else end + 1
    return pos


# --- recognising the kind --------------------------------------------------------------------------


def choose_kind(data: bytes | bytearray, hint: str | None = None) -> tuple[str, bool]:
    """The kind of SWIFT text (``"swift"`` or ``"hm80"``) the content shows, and whether that is definite.

    The line after the version_date holds 2 numbers in SESAME-style tables and 6 in HM80 tables;
    when that is unclear the header length, the ``# Material`` line and ``hint`` decide.
    """
    spans = _first_lines(data, len(data), SCAN_LINES)
    start = _data_start(data, spans)
    if start is not None and start + 1 < len(spans):
        version = bytes(data[slice(*spans[start])]).split()
        grid = bytes(data[slice(*spans[start + 1])]).split()
        if len(version) == 1 and len(grid) in (2, 6):
            return (SESAME_KIND if len(grid) == 2 else HM80_KIND), True
    if hint in HEADER_LINES:
        return hint, False
    if start == HM80_HEADER_LINES:
        return HM80_KIND, False
    first = bytes(data[slice(*spans[0])]) if spans else b""
    return (HM80_KIND if b"HM80" in first.upper() else SESAME_KIND), False


def starts_with_number(data: bytes) -> bool:
    """Whether the first non-blank token of ``data`` is a number (a table with no header)."""
    tokens = data[:256].split()
    return bool(tokens) and bool(_NUMBER.fullmatch(tokens[0]))


def identify(path: Path, head: bytes, kind: str) -> bool:
    """Whether a file starting with ``head`` is SWIFT text of ``kind``: its header lines all '#'
    ('# Material' first), an integer version_date line, then 2 integers (SESAME-style) or 6
    numbers (HM80). A head cut inside the header (a long comment line) is read further."""
    needed = HEADER_LINES[kind] + 2
    if head.count(b"\n") < needed and len(head) >= HEAD_BYTES:
        try:
            head = read_head(path, IDENTIFY_BYTES)
        except FormatError:
            return False
    lines = head.split(b"\n")
    if len(lines) < needed:
        return False
    header = lines[: HEADER_LINES[kind]]
    if not header[0].lstrip().startswith(b"# Material") or not all(h.startswith(b"#") for h in header):
        return False
    version = lines[HEADER_LINES[kind]].split()
    grid = lines[HEADER_LINES[kind] + 1].split()
    if len(version) != 1 or not _INT.fullmatch(version[0]):
        return False
    if kind == SESAME_KIND:
        return len(grid) == 2 and all(_INT.fullmatch(token) for token in grid)
    return len(grid) == 6 and all(_NUMBER.fullmatch(token) for token in grid)


# --- the scan --------------------------------------------------------------------------------------


def load(path: str | Path) -> tuple[bytearray, int]:
    """A file's content (gunzipped when gzip) with the spare bytes the number decoder needs, and its size."""
    buf, size, _ = read_buffer(path, pad=PAD)
    return buf, size


def scan_text(buf: bytearray, size: int, kind: str) -> TextScan:
    """Scan ``buf[:size]`` as SWIFT text of ``kind`` (``"swift"`` or ``"hm80"``): the table, when
    one can be built, and every diagnostic. ``buf`` must hold ``PAD`` spare bytes after ``size``."""
    scan = TextScan(kind)
    spans = _first_lines(buf, size, SCAN_LINES)
    start = _data_start(buf, spans)
    expected = HEADER_LINES[kind]
    if (start is None or start > expected) and len(spans) > expected:
        # A malformed version_date where SWIFT expects it: read that line as the version_date line.
        line = bytes(buf[slice(*spans[expected])]).strip()
        if line and not line.startswith(b"#"):
            start = expected
    if start is None:
        scan.header = tuple(decode_header_line(buf[a:b], kind) for a, b in spans)
        _no_numbers(spans, expected, scan)
        return scan
    scan.header = tuple(decode_header_line(buf[a:b], kind) for a, b in spans[:start])
    _check_header(buf, size, spans, start, scan)
    head = _head_tokens(buf, spans[start][0], size, 3 if kind == SESAME_KIND else 7)
    _check_version(head[0], scan)
    if kind == SESAME_KIND:
        scan_sesame_body(buf, size, head, scan)
    else:
        scan_hm80_body(buf, size, head, scan)
    return scan


def _no_numbers(spans: list[tuple[int, int]], expected: int, scan: TextScan) -> None:
    where = "the file holds" if len(spans) < SCAN_LINES else f"the first {SCAN_LINES} lines hold"
    if len(spans) < expected:
        tail = f", but the file has only {len(spans)} lines"
    else:
        tail = "; the file is truncated or not a table"
    msg = (
        f"{where} no numbers: expected {expected} header lines starting with '#', then the version_date{tail}"
    )
    scan.add(
        "counts",
        "error",
        msg,
        line=max(len(spans), 1),
        expected="the version_date",
        found="no number",
        swift_fails=True,
    )
    scan.skipped = "the file holds no numbers"


def _check_header(
    buf: bytearray, size: int, spans: list[tuple[int, int]], start: int, scan: TextScan
) -> None:
    """The header's first line, its '#' lines, HM80's line lengths, and where SWIFT's skip ends."""
    expected = HEADER_LINES[scan.kind]
    header = scan.header
    what = "a SESAME-style" if scan.kind == SESAME_KIND else "an HM80"
    if not header or not re.match(r"\s*#\s*Material\s+\S", header[0]):
        found = repr(header[0][:60]) if header else "no header"
        scan.add(
            "header",
            "warning",
            f"expected '# Material <name>' as the first line of {what} table, found {found}",
            line=1,
            column=1,
            expected="# Material <name>",
            found=found,
        )
    bare = [n for n, text in enumerate(header, start=1) if not text.startswith("#")]
    for n in bare[:MAX_LISTED]:
        found = show_token(bytes(buf[slice(*spans[n - 1])]))
        msg = (
            f"expected header line {n} of {expected} to start with '#' (SWIFT skips {expected} header "
            f"lines, eostool reads only '#' lines there), found {found}"
        )
        scan.add("header", "error", msg, line=n, column=1, expected="'#'", found=found, code="header-hash")
    if scan.kind == HM80_KIND:
        _check_fgets(spans[:start], scan)
    _check_swift_skip(buf, size, spans, start, scan)


def _check_fgets(spans: list[tuple[int, int]], scan: TextScan) -> None:
    for n, (a, b) in enumerate(spans, start=1):
        if b - a > MAX_HEADER_CHARS:
            msg = (
                f"header line {n} has {b - a} characters; SWIFT reads HM80 header lines with fgets "
                f"into a {SWIFT_LINE_BUFFER}-byte buffer, so at most {MAX_HEADER_CHARS} fit and the rest "
                "of the line counts as the next header line"
            )
            scan.add(
                "header",
                "error",
                msg,
                line=n,
                column=MAX_HEADER_CHARS + 1,
                stats={"characters": b - a},
                expected=f"at most {MAX_HEADER_CHARS} characters",
                found=f"{b - a} characters",
                code="fgets",
                swift_fails=True,
            )


def _check_swift_skip(
    buf: bytearray, size: int, spans: list[tuple[int, int]], start: int, scan: TextScan
) -> None:
    """An error when SWIFT's header read does not end where the version_date is."""
    expected = HEADER_LINES[scan.kind]
    swift_at = _swift_skip(buf, size, scan.kind)
    if swift_at is None:
        msg = (
            f"expected {expected} header lines, found {start}: SWIFT stops with 'Failed to read "
            "the HM80 EoS file header' at the end of the file"
        )
        scan.add(
            "header",
            "error",
            msg,
            line=max(start, 1),
            expected=f"{expected} header lines",
            found=f"{start}",
            code="header-lines",
            swift_fails=True,
        )
        return
    ours = _TOKEN.search(buf, spans[start][0], size)
    theirs = _TOKEN.search(buf, swift_at, size)
    if theirs is not None and ours is not None and theirs.start() == ours.start():
        return
    token = theirs.group(0) if theirs else b""
    line = _line_number(buf, theirs.start()) if theirs else None
    if not token:
        reads = "would reach the end of the file"
    elif _INT.match(token):
        reads = f"would read {show_token(token)} on line {line} as the version_date"
    else:
        name = _KIND_NAME[scan.kind]
        reads = f"would stop with 'Failed to read the {name} EoS table' at {show_token(token)} on line {line}"
    if start == expected:
        found = (
            f"the header has {expected} lines, but fgets splits a line longer than "
            f"{MAX_HEADER_CHARS} characters in two"
        )
    else:
        found = f"expected {expected} header lines before the version_date, found {start}"
    msg = (
        f"{found}: SWIFT {_HOW_SWIFT_SKIPS[scan.kind]} and {reads}, not the version_date on line {start + 1}"
    )
    scan.add(
        "header",
        "error",
        msg,
        line=start + 1 if start else 1,
        expected=f"{expected} header lines",
        found=f"{start}",
        stats={"header_lines": start, "expected": expected},
        code="header-lines",
        swift_fails=True,
    )


def _check_version(token: Token, scan: TextScan) -> None:
    raw, line, column, _ = token
    scan.version_line = line
    if not _INT.fullmatch(raw):
        msg = f"expected version_date to be an integer (YYYYMMDD) on line {line}, found {show_token(raw)}"
        scan.add(
            "version-date",
            "error",
            msg,
            line=line,
            column=column,
            expected="an integer (YYYYMMDD)",
            found=show_token(raw),
            swift_fails=True,
        )
        return
    scan.version_date = int(raw)


# --- the strict reading --------------------------------------------------------------------------


def raise_first_error(scan: TextScan, path: str | Path, *, allow_trailing: bool = False) -> None:
    """Raise :class:`FormatError` naming ``path`` and the line of the scan's first error, if any."""
    errors = scan.errors(allow_trailing=allow_trailing)
    if errors:
        first = errors[0]
        raise FormatError(first.message + first.hint, path, first.line)
    if scan.table is None:  # every path that leaves no table records an error; guard all the same
        raise FormatError(scan.skipped or "the table could not be read", path)


def read_text(path: str | Path, kind: str, *, allow_trailing: bool = False) -> TextScan:
    """Scan the file at ``path`` (plain or gzip) as ``kind`` and raise on its first error."""
    buf, size = load(path)
    scan = scan_text(buf, size, kind)
    raise_first_error(scan, path, allow_trailing=allow_trailing)
    return scan
