"""The numbers of a SWIFT text table: a fast vectorised parse, and a token walk that says where.

SWIFT reads everything after a table's header with ``fscanf``, so the numbers are one
whitespace-separated stream and line breaks carry no meaning. :func:`parse_numbers` reads that
stream; almost every token in SWIFT's files has the fixed form ``[-]d.dddddddde[+-]dd`` (``%.8e``),
which :func:`decode_fixed` decodes with vectorised integer arithmetic (an exact, correctly rounded
conversion: a 9-digit integer times or divided by an exact power of ten), parsing the few others with
``float``; any other layout goes to ``numpy.fromstring``. Values always equal ``float(token)``.
Only when that fails (a token that is not a number) or the count is wrong does :func:`walk_tokens`
go token by token, to say which line holds what. A :class:`Locator` maps a number's index to its line.
"""

from __future__ import annotations

import functools
import re
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

#: Bytes readable past the data, so that the decoder may load whole words near the end.
PAD = 32
_CHUNK = 1 << 20  # bytes decoded per step: keeps the temporaries in cache
_WHITESPACE = b" \t\n\r\v\f"


def padded(data: bytes | bytearray) -> bytearray:
    """``data`` in a new buffer with :data:`PAD` spaces after it (what the decoder needs)."""
    buf = bytearray(len(data) + PAD)
    buf[: len(data)] = data
    buf[len(data) :] = b" " * PAD
    return buf


def parse_numbers(buf: bytearray, start: int, end: int, count: int) -> NDArray[np.float64] | None:
    """The ``count`` whitespace-separated numbers of ``buf[start:end]``, each equal to ``float`` of
    its token; None when a token is not a number or there are not exactly ``count`` of them.

    ``buf`` must have at least :data:`PAD` readable bytes after ``end``.
    """
    values = decode_fixed(buf, start, end, count)
    if values is not None:
        return values
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            values = np.fromstring(bytes(buf[start:end]), sep=" ")
        except (DeprecationWarning, ValueError):
            return None
    return values if values.size == count else None


@dataclass
class Locator:
    """Maps the index of a number (from some start) to its 1-based file line.

    Lines are segments ``(first_token, first_line, tokens_per_line)``; a regular file needs a few
    segments, an irregular one has one per line or per token.
    """

    first_token: NDArray[np.int64]
    first_line: NDArray[np.int64]
    per_line: NDArray[np.int64]

    def line(self, token: int) -> int | None:
        """The line of number ``token`` (the last line with a number when past the end)."""
        if token < 0 or not self.first_token.size:
            return None
        seg = int(np.searchsorted(self.first_token, token, side="right")) - 1
        return int(self.first_line[seg] + (token - self.first_token[seg]) // self.per_line[seg])


_TOKEN = re.compile(rb"\S+")


def walk_tokens(
    buf: bytearray, start: int, end: int, first_line: int
) -> tuple[NDArray[np.float64], Locator, list[tuple[int, int, int, bytes]]]:
    """Every token of ``buf[start:end]`` with ``float`` (NaN where a token is not a number), a
    Locator with one segment per line, and the bad tokens as (index, line, column, token).

    ``first_line`` is the line that ``buf[start]`` lies on.
    """
    values: list[float] = []
    bad: list[tuple[int, int, int, bytes]] = []
    seg_token: list[int] = []
    seg_line: list[int] = []
    seg_count: list[int] = []
    for number, line in enumerate(bytes(buf[start:end]).split(b"\n"), start=first_line):
        tokens = line.split()
        if not tokens:
            continue
        seg_token.append(len(values))
        seg_line.append(number)
        seg_count.append(len(tokens))
        for token in tokens:
            try:
                values.append(float(token))
            except ValueError:
                column = next(m.start() for m in _TOKEN.finditer(line) if m.group() == token) + 1
                bad.append((len(values), number, column, token))
                values.append(np.nan)
    locator = Locator(
        np.asarray(seg_token, dtype=np.int64),
        np.asarray(seg_line, dtype=np.int64),
        np.asarray(seg_count, dtype=np.int64),
    )
    return np.asarray(values, dtype=np.float64), locator, bad


_SPACE_BYTES = np.array(list(_WHITESPACE), dtype=np.uint8)


def token_locator(buf: bytearray, start: int, end: int, first_line: int) -> Locator:
    """A Locator with one segment per token, for text of any layout (vectorised over the bytes)."""
    data = np.frombuffer(buf, dtype=np.uint8, count=end - start, offset=start)
    space = np.isin(data, _SPACE_BYTES)
    starts = np.flatnonzero(~space & np.concatenate(([True], space[:-1])))
    lines = first_line + np.searchsorted(np.flatnonzero(data == 10), starts)
    ones = np.ones(starts.size, dtype=np.int64)
    return Locator(np.arange(starts.size, dtype=np.int64), lines.astype(np.int64), ones)


def _text_end(buf: bytearray, start: int, end: int, chunk: int = 4096) -> int:
    """The offset after the last non-whitespace byte of ``buf[start:end]`` (``start`` when none), found
    from the end a chunk at a time: a table's text is tens of MB, not to be copied for its tail."""
    stop = end
    while stop > start:
        lo = max(start, stop - chunk)
        kept = len(bytes(buf[lo:stop]).rstrip(_WHITESPACE))
        if kept:
            return lo + kept
        stop = lo
    return start


def regular_locator(
    buf: bytearray, start: int, end: int, first_line: int, segments: list[tuple[int, int]], total_lines: int
) -> Locator | None:
    """A Locator of a few segments when ``buf[start:end]`` (which begins with the rest of the line
    ``first_line``, holding no number) is laid out as SWIFT writes it, else None.

    ``segments`` are (first_token, tokens_per_line) of consecutive groups of one line each, the
    last one repeating; ``total_lines`` is how many lines with numbers they make.
    """
    first_nl = buf.find(b"\n", start, end)
    if first_nl < 0 or bytes(buf[start:first_nl]).strip():
        return None
    if buf.count(b"\n", start, _text_end(buf, start, end)) != total_lines:
        return None
    pos = first_nl + 1
    for _, per_line in segments[:-1]:
        stop = buf.find(b"\n", pos, end)
        if stop < 0 or len(bytes(buf[pos:stop]).split()) != per_line:
            return None
        pos = stop + 1
    starts = np.asarray([s[0] for s in segments], dtype=np.int64)
    lines = first_line + 1 + np.arange(len(segments), dtype=np.int64)
    return Locator(starts, lines, np.asarray([s[1] for s in segments], dtype=np.int64))


# --- the fast path: vectorised decoding of [-]d.dddddddde[+-]dd tokens ---------------------------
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


def decode_fixed(buf: bytearray, start: int, end: int, count: int) -> NDArray[np.float64] | None:
    """All numbers of ``buf[start:end]`` when every token has the fixed form, else None."""
    if end - start < 14:
        return None
    _keep_freed_chunks()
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


@functools.cache
def _keep_freed_chunks() -> None:
    """Free one 16 MB block, once per process, so that glibc's malloc keeps the memory of freed
    temporaries for the next chunk rather than handing it back and faulting it in again.

    glibc returns the top of its heap to the system whenever 128 kB are free there, until a large
    block (mapped on its own) is freed; then it raises that limit to twice the block's size (the
    "dynamic mmap threshold" of mallopt(3), for blocks of up to 32 MB). Each chunk here frees some
    7 MB of temporaries, so without this every chunk faulted them in afresh: 88 000 page faults
    and twice the time for ANEOS_iron's 41 MB text in a new process (1.0 s -> 0.6 s with start-up).
    The block is never touched, so it costs no memory; other mallocs ignore it."""
    np.empty(1 << 24, dtype=np.uint8)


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
