"""SWIFT's SESAME-style text tables (SESAME, ANEOS, AQUA, CMS19, CD21 and custom tables).

Layout, as SWIFT's ``load_table_SESAME`` (``src/equation_of_state/planetary/sesame.h``) reads it::

    12 header lines          skipped by SWIFT; eostool expects each to start with '#'
    version_date             an integer (YYYYMMDD), written "20220714 "
    num_rho num_T            written "101 23 "
    rho[0] ... rho[num_rho-1]          kg/m^3, one line
    T[0] ... T[num_T-1]                K, one line
    u P c s                  num_rho * num_T rows (J/kg, Pa, m/s, J/K/kg), rho varying fastest:
                             row k holds i_rho = k % num_rho, i_T = k // num_rho

SWIFT reads everything after the header with ``fscanf``, so the reader takes the numbers as one
whitespace-separated stream and does not rely on line breaks. Every number in SWIFT's files is
``%.8e`` followed by one space, each line ending in ``" \\n"``; the writer does the same and keeps the
header lines as read, so that ``write(read(f))`` reproduces SWIFT's files byte for byte.

Numbers after the table: SWIFT never reads them. eostool rejects them (a wrong ``num_rho`` or
``num_T`` is the usual cause) unless ``read(path, allow_trailing=True)``, which keeps the table and
records their count and first line in ``meta["trailing_numbers"]`` and ``meta["trailing_line"]``.

Speed: the files hold millions of numbers, almost all of the fixed form ``[-]d.dddddddde[+-]dd``.
:func:`parse_numbers` decodes those with vectorised integer arithmetic (an exact, correctly rounded
conversion: a 9-digit integer times or divided by an exact power of ten), parses the few others with
``float``, and falls back to ``numpy.fromstring`` when a file is written some other way. Values
always equal ``float(token)``. Line numbers are worked out only when there is an error to report.
"""

from __future__ import annotations

import gzip
import os
import re
import warnings
import zlib
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from eostool import materials
from eostool.errors import FormatError
from eostool.files import GZIP_MAGIC
from eostool.formats.registry import FormatSpec
from eostool.model import SesameTable

NUM_HEADER_LINES = 12
_PAD = 32  # bytes readable past the data, so that the decoder may load whole words near the end
_CHUNK = 1 << 20  # bytes decoded per step: keeps the temporaries in cache
_INT = re.compile(rb"[+-]?\d+")
_THREE_TOKENS = re.compile(rb"\s*(\S+)(\s+(\S+))?(\s+(\S+))?")
_TOKEN = re.compile(rb"\S+")
_WHITESPACE = b" \t\n\r\v\f"


def default_header(material: str | None) -> tuple[str, ...]:
    """The 12 header lines eostool writes when a table has none (those of SWIFT's own files)."""
    return (
        f"# Material {material or 'unknown'}",
        "# version_date                                                (YYYYMMDD)",
        "# num_rho  num_T",
        "# rho[0]   rho[1]  ...  rho[num_rho-1]                        (kg/m^3)",
        "# T[0]     T[1]    ...  T[num_T-1]                            (K)",
        "# u[0, 0]                 P[0, 0]     c[0, 0]     s[0, 0]     (J/kg, Pa, m/s, J/K/kg)",
        "# u[1, 0]                 ...         ...         ...",
        "# ...                     ...         ...         ...",
        "# u[num_rho-1, 0]         ...         ...         ...",
        "# u[0, 1]                 ...         ...         ...",
        "# ...                     ...         ...         ...",
        "# u[num_rho-1, num_T-1]   ...         ...         s[num_rho-1, num_T-1]",
    )


#: SWIFT's readers use 100-byte line buffers; eostool's header notes stay under that.
HEADER_NOTE_CHARS = 99


def header_with_notes(material: str, notes: list[str]) -> tuple[str, ...]:
    """SWIFT's 12 header lines for ``material`` with lines 9-11 replaced by up to three
    ``# eostool: <note>`` lines (what was derived, where the table came from)."""
    lines = [f"# eostool: {n}" if n else "#" for n in [*notes, "", "", ""][:3]]
    lines = [n if len(n) <= HEADER_NOTE_CHARS else n[: HEADER_NOTE_CHARS - 3] + "..." for n in lines]
    base = default_header(material)
    return (*base[:8], *lines, base[11])


# ---------------------------------------------------------------------------------------------
# Recognising the format
# ---------------------------------------------------------------------------------------------
def identify(path: Path, head: bytes) -> bool:
    """Whether ``head`` starts like a SWIFT SESAME-style table: 12 '#' lines ('# Material' first),
    a line holding one integer (version_date), then a line of two integers (num_rho num_T).

    HM80 text has 11 header lines and a 6-number grid line, so it never matches.
    """
    lines = head.split(b"\n")
    if len(lines) < NUM_HEADER_LINES + 3:
        return False
    header = lines[:NUM_HEADER_LINES]
    if not header[0].lstrip().startswith(b"# Material"):
        return False
    if not all(line.startswith(b"#") for line in header):
        return False
    version = lines[NUM_HEADER_LINES].split()
    counts = lines[NUM_HEADER_LINES + 1].split()
    return (
        len(version) == 1
        and bool(_INT.fullmatch(version[0]))
        and len(counts) == 2
        and all(_INT.fullmatch(token) for token in counts)
    )


# ---------------------------------------------------------------------------------------------
# Reading
# ---------------------------------------------------------------------------------------------
def read(path: str | Path, *, allow_trailing: bool = False) -> SesameTable:
    """Read a SWIFT SESAME-style table (plain or gzip) into a :class:`SesameTable` (SI units).

    A malformed file raises :class:`FormatError` naming the file and the line. Numbers after the
    table are an error unless ``allow_trailing`` (see the module docstring).
    """
    path = Path(path)
    buf, size = _load_padded(path)
    header, body_start = _split_header(buf, size, path)
    version_date, num_rho, num_T, numbers_start = _read_counts(buf, body_start, size, path)
    count = num_rho + num_T + 4 * num_rho * num_T
    values, trailing = parse_numbers(
        buf, numbers_start, size, count, path, layout=(num_rho, num_T), allow_trailing=allow_trailing
    )
    rows = values[num_rho + num_T :].reshape(num_T, num_rho, 4)
    u, P, c, s = (np.ascontiguousarray(rows[:, :, k].T) for k in range(4))
    info = materials.by_table_file(path) or materials.by_material_line(header[0])
    meta = {"source": str(path)}
    if trailing is not None:
        meta["trailing_numbers"] = str(trailing[0])
        meta["trailing_line"] = str(trailing[1])
    return SesameTable(
        rho=values[:num_rho].copy(),
        T=values[num_rho : num_rho + num_T].copy(),
        u=u,
        P=P,
        c=c,
        s=s,
        version_date=version_date,
        header=header,
        material=info.name if info is not None else None,
        meta=meta,
    )


def _load_padded(path: Path) -> tuple[bytearray, int]:
    """The file's content (gunzipped when gzip) in a buffer with ``_PAD`` spare bytes at the end."""
    try:
        with path.open("rb") as handle:
            size = os.fstat(handle.fileno()).st_size
            buf = bytearray(size + _PAD)
            size = handle.readinto(memoryview(buf)[:size])
    except OSError as err:
        msg = f"cannot read file: {err.strerror or err}"
        raise FormatError(msg, path) from err
    if buf[:2] == GZIP_MAGIC:
        try:
            data = gzip.decompress(memoryview(buf)[:size])
        except (OSError, EOFError, zlib.error) as err:  # BadGzipFile is an OSError
            msg = f"not a valid gzip file ({err})"
            raise FormatError(msg, path) from err
        size = len(data)
        buf = bytearray(size + _PAD)
        buf[:size] = data
    buf[size:] = b" " * (len(buf) - size)
    return buf, size


def _line_of(buf: bytearray, offset: int) -> int:
    """1-based number of the line holding byte ``offset`` (only used to report errors)."""
    return buf.count(b"\n", 0, offset) + 1


def _snippet(text: bytes, limit: int = 40) -> str:
    shown = text.decode("utf-8", "replace")
    return repr(shown if len(shown) <= limit else shown[:limit] + "...")


def _split_header(buf: bytearray, size: int, path: Path) -> tuple[tuple[str, ...], int]:
    """The 12 header lines (line ends dropped) and the offset just after them."""
    lines = []
    start = 0
    for number in range(1, NUM_HEADER_LINES + 1):
        end = buf.find(b"\n", start, size)
        if end < 0:
            present = number - 1 + (start < size)  # a last line without its line end counts
            msg = (
                f"expected {NUM_HEADER_LINES} header lines starting with '#', "
                f"but the file has only {present} lines"
            )
            raise FormatError(msg, path, max(present, 1))
        line = bytes(buf[start:end]).rstrip(b"\r")
        if not line.startswith(b"#"):
            msg = (
                f"expected header line {number} of {NUM_HEADER_LINES} to start with '#' "
                f"(SWIFT skips {NUM_HEADER_LINES} header lines), found {_snippet(line)}"
            )
            raise FormatError(msg, path, number)
        lines.append(line.decode("utf-8", "surrogateescape"))
        start = end + 1
    return tuple(lines), start


def _read_counts(buf: bytearray, start: int, size: int, path: Path) -> tuple[int, int, int, int]:
    """version_date, num_rho, num_T and the offset where the rho grid begins."""
    match = _THREE_TOKENS.match(buf, start, size)
    names = ("version_date", "num_rho", "num_T")
    values = []
    for index, name in enumerate(names):
        group = 1 + 2 * index
        token = match.group(group) if match else None
        if token is None:
            where = match.end() if match else start
            msg = f"expected {name} (an integer) after the header, but the file ends"
            raise FormatError(msg, path, _line_of(buf, min(where, size)))
        if not _INT.fullmatch(token):
            msg = f"expected {name} to be an integer, found {_snippet(token)}"
            raise FormatError(msg, path, _line_of(buf, match.start(group)))
        values.append(int(token))
    version_date, num_rho, num_T = values
    for name, value, group in (("num_rho", num_rho, 3), ("num_T", num_T, 5)):
        if value < 2:
            msg = f"{name} must be at least 2 (SWIFT interpolates between grid points), got {value}"
            raise FormatError(msg, path, _line_of(buf, match.start(group)))
    return version_date, num_rho, num_T, match.end()


# ---------------------------------------------------------------------------------------------
# Numbers
# ---------------------------------------------------------------------------------------------
def parse_numbers(
    buf: bytearray,
    start: int,
    end: int,
    count: int,
    path: Path,
    *,
    layout: tuple[int, int] | None = None,
    allow_trailing: bool = False,
) -> tuple[NDArray[np.float64], tuple[int, int] | None]:
    """The ``count`` whitespace-separated numbers in ``buf[start:end]``, each equal to ``float``
    of its token, and ``(number, first line)`` of extra numbers when ``allow_trailing``.

    ``buf`` must have at least ``_PAD`` readable bytes after ``end``. ``layout`` (num_rho, num_T)
    only improves the error messages.
    """
    values = _decode_fixed(buf, start, end, count)
    if values is not None:
        return values, None
    region = bytes(buf[start:end])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            values = np.fromstring(region, sep=" ")
        except (DeprecationWarning, ValueError):
            values = None
    if values is not None and values.size == count:
        return values, None
    return _parse_slowly(buf, start, end, count, path, layout, allow_trailing)


def _parse_slowly(
    buf: bytearray,
    start: int,
    end: int,
    count: int,
    path: Path,
    layout: tuple[int, int] | None,
    allow_trailing: bool,
) -> tuple[NDArray[np.float64], tuple[int, int] | None]:
    """Token by token with ``float``: the error path, which says exactly what is wrong where."""
    values = np.empty(count)
    found = 0
    extra = 0
    extra_at = -1
    for match in _TOKEN.finditer(buf, start, end):
        token = match.group()
        try:
            value = float(token)
        except ValueError:
            what = _describe_position(found, layout)
            msg = f"expected a number ({what}), found {_snippet(token)}"
            raise FormatError(msg, path, _line_of(buf, match.start())) from None
        if found < count:
            values[found] = value
            found += 1
        else:
            if extra == 0:
                extra_at = match.start()
            extra += 1
    if found < count:
        what = _describe_position(found, layout)
        detail = _grid_line_hint(buf, start, end, layout)
        msg = (
            f"too few numbers: the table needs {count} after num_rho num_T{_layout_text(layout)}, "
            f"the file has {found}; it ends before {what}{detail}"
        )
        raise FormatError(msg, path, _line_of(buf, _last_content(buf, start, end)))
    trailing = None
    if extra:
        line = _line_of(buf, extra_at)
        if not allow_trailing:
            detail = _grid_line_hint(buf, start, end, layout)
            msg = (
                f"{extra} number(s) after the end of the table{_layout_text(layout)}; "
                f"SWIFT ignores them, eostool does not (check num_rho and num_T){detail}"
            )
            raise FormatError(msg, path, line)
        trailing = (extra, line)
    return values, trailing


def _layout_text(layout: tuple[int, int] | None) -> str:
    if layout is None:
        return ""
    num_rho, num_T = layout
    return f" (num_rho = {num_rho}, num_T = {num_T}: {num_rho} + {num_T} + 4 x {num_rho * num_T})"


def _describe_position(index: int, layout: tuple[int, int] | None) -> str:
    """Which value the ``index``-th number is: a grid entry or a quantity in a row."""
    if layout is None:
        return f"number {index + 1}"
    num_rho, num_T = layout
    if index < num_rho:
        return f"rho[{index}]"
    if index < num_rho + num_T:
        return f"T[{index - num_rho}]"
    k, column = divmod(index - num_rho - num_T, 4)
    i_T, i_rho = divmod(k, num_rho)
    return f"{'uPcs'[column]}[{i_rho}, {i_T}] of row {k + 1}"


def _grid_line_hint(buf: bytearray, start: int, end: int, layout: tuple[int, int] | None) -> str:
    """A hint when the grid lines (written one per line by SWIFT) disagree with the counts."""
    if layout is None:
        return ""
    lines = bytes(buf[start:end]).lstrip(b" \t\r\n").split(b"\n", 2)
    hints = []
    for name, line, expected in zip(("rho", "T"), lines[:2], layout, strict=False):
        found = len(line.split())
        if found != expected:
            hints.append(f"the {name} grid line holds {found} numbers, num_{name} is {expected}")
    return ("; " + "; ".join(hints)) if hints else ""


def _last_content(buf: bytearray, start: int, end: int) -> int:
    """Offset of the last non-whitespace byte in ``buf[start:end]`` (or ``start``)."""
    stripped = bytes(buf[start:end]).rstrip(_WHITESPACE)
    return start + max(len(stripped) - 1, 0)


# ---------------------------------------------------------------------------------------------
# The fast path: vectorised decoding of [-]d.dddddddde[+-]dd tokens
# ---------------------------------------------------------------------------------------------
# Each token is located by its 'e' at byte p. Two 64-bit little-endian words are loaded from
# p - 11: W0 = [b, d0, '.', d1 d2 d3 d4 d5] and W1 = [d6 d7 d8, 'e', sign, x1, x2, after], where b is
# the byte before the mantissa (whitespace or '-') and "after" must be whitespace (or a third
# exponent digit, left to float()). Lookup tables on 16-bit pairs validate and decode the rest.
_BAD = 1 << 20
_U = np.uint64
_HIGH_NIBBLES = _U(0xF0F0F0F0F0F0F0F0)
_ASCII_ZEROS = _U(0x3030303030303030)
_SIXES = _U(0x0606060606060606)
_LOW_NIBBLES = _U(0x0F0F0F0F0F0F0F0F)
_THREE_DIGITS = 600  # exponent codes from here on have a third exponent digit


def _build_tables() -> tuple[NDArray[np.intp], ...]:
    """Lookup tables on little-endian byte pairs (intp, so that they index without conversion).

    ``lead[b, d0]``: d0, plus 10 when b is '-'. ``exp_high[sign, x1] + exp_low[x2, after]`` is an
    exponent code: 2 * (100 * negative exponent + the two digits), or from ``_THREE_DIGITS`` on
    for a three-digit exponent; invalid pairs give at least ``_BAD``.
    """
    space = np.zeros(256, dtype=bool)
    space[list(_WHITESPACE)] = True
    first = np.arange(65536) & 0xFF
    second = np.arange(65536) >> 8
    digit1 = (first >= 48) & (first <= 57)
    digit2 = (second >= 48) & (second <= 57)
    lead = np.full(65536, _BAD, dtype=np.intp)
    ok = space[first] & digit2
    lead[ok] = second[ok] - 48
    ok = (first == 45) & digit2
    lead[ok] = second[ok] - 48 + 10
    exp_high = np.full(65536, _BAD, dtype=np.intp)
    ok = (first == 43) & digit2
    exp_high[ok] = 20 * (second[ok] - 48)
    ok = (first == 45) & digit2
    exp_high[ok] = 200 + 20 * (second[ok] - 48)
    exp_low = np.full(65536, _BAD, dtype=np.intp)
    ok = digit1 & space[second]
    exp_low[ok] = 2 * (first[ok] - 48)
    ok = digit1 & digit2
    exp_low[ok] = _THREE_DIGITS + 2 * (first[ok] - 48)
    return lead, exp_high, exp_low, space


_LEAD, _EXP_HIGH, _EXP_LOW, _SPACE = _build_tables()
_NUM_CODES = 2 * _THREE_DIGITS


def _power_tables() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """For exponent code + (1 if the number is negative): signed exact factors such that
    value = mantissa * MUL / DIV with one of them 1 (a single rounding, so exactly ``float``);
    NaN where no exact fast conversion exists (|exponent - 8| > 22, three-digit exponents)."""
    multiply = np.full(_NUM_CODES, np.nan)
    divide = np.full(_NUM_CODES, np.nan)
    for code in range(0, 400, 2):
        exponent = (code // 2 % 100) * (-1 if code >= 200 else 1) - 8  # 8 decimals
        if -22 <= exponent <= 22:  # powers of ten up to 1e22 are exact doubles
            for negative in (0, 1):
                multiply[code + negative] = (10.0**exponent if exponent >= 0 else 1.0) * (
                    -1.0 if negative else 1.0
                )
                divide[code + negative] = 10.0**-exponent if exponent < 0 else 1.0
    return multiply, divide


_MULTIPLY, _DIVIDE = _power_tables()
_LEAD_VALUE = np.array([digit * 1e8 for digit in range(10)] * 2)


def _decode_fixed(buf: bytearray, start: int, end: int, count: int) -> NDArray[np.float64] | None:
    """All numbers of ``buf[start:end]`` when every token has the fixed form, else None."""
    if end - start < 14:
        return None
    out = np.empty(count)
    words, base = _aligned_words(buf)
    found = 0
    position = start
    while position < end:
        stop = min(position + _CHUNK, end)
        if stop < end:
            newline = buf.find(b"\n", stop, end)
            stop = end if newline < 0 else newline
        found = _decode_chunk(buf, words, base, position, stop, out, found)
        if found < 0:
            return None
        position = stop
    return out if found == count else None


def _aligned_words(buf: bytearray) -> tuple[NDArray[np.uint64], int]:
    address = np.frombuffer(buf, dtype=np.uint8).ctypes.data
    base = (-address) % 8
    return np.frombuffer(buf, dtype="<u8", count=(len(buf) - base) // 8, offset=base), base


def _load_unaligned(
    words: NDArray[np.uint64], base: int, offsets: NDArray[np.intp]
) -> tuple[NDArray[np.uint64], NDArray[np.uint64]]:
    """The two little-endian 64-bit words at each byte offset, from aligned loads and shifts."""
    relative = offsets - base
    index = relative >> 3
    relative &= 7
    relative <<= 3
    shift = relative.view(np.uint64)
    back = _U(64) - shift
    first = words[index]
    middle = words[1:][index]
    last = words[2:][index]
    first >>= shift
    high = np.left_shift(middle, back)
    first |= high
    middle >>= shift
    last <<= back
    last |= middle
    return first, last


def _decode_chunk(
    buf: bytearray,
    words: NDArray[np.uint64],
    base: int,
    start: int,
    stop: int,
    out: NDArray[np.float64],
    found: int,
) -> int:
    """Decode ``buf[start:stop]`` into ``out[found:]``; the new count, or -1 if not fixed form."""
    raw = np.frombuffer(buf, dtype=np.uint8)
    e_at = np.flatnonzero(raw[start:stop] == 101)
    if e_at.size == 0:
        return found if not bytes(buf[start:stop]).strip(_WHITESPACE) else -1
    e_at += start
    if e_at[0] - 12 < base or found + e_at.size > out.size:
        return -1
    w0, w1 = _load_unaligned(words, base, e_at - 11)
    scratch = w0 & _U(0xFFFF)
    index = scratch.view(np.intp)
    lead = _LEAD[index]
    np.right_shift(w1, _U(32), out=scratch)
    scratch &= _U(0xFFFF)
    code = _EXP_HIGH[index]
    np.right_shift(w1, _U(48), out=scratch)
    code += _EXP_LOW[index]
    np.right_shift(w0, _U(16), out=scratch)
    scratch &= _U(0xFF)
    if not (scratch == 0x2E).all() or lead.max() >= _BAD or code.max() >= _BAD:
        return -1
    # the eight decimals: W0 bytes 3..7 and W1 bytes 0..2
    mantissa = w0 >> _U(24)
    np.left_shift(w1, _U(40), out=scratch)
    mantissa |= scratch
    np.bitwise_and(mantissa, _HIGH_NIBBLES, out=scratch)
    scratch ^= _ASCII_ZEROS
    bad = np.bitwise_or.reduce(scratch)
    np.add(mantissa, _SIXES, out=scratch)
    scratch &= _HIGH_NIBBLES
    scratch ^= _ASCII_ZEROS
    if bad | np.bitwise_or.reduce(scratch):
        return -1
    # every byte of the chunk must belong to a token or to the whitespace between tokens
    negative = lead >= 10
    starts = e_at - 10
    starts -= negative
    three_digits = code >= _THREE_DIGITS
    ends = e_at + 4
    ends += three_digits
    if negative.any() and not _SPACE[raw[e_at[negative] - 12]].all():
        return -1
    if three_digits.any() and not _SPACE[raw[ends[three_digits]]].all():
        return -1
    gaps = starts[1:] - ends[:-1]
    if gaps.size and gaps.min() < 1:
        return -1
    for i in np.flatnonzero(gaps > 2).tolist():
        if bytes(buf[ends[i] + 1 : starts[i + 1] - 1]).strip(_WHITESPACE):
            return -1
    if bytes(buf[start : starts[0]]).strip(_WHITESPACE) or bytes(buf[ends[-1] : stop]).strip(_WHITESPACE):
        return -1
    # eight ASCII digits -> integer (SWAR: pairs, then quads, then all eight)
    mantissa &= _LOW_NIBBLES
    mantissa *= _U(2561)
    mantissa >>= _U(8)
    mantissa &= _U(0x00FF00FF00FF00FF)
    mantissa *= _U(6553601)
    mantissa >>= _U(16)
    mantissa &= _U(0x0000FFFF0000FFFF)
    mantissa *= _U(42949672960001)
    mantissa >>= _U(32)
    values = out[found : found + e_at.size]
    values[:] = mantissa
    values += _LEAD_VALUE[lead]
    code += negative
    np.minimum(code, _NUM_CODES - 1, out=code)
    values *= _MULTIPLY[code]
    values /= _DIVIDE[code]
    slow = np.flatnonzero(np.isnan(values))
    if slow.size:  # exponents beyond the exact range, three-digit exponents: float() each
        # value, once per distinct token (tables repeat their tiny fill values a lot)
        key = code[slow] << 40
        key |= lead[slow] << 32
        key |= mantissa[slow].view(np.intp)
        key[three_digits[slow]] = -1 - slow[three_digits[slow]]  # never shared
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        shown = slow[first]
        parsed = np.array(
            [
                float(bytes(buf[a:b]))
                for a, b in zip(starts[shown].tolist(), ends[shown].tolist(), strict=True)
            ]
        )
        values[slow] = parsed[inverse]
    return found + e_at.size


# ---------------------------------------------------------------------------------------------
# Writing
# ---------------------------------------------------------------------------------------------
_ROWS_PER_BLOCK = 50_000


def write(table: SesameTable, path: str | Path) -> None:
    """Write ``table`` as SWIFT SESAME-style text (``%.8e`` numbers, header lines as stored).

    A table without a header gets :func:`default_header`. Use
    :func:`eostool.formats.registry.write_table` for an atomic write that never overwrites
    without ``force``.
    """
    path = Path(path)
    header = tuple(table.header) or default_header(table.material)
    if len(header) != NUM_HEADER_LINES:
        msg = f"a SWIFT table needs exactly {NUM_HEADER_LINES} header lines, this one has {len(header)}"
        raise FormatError(msg, path)
    for number, line in enumerate(header, start=1):
        if not line.startswith("#") or "\n" in line or "\r" in line:
            msg = f"header line {number} must be one line starting with '#', got {line!r}"
            raise FormatError(msg, path)
    num_rho, num_T = table.num_rho, table.num_T
    shape = (num_rho, num_T)
    for name in ("u", "P", "c", "s"):
        if np.shape(getattr(table, name)) != shape:
            msg = f"{name} has shape {np.shape(getattr(table, name))}, the grids need {shape}"
            raise FormatError(msg, path)
    rows = np.stack(
        [np.asarray(getattr(table, name), dtype=np.float64).T for name in ("u", "P", "c", "s")], axis=-1
    ).reshape(-1, 4)
    with path.open("wb") as handle:
        text = "".join(line + "\n" for line in header)
        handle.write(text.encode("utf-8", "surrogateescape"))
        handle.write(f"{int(table.version_date)} \n{num_rho} {num_T} \n".encode())
        for grid in (table.rho, table.T):
            grid = np.asarray(grid, dtype=np.float64)
            handle.write(((("%.8e " * grid.size) % tuple(grid.tolist())) + "\n").encode())
        for first in range(0, rows.shape[0], _ROWS_PER_BLOCK):
            block = rows[first : first + _ROWS_PER_BLOCK]
            handle.write(
                (("%.8e %.8e %.8e %.8e \n" * block.shape[0]) % tuple(block.ravel().tolist())).encode()
            )


SPEC = FormatSpec(
    name="swift",
    description="SWIFT SESAME-style text table (SESAME, ANEOS, AQUA, CMS19, CD21, custom)",
    suffixes=(".txt",),
    identify=identify,
    read=read,
    write=write,
    table_types=(SesameTable,),
)
