"""Validation's view of SWIFT text: the file's bytes, what kind of content it is, and the grammar's
diagnostics as findings.

The grammar itself, the one reader of SWIFT SESAME-style and HM80 text, is
:mod:`eostool.formats.swift_grammar`; this module only turns its located diagnostics into
:class:`~eostool.validate.findings.Finding` objects and adds the checks that are not grammar (a
version_date that is an integer but no calendar date).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from eostool.errors import FormatError
from eostool.files import is_unreadable, read_buffer
from eostool.formats import swift_grammar
from eostool.formats.swift_grammar import (
    HM80_HEADER_LINES,
    SESAME_HEADER_LINES,
    TextScan,
    choose_kind,
    is_real_date,
    starts_with_number,
)
from eostool.formats.swift_numbers import padded
from eostool.validate.findings import Finding

#: The HDF5 signature (also ``eostool.formats.hdf5.SIGNATURE``, which imports h5py).
HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"

__all__ = [
    "HM80_HEADER_LINES",
    "SESAME_HEADER_LINES",
    "RawFile",
    "choose_kind",
    "findings",
    "is_real_date",
    "read_raw",
    "scan_text",
    "sniff",
    "starts_with_number",
]


@dataclass
class RawFile:
    """A file's content (gunzipped when it is gzip), or the findings saying why there is none."""

    data: bytes | bytearray | None
    findings: list[Finding] = field(default_factory=list)
    gzipped: bool = False
    readable: bool = True


def read_raw(path: Path) -> RawFile:
    """The bytes of ``path``; unreadable, empty or corrupt-gzip files become ``format`` findings."""
    try:
        data, _, gzipped = read_buffer(path)
    except FormatError as err:
        unreadable = is_unreadable(err)
        return RawFile(None, [_fatal(err.reason)], gzipped=not unreadable, readable=not unreadable)
    found: list[Finding] = []
    if gzipped:
        msg = "gzip-compressed: SWIFT reads plain text, so gunzip it before SWIFT uses it"
        found.append(Finding("format", "info", msg))
    elif path.name.lower().endswith(".gz"):
        msg = (
            f"named .gz but not gzip-compressed (its first bytes are {bytes(data[:2])!r}, gzip starts "
            "b'\\x1f\\x8b'); read as plain text"
        )
        found.append(Finding("format", "warning", msg))
    if not data or data.isspace():
        what = "empty" if not data else "blank (only whitespace)"
        found.append(_fatal(f"the file is {what}: expected an EoS table"))
        return RawFile(None, found, gzipped)
    return RawFile(data, found, gzipped)


def _fatal(message: str, line: int | None = None) -> Finding:
    return Finding("format", "error", message, line=line, swift_fails=True)


def sniff(data: bytes | bytearray) -> str:
    """``"hdf5"``, ``"binary"``, ``"swift-like"`` (a '#' header or bare numbers) or ``"text"``."""
    if data.startswith(HDF5_MAGIC):
        return "hdf5"
    head = bytes(data[:8192])
    control = sum(head.count(bytes([b])) for b in range(32) if b not in (9, 10, 11, 12, 13))
    if b"\x00" in head or control > 0.02 * len(head):
        return "binary"
    lines = [line.strip() for line in head.split(b"\n")[:20]]
    if any(line.startswith(b"#") for line in lines):
        return "swift-like"
    return "text"


def scan_text(data: bytes | bytearray, kind: str) -> TextScan:
    """The grammar's lenient scan of ``data`` as SWIFT text of ``kind`` (``"swift"`` or ``"hm80"``)."""
    return swift_grammar.scan_text(padded(data), len(data), kind)


def findings(scan: TextScan) -> list[Finding]:
    """Every diagnostic of ``scan`` as a finding (same check, severity, message and line), and a
    ``version-date`` error when the version_date is an integer but no YYYYMMDD date."""
    result = [
        Finding(d.part, d.severity, d.message, line=d.line, stats=dict(d.stats), swift_fails=d.swift_fails)
        for d in scan.diagnostics
    ]
    version, line = scan.version_date, scan.version_line
    if version is not None and not is_real_date(version):
        msg = f"the version_date {version} on line {line} is not a real YYYYMMDD date"
        result.append(Finding("version-date", "error", msg, line=line))
    return result
