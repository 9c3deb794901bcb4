"""A tolerant scan of SWIFT's text tables: every structural problem, with its line, never a traceback.

SWIFT v2026.04 reads a SESAME-style table by skipping 12 lines and then taking whitespace-separated
numbers with ``fscanf`` (``load_table_SESAME`` in ``src/equation_of_state/planetary/sesame.h``), and
an HM80 table by reading 11 header lines with ``fgets`` into a 100-byte buffer before its ``fscanf``
calls (``hm80.h``). The scan models both readers to say whether SWIFT would read what the file means,
and parses the numbers once, with numpy's C parser, into the table that the value checks use. Only
when that fast parse fails, or the numbers do not add up, does it walk the file line by line to say
where.
"""

from __future__ import annotations

import datetime
import re
from dataclasses import dataclass, field
from pathlib import Path

from eostool.errors import FormatError
from eostool.validate.body import (
    MAX_LISTED,
    Scan,
    scan_hm80_body,
    scan_sesame_body,
    show_token,
)
from eostool.validate.findings import HM80, SESAME, Finding

GZIP_MAGIC = b"\x1f\x8b"
HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"
SESAME_HEADER_LINES = 12
HM80_HEADER_LINES = 11
#: SWIFT reads HM80 header lines with ``fgets(buffer, 100, f)``: 99 bytes at most, line end included.
FGETS_BYTES = 99
_SCAN_LINES = 200
_INT = re.compile(rb"[+-]?\d+")
_NUMBER = re.compile(rb"[+-]?(\d+\.?\d*([eE][+-]?\d+)?|\.\d+([eE][+-]?\d+)?|nan|inf(inity)?)", re.IGNORECASE)
_KIND_NAME = {SESAME: "SESAME", HM80: "HM80"}


@dataclass
class RawFile:
    """A file's content (gunzipped when it is gzip), or the findings saying why there is none."""

    data: bytes | None
    findings: list[Finding] = field(default_factory=list)
    gzipped: bool = False
    readable: bool = True


def read_raw(path: Path) -> RawFile:
    """The bytes of ``path``; unreadable, empty or corrupt-gzip files become ``format`` findings."""
    from eostool.files import gunzip, read_limited, require_regular_file

    try:
        require_regular_file(path)
        with path.open("rb") as handle:
            data = read_limited(handle, path)
    except FormatError as err:  # not a regular file, or larger than the cap
        return RawFile(None, [_fatal(f"cannot read the file: {err.reason}")], readable=False)
    except OSError as err:
        reason = "is a directory" if path.is_dir() else (err.strerror or str(err))
        return RawFile(None, [_fatal(f"cannot read the file: {reason}")], readable=False)
    findings: list[Finding] = []
    gzipped = data[:2] == GZIP_MAGIC
    if gzipped:
        try:
            data = gunzip(data, path)
        except FormatError as err:
            msg = f"the file starts like gzip but does not decompress: {err.reason}"
            return RawFile(None, [_fatal(msg)], gzipped=True)
        findings.append(
            Finding(
                "format", "info", "gzip-compressed: SWIFT reads plain text, so gunzip it before SWIFT uses it"
            )
        )
    elif path.name.lower().endswith(".gz"):
        findings.append(
            Finding(
                "format",
                "warning",
                "named .gz but not gzip-compressed (its first "
                f"bytes are {data[:2]!r}, gzip starts b'\\x1f\\x8b'); read as "
                "plain text",
            )
        )
    if not data or data.isspace():
        what = "empty" if not data else "blank (only whitespace)"
        findings.append(_fatal(f"the file is {what}: expected an EoS table"))
        return RawFile(None, findings, gzipped)
    return RawFile(data, findings, gzipped)


def _fatal(message: str, line: int | None = None) -> Finding:
    return Finding("format", "error", message, line=line, swift_fails=True)


def sniff(data: bytes) -> str:
    """``"hdf5"``, ``"binary"``, ``"swift-like"`` (a '#' header or bare numbers) or ``"text"``."""
    if data.startswith(HDF5_MAGIC):
        return "hdf5"
    head = data[:8192]
    control = sum(head.count(bytes([b])) for b in range(32) if b not in (9, 10, 11, 12, 13))
    if b"\x00" in head or control > 0.02 * len(head):
        return "binary"
    lines = [line.strip() for line in head.split(b"\n")[:20]]
    if any(line.startswith(b"#") for line in lines):
        return "swift-like"
    return "text"


def starts_with_number(data: bytes) -> bool:
    """Whether the first non-blank token of ``data`` is a number (a table with no header)."""
    tokens = data[:256].split()
    return bool(tokens) and bool(_NUMBER.fullmatch(tokens[0]))


# --- lines and tokens ------------------------------------------------------------------------------


def _first_lines(data: bytes, count: int) -> list[tuple[int, int]]:
    """(start, end) byte offsets of the first ``count`` lines (end excludes the newline)."""
    spans = []
    pos = 0
    while pos < len(data) and len(spans) < count:
        end = data.find(b"\n", pos)
        if end < 0:
            end = len(data)
        spans.append((pos, end))
        pos = end + 1
    return spans


def _line_number(data: bytes, offset: int) -> int:
    return data.count(b"\n", 0, offset) + 1


def _next_token(data: bytes, offset: int) -> tuple[bytes, int]:
    """The whitespace-separated token starting at or after ``offset``, and where it starts."""
    match = re.compile(rb"\S+").search(data, offset)
    if match is None:
        return b"", len(data)
    return match.group(0), match.start()


def _head_tokens(data: bytes, offset: int, count: int) -> list[tuple[bytes, int, int]]:
    """Up to ``count`` tokens from ``offset``: (token, 1-based line, end offset)."""
    tokens = []
    line = _line_number(data, offset)
    for match in re.compile(rb"\S+").finditer(data, offset):
        line += data.count(b"\n", offset, match.start())
        offset = match.start()
        tokens.append((match.group(0), line, match.end()))
        if len(tokens) == count:
            break
    return tokens


def _swift_skip(data: bytes, kind: str) -> int | None:
    """Where SWIFT's reader starts its fscanf calls after skipping the header; None if it fails."""
    pos = 0
    if kind == SESAME:
        for _ in range(SESAME_HEADER_LINES):
            end = data.find(b"\n", pos)
            pos = len(data) if end < 0 else end + 1
        return pos
    for _ in range(HM80_HEADER_LINES):
        if pos >= len(data):
            return None
        chunk = data[pos : pos + FGETS_BYTES]
        end = chunk.find(b"\n")
        pos += len(chunk) if end < 0 else end + 1
    return pos


def _decode(raw: bytes) -> str:
    return raw.decode("latin-1").removesuffix("\r")


# --- the scan ---------------------------------------------------------------------------------------


def choose_kind(data: bytes, hint: str | None) -> tuple[str, bool]:
    """The text kind (SESAME-style or HM80) the content shows, and whether the content is definite.

    The line after the version_date holds 2 numbers in SESAME-style tables and 6 in HM80 tables;
    when that is unclear the header length, the ``# Material`` line and ``hint`` decide.
    """
    spans = _first_lines(data, _SCAN_LINES)
    start = _data_start(data, spans)
    if start is not None and start + 1 < len(spans):
        version = data[slice(*spans[start])].split()
        grid = data[slice(*spans[start + 1])].split()
        if len(version) == 1 and len(grid) in (2, 6):
            return (SESAME if len(grid) == 2 else HM80), True
    if hint in (SESAME, HM80):
        return hint, False
    if start == HM80_HEADER_LINES:
        return HM80, False
    first = data[slice(*spans[0])] if spans else b""
    return (HM80 if b"HM80" in first.upper() else SESAME), False


def _data_start(data: bytes, spans: list[tuple[int, int]]) -> int | None:
    """Index of the first line whose first token is a number (the version_date line)."""
    for index, (start, end) in enumerate(spans):
        tokens = data[start:end].split(maxsplit=1)
        if tokens and _NUMBER.fullmatch(tokens[0]):
            return index
    return None


def scan_text(data: bytes, kind: str) -> Scan:
    """Scan a SESAME-style (``kind="swift"``) or HM80 (``"hm80"``) text table."""
    scan = Scan(kind)
    spans = _first_lines(data, _SCAN_LINES)
    start = _data_start(data, spans)
    expected = SESAME_HEADER_LINES if kind == SESAME else HM80_HEADER_LINES
    if (start is None or start > expected) and len(spans) > expected:
        # A malformed version_date where SWIFT expects it: read it as the version_date line.
        line = data[slice(*spans[expected])].strip()
        if line and not line.startswith(b"#"):
            start = expected
    if start is None:
        where = "the file holds" if len(spans) < _SCAN_LINES else f"the first {_SCAN_LINES} lines hold"
        scan.header = tuple(_decode(data[a:b]) for a, b in spans[:_SCAN_LINES])
        msg = (
            f"{where} no numbers: expected the header, then the version_date; the file "
            "is truncated or not a table"
        )
        scan.findings.append(Finding("counts", "error", msg, line=len(spans), swift_fails=True))
        scan.skipped = "the file holds no numbers"
        return scan
    scan.header = tuple(_decode(data[a:b]) for a, b in spans[:start])
    _check_header(data, spans, start, scan)
    head_count = 3 if kind == SESAME else 7
    head = _head_tokens(data, spans[start][0], head_count)
    _check_version(head[0], scan)
    if kind == SESAME:
        scan_sesame_body(data, head, scan)
    else:
        scan_hm80_body(data, head, scan)
    return scan


def _check_header(data: bytes, spans: list[tuple[int, int]], start: int, scan: Scan) -> None:
    expected = SESAME_HEADER_LINES if scan.kind == SESAME else HM80_HEADER_LINES
    header = scan.header
    what = "a SESAME-style" if scan.kind == SESAME else "an HM80"
    if not header or not re.match(r"\s*#\s*Material\s+\S", header[0]):
        found = repr(header[0][:60]) if header else "no header"
        scan.findings.append(
            Finding(
                "header",
                "warning",
                f"expected '# Material <name>' as the first line of {what} table, found {found}",
                line=1,
            )
        )
    bare = [n for n, text in enumerate(header, start=1) if text.strip() and not text.lstrip().startswith("#")]
    if bare:
        scan.findings.append(
            Finding(
                "header",
                "warning",
                f"header line{'s' if len(bare) > 1 else ''} "
                f"{', '.join(map(str, bare[:MAX_LISTED]))} do{'es' if len(bare) == 1 else ''} not start "
                "with '#'",
                line=bare[0],
            )
        )
    if scan.kind == HM80:
        for n, (a, b) in enumerate(spans[:start], start=1):
            if b - a > FGETS_BYTES - 1:
                scan.findings.append(
                    Finding(
                        "header",
                        "error",
                        f"header line {n} has {b - a} characters; SWIFT reads HM80 "
                        "header lines with fgets into a 100-byte buffer, so at most "
                        f"{FGETS_BYTES - 1} fit and the rest of the line counts as the next header "
                        "line",
                        line=n,
                        stats={"characters": b - a},
                        swift_fails=True,
                    )
                )
    ours = spans[start][0]
    swift_at = _swift_skip(data, scan.kind)
    if swift_at is None:
        msg = (
            f"expected {expected} header lines, found {start}: SWIFT stops with 'Failed to read "
            "the HM80 EoS file header' at the end of the file"
        )
        scan.findings.append(Finding("header", "error", msg, line=start, swift_fails=True))
        return
    token, at = _next_token(data, swift_at)
    if at == _next_token(data, ours)[1]:
        return
    line = _line_number(data, at)
    how = (
        "skips exactly 12 lines"
        if scan.kind == SESAME
        else "reads 11 header lines with fgets into a 100-byte buffer"
    )
    if not token:
        reads = "would reach the end of the file"
    elif _INT.match(token):
        reads = f"would read {show_token(token)} on line {line} as the version_date"
    else:
        reads = (
            f"would stop with 'Failed to read the {_KIND_NAME[scan.kind]} EoS table' at "
            f"{show_token(token)} on line {line}"
        )
    if start == expected:
        found = (
            f"the header has {expected} lines, but fgets splits a line longer than "
            f"{FGETS_BYTES - 1} characters in two"
        )
    else:
        found = f"expected {expected} header lines before the version_date, found {start}"
    msg = f"{found}: SWIFT {how} and {reads}, not the version_date on line {start + 1}"
    scan.findings.append(
        Finding(
            "header",
            "error",
            msg,
            line=start + 1 if start else 1,
            stats={"header_lines": start, "expected": expected},
            swift_fails=True,
        )
    )


def _check_version(token: tuple[bytes, int, int], scan: Scan) -> None:
    raw, line, _ = token
    scan.version_line = line
    if not _INT.fullmatch(raw):
        scan.findings.append(
            Finding(
                "version-date",
                "error",
                f"expected the version_date (an integer YYYYMMDD) on line {line}, found {show_token(raw)}",
                line=line,
                swift_fails=True,
            )
        )
        return
    scan.version_date = int(raw)
    if not is_real_date(scan.version_date):
        scan.findings.append(
            Finding(
                "version-date",
                "error",
                f"the version_date {int(raw)} on line {line} is not a real YYYYMMDD date",
                line=line,
            )
        )


def is_real_date(value: int) -> bool:
    """Whether ``value`` is an 8-digit YYYYMMDD calendar date."""
    text = str(value)
    if len(text) != 8:
        return False
    try:
        datetime.date(int(text[:4]), int(text[4:6]), int(text[6:]))
    except ValueError:
        return False
    return True
