"""The numbers after a text table's header: parsed once, fast, and checked against the grid sizes.

numpy's C parser reads the whole block; only when it fails (a token that is not a number) or the count
is wrong does a line-by-line walk run, to say which line holds what. The scan result, :class:`Scan`,
carries the table built from the numbers and a :class:`Locator` that maps each number to its line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from eostool.model import HM80Table, SesameTable
from eostool.validate.findings import HM80, SESAME, Finding

#: How many findings of one kind are listed one by one before a single summary finding.
MAX_LISTED = 10
_INT = re.compile(rb"[+-]?\d+")
SESAME_COLUMNS = ("u", "P", "c", "s")


@dataclass
class Locator:
    """Maps the index of a number after the grid-size line to its 1-based file line.

    Lines are described as segments ``(first_token, first_line, tokens_per_line)``; a regular file
    needs three segments, an irregular one has one per line.
    """

    first_token: NDArray[np.int64]
    first_line: NDArray[np.int64]
    per_line: NDArray[np.int64]

    def line(self, token: int) -> int | None:
        if token < 0 or not self.first_token.size:
            return None
        seg = int(np.searchsorted(self.first_token, token, side="right")) - 1
        return int(self.first_line[seg] + (token - self.first_token[seg]) // self.per_line[seg])

    def lines(self, tokens: NDArray[np.int64]) -> NDArray[np.int64]:
        seg = np.searchsorted(self.first_token, tokens, side="right") - 1
        seg = np.clip(seg, 0, None)
        return self.first_line[seg] + (tokens - self.first_token[seg]) // self.per_line[seg]


@dataclass
class Scan:
    """What the scan of a text table found, and the table it built (None when it could not)."""

    kind: str
    findings: list[Finding] = field(default_factory=list)
    header: tuple[str, ...] = ()
    version_date: int | None = None
    version_line: int | None = None
    table: SesameTable | HM80Table | None = None
    #: per quantity, points whose number was missing or not a number (excluded from value checks)
    unparsed: dict[str, NDArray[np.bool_]] = field(default_factory=dict)
    locator: Locator | None = None
    #: index, in the numbers after the grid-size line, of each quantity's (0, 0) entry and strides
    layout: dict[str, tuple[int, int, int]] = field(default_factory=dict)
    grid_lines: dict[str, int | None] = field(default_factory=dict)
    skipped: str | None = None
    #: the numbers' text and its first line, kept only when its layout is irregular, so that a
    #: Locator can be built when a finding first needs a line
    irregular: tuple[bytes, int] | None = None

    def line_of(self, quantity: str, i: int, j: int = 0) -> int | None:
        """The file line holding ``quantity`` at (i, j) (grids: ``"rho"``/``"T"`` with index i)."""
        if quantity in self.grid_lines:
            return self.grid_lines[quantity]
        if self.locator is None and self.irregular is not None:
            self.locator = token_locator(*self.irregular)
            self.irregular = None
        if self.locator is None or quantity not in self.layout:
            return None
        start, stride_i, stride_j = self.layout[quantity]
        return self.locator.line(start + i * stride_i + j * stride_j)


_WHITESPACE = np.array([9, 10, 11, 12, 13, 32], dtype=np.uint8)


def token_locator(rest: bytes, first_line: int) -> Locator:
    """A Locator with one segment per token, for text of any layout (vectorised over the bytes)."""
    data = np.frombuffer(rest, dtype=np.uint8)
    space = np.isin(data, _WHITESPACE)
    starts = np.flatnonzero(~space & np.concatenate(([True], space[:-1])))
    lines = first_line + np.searchsorted(np.flatnonzero(data == 10), starts)
    return Locator(
        np.arange(starts.size, dtype=np.int64), lines.astype(np.int64), np.ones(starts.size, dtype=np.int64)
    )


def counted(n: int, singular: str, plural: str | None = None) -> str:
    """``1 number``, ``2 numbers``."""
    return f"{n} {singular if n == 1 else plural or singular + 's'}"


def _line_span(first: int, last: int) -> str:
    return f" (line {first})" if first == last else f" (lines {first}-{last})"


def show_token(token: bytes) -> str:
    text = token.decode("latin-1")
    return repr(text if len(text) <= 40 else text[:37] + "...")


def _int_counts(
    head: list[tuple[bytes, int, int]], positions: tuple[int, ...], names: str, scan: Scan
) -> list[int] | None:
    """The grid sizes at ``positions`` of ``head``, or None after a ``counts`` finding."""
    if len(head) <= max(positions):
        line = head[-1][1]
        msg = f"the file ends on line {line}, before {names}"
        scan.findings.append(Finding("counts", "error", msg, line=line, swift_fails=True))
        return None
    raw = [head[p][0] for p in positions]
    line = head[positions[0]][1]
    if not all(_INT.fullmatch(t) for t in raw):
        found = " ".join(show_token(t) for t in raw)
        msg = f"expected {names} (positive integers) on line {line}, found {found}"
        scan.findings.append(Finding("counts", "error", msg, line=line, swift_fails=True))
        return None
    sizes = [int(t) for t in raw]
    if min(sizes) < 1:
        msg = f"{names} must be positive integers, found {' '.join(map(str, sizes))} on line {line}"
        scan.findings.append(Finding("counts", "error", msg, line=line, swift_fails=True))
        return None
    if min(sizes) < 2:
        msg = (
            f"{names} are {' '.join(map(str, sizes))} on line {line}; SWIFT interpolates "
            "between grid nodes and needs at least 2 along each axis"
        )
        scan.findings.append(Finding("counts", "error", msg, line=line, swift_fails=True))
    return sizes


#: Above this many numbers, grid sizes that the file cannot hold are refused before any allocation.
_HUGE = 10_000_000


def _too_big(expected: int, available: int, line: int, scan: Scan) -> bool:
    # Every number takes at least two bytes (a digit and a separator). A truncated file is reported
    # number by number below; only sizes both absurd and impossible stop the scan here.
    if expected <= available // 2 + 1 or expected <= _HUGE:
        return False
    msg = (
        f"the grid sizes on line {line} imply {expected} numbers, more than the "
        f"{available} bytes after them could hold"
    )
    scan.findings.append(Finding("counts", "error", msg, line=line, swift_fails=True))
    scan.skipped = "the grid sizes do not fit the file"
    return True


def _parse_numbers(rest: bytes, first_line: int) -> tuple[NDArray[np.float64], Locator | None, list]:
    """Numbers of ``rest``: the fast C parse, or a line-by-line walk when it fails.

    Returns the values, a Locator when the walk ran (None after the fast parse) and the bad tokens
    as (index, line, token).
    """
    try:
        return np.fromstring(rest, sep=" "), None, []
    except ValueError:
        pass
    return _walk(rest, first_line)


def _walk(rest: bytes, first_line: int) -> tuple[NDArray[np.float64], Locator, list]:
    values: list[float] = []
    bad: list[tuple[int, int, bytes]] = []
    seg_token: list[int] = []
    seg_line: list[int] = []
    seg_count: list[int] = []
    for number, line in enumerate(rest.split(b"\n"), start=first_line):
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
                bad.append((len(values), number, token))
                values.append(np.nan)
    locator = Locator(
        np.asarray(seg_token, dtype=np.int64),
        np.asarray(seg_line, dtype=np.int64),
        np.asarray(seg_count, dtype=np.int64),
    )
    return np.asarray(values, dtype=np.float64), locator, bad


def _regular_locator(
    rest: bytes, first_line: int, segments: list[tuple[int, int]], total_lines: int
) -> Locator | None:
    """A three-segment Locator when ``rest`` is laid out one grid or row per line, else None.

    ``segments`` are (first_token, tokens_per_line) of consecutive line groups, the last one
    repeating; ``total_lines`` is how many non-blank lines they make.
    """
    first_nl = rest.find(b"\n")
    if first_nl < 0 or rest[:first_nl].strip():
        return None
    core = len(rest)
    while core and rest[core - 1 : core].isspace():
        core -= 1
    if rest.count(b"\n", 0, core) != total_lines:
        return None
    pos = first_nl + 1
    for _, per_line in segments[:-1]:
        end = rest.find(b"\n", pos)
        if end < 0 or len(rest[pos:end].split()) != per_line:
            return None
        pos = end + 1
    starts = np.asarray([s[0] for s in segments], dtype=np.int64)
    lines = first_line + 1 + np.arange(len(segments), dtype=np.int64)
    return Locator(starts, lines, np.asarray([s[1] for s in segments], dtype=np.int64))


def _describe_token(index: int, kind: str, sizes: list[int]) -> str:
    """What the number at ``index`` (after the grid-size line) stands for."""
    if kind == SESAME:
        num_rho, num_T = sizes
        if index < num_rho:
            return f"rho[{index}]"
        if index < num_rho + num_T:
            return f"T[{index - num_rho}]"
        row, column = divmod(index - num_rho - num_T, 4)
        i_T, i_rho = divmod(row, num_rho)
        return f"{SESAME_COLUMNS[column]} at (i_rho={i_rho}, i_T={i_T})"
    num_rho, num_u = sizes
    block, rest = divmod(index, num_rho * num_u)
    i_rho, i_u = divmod(rest, num_u)
    return f"{'PT'[min(block, 1)]} at (i_rho={i_rho}, i_u={i_u})"


def _report_bad_tokens(bad: list, kind: str, sizes: list[int], scan: Scan) -> None:
    for index, line, token in bad[:MAX_LISTED]:
        what = _describe_token(index, kind, sizes)
        scan.findings.append(
            Finding(
                "counts",
                "error",
                f"expected a number ({what}) on line {line}, found {show_token(token)}",
                line=line,
                swift_fails=True,
            )
        )
    if len(bad) > MAX_LISTED:
        scan.findings.append(
            Finding(
                "counts",
                "error",
                counted(len(bad) - MAX_LISTED, "more token is not a number", "more tokens are not numbers")
                + _line_span(bad[MAX_LISTED][1], bad[-1][1]),
                line=bad[MAX_LISTED][1],
                stats={"non_numeric_tokens": len(bad)},
                swift_fails=True,
            )
        )


def _report_count(
    found: int,
    expected: int,
    formula: str,
    locator: Locator,
    kind: str,
    sizes: list[int],
    swift_needs: int,
    scan: Scan,
) -> None:
    """``counts`` findings when the numbers after the grid-size line do not add up."""
    last_line = int(locator.first_line[-1]) if locator.first_line.size else scan.version_line
    stats = {"expected": expected, "found": found}
    if found < expected:
        missing = expected - found
        where = _describe_token(found, kind, sizes)
        msg = (
            f"expected {expected} numbers after the grid sizes ({formula}), found {found}: "
            f"the file ends on line {last_line}, {missing} short (from {where})"
        )
        scan.findings.append(
            Finding("counts", "error", msg, line=last_line, stats=stats, swift_fails=found < swift_needs)
        )
    else:
        extra_line = locator.line(expected)
        msg = (
            f"expected {expected} numbers after the grid sizes ({formula}), found {found}: "
            f"{found - expected} extra from line {extra_line}; SWIFT ignores "
            f"{'it' if found - expected == 1 else 'them'}, which hides grid sizes that do not match the data"
        )
        scan.findings.append(Finding("counts", "error", msg, line=extra_line, stats=stats))


def _report_layout(locator: Locator, row_start: int, per_row: int, what: str, scan: Scan) -> None:
    """``counts`` findings for lines in the data blocks that hold the wrong number of numbers."""
    in_rows = (locator.first_token >= row_start) & (locator.per_line != per_row)
    odd = np.flatnonzero(in_rows)
    if odd.size and odd[-1] == locator.first_token.size - 1:
        odd = odd[:-1]  # a short last line is what the count finding already says
    for seg in odd[:MAX_LISTED]:
        line, count = int(locator.first_line[seg]), int(locator.per_line[seg])
        scan.findings.append(
            Finding(
                "counts",
                "error",
                f"line {line} has {counted(count, 'number')}, expected {per_row} ({what})",
                line=line,
                stats={"found": count, "expected": per_row},
            )
        )
    if odd.size > MAX_LISTED:
        first = int(locator.first_line[odd[MAX_LISTED]])
        scan.findings.append(
            Finding(
                "counts",
                "error",
                f"{counted(int(odd.size) - MAX_LISTED, 'more line holds', 'more lines hold')} other than "
                f"{per_row} numbers, from line {first}",
                line=first,
                stats={"lines": int(odd.size)},
            )
        )


def _fit(values: NDArray[np.float64], expected: int) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """``values`` cut or NaN-padded to ``expected``, and the mask of entries that were not numbers."""
    if values.size >= expected:
        return values[:expected], np.zeros(expected, dtype=bool)
    padded = np.full(expected, np.nan)
    padded[: values.size] = values
    missing = np.ones(expected, dtype=bool)
    missing[: values.size] = False
    return padded, missing


def scan_sesame_body(data: bytes, head: list, scan: Scan) -> None:
    sizes = _int_counts(head, (1, 2), "num_rho num_T", scan)
    if sizes is None:
        scan.skipped = "the grid sizes could not be read"
        return
    num_rho, num_T = sizes
    counts_line, end = head[2][1], head[2][2]
    num_rows = num_rho * num_T
    expected = num_rho + num_T + 4 * num_rows
    if _too_big(expected, len(data) - end, counts_line, scan):
        return
    rest = data[end:]
    values, locator, bad = _parse_numbers(rest, counts_line)
    if locator is None and values.size != expected:
        values, locator, bad = _walk(rest, counts_line)
    formula = f"num_rho + num_T + 4 x num_rho x num_T = {num_rho} + {num_T} + 4 x {num_rows}"
    _report_bad_tokens(bad, SESAME, sizes, scan)
    if locator is not None and values.size != expected:
        _report_count(values.size, expected, formula, locator, SESAME, sizes, expected, scan)
        _report_layout(locator, num_rho + num_T, 4, "u P c s of one (rho, T) point", scan)
        _report_grid_lines(locator, sizes, scan)
    if locator is None:
        segments = [(0, num_rho), (num_rho, num_T), (num_rho + num_T, 4)]
        locator = _regular_locator(rest, counts_line, segments, 2 + num_rows)
        if locator is None:
            scan.irregular = (rest, counts_line)
    scan.locator = locator
    if values.size < num_rho + num_T:
        scan.skipped = "the file ends inside the grids"
        return
    values, missing = _fit(values, expected)
    for index, _, _ in bad:
        if index < expected:
            missing[index] = True
    rho = values[:num_rho].copy()
    T = values[num_rho : num_rho + num_T].copy()
    rows = values[num_rho + num_T :].reshape(num_T, num_rho, 4)
    rows_missing = missing[num_rho + num_T :].reshape(num_T, num_rho, 4)
    columns = {q: np.ascontiguousarray(rows[:, :, k].T) for k, q in enumerate(SESAME_COLUMNS)}
    if rows_missing.any():
        scan.unparsed = {
            q: np.ascontiguousarray(rows_missing[:, :, k].T) for k, q in enumerate(SESAME_COLUMNS)
        }
    base = num_rho + num_T
    scan.layout = {q: (base + k, 4, 4 * num_rho) for k, q in enumerate(SESAME_COLUMNS)}
    scan.layout.update({"rho": (0, 1, 0), "T": (num_rho, 1, 0)})
    scan.table = SesameTable(rho=rho, T=T, version_date=scan.version_date or 0, header=scan.header, **columns)


def _report_grid_lines(locator: Locator, sizes: list[int], scan: Scan) -> None:
    """When the grids sit one per line, say which grid line holds the wrong number of entries."""
    if locator.per_line.size < 2:
        return
    for seg, (name, size) in enumerate(zip(("rho", "T"), sizes, strict=True)):
        count = int(locator.per_line[seg])
        if count != size and count > 4:
            line = int(locator.first_line[seg])
            scan.findings.append(
                Finding(
                    "counts",
                    "error",
                    f"the {name} grid on line {line} has {count} numbers, num_{name} = {size}",
                    line=line,
                    stats={"found": count, "expected": size},
                )
            )
            return


def scan_hm80_body(data: bytes, head: list, scan: Scan) -> None:
    names = "log_rho_min log_rho_max num_rho log_u_min log_u_max num_u"
    if len(head) < 7:
        line = head[-1][1]
        msg = f"the file ends on line {line}, before '{names}'"
        scan.findings.append(Finding("counts", "error", msg, line=line, swift_fails=True))
        scan.skipped = "the grid line could not be read"
        return
    line = head[1][1]
    bounds = []
    for position in (1, 2, 4, 5):
        try:
            bounds.append(float(head[position][0]))
        except ValueError:
            found = " ".join(show_token(t[0]) for t in head[1:7])
            msg = f"expected '{names}' on line {line}, found {found}"
            scan.findings.append(Finding("counts", "error", msg, line=line, swift_fails=True))
            scan.skipped = "the grid line could not be read"
            return
    sizes = _int_counts(head, (3, 6), "num_rho num_u", scan)
    if sizes is None:
        scan.skipped = "the grid sizes could not be read"
        return
    num_rho, num_u = sizes
    block = num_rho * num_u
    expected = 2 * block
    end = head[6][2]
    if _too_big(expected, len(data) - end, line, scan):
        return
    rest = data[end:]
    values, locator, bad = _parse_numbers(rest, line)
    if locator is None and values.size != expected:
        values, locator, bad = _walk(rest, line)
    _report_bad_tokens(bad, HM80, sizes, scan)
    formula = f"a P block and a T block of num_rho x num_u = {num_rho} x {num_u}"
    if locator is not None and values.size != expected:
        _report_count(values.size, expected, formula, locator, HM80, sizes, block, scan)
        _report_layout(locator, 0, num_u, "one density's values at every u", scan)
    if locator is None:
        locator = _regular_locator(rest, line, [(0, num_u)], 2 * num_rho)
        if locator is None:
            scan.irregular = (rest, line)
    scan.locator = locator
    values, missing = _fit(values, expected)
    for index, _, _ in bad:
        if index < expected:
            missing[index] = True
    if missing.any():
        scan.unparsed = {
            "P": missing[:block].reshape(num_rho, num_u),
            "T": missing[block:].reshape(num_rho, num_u),
        }
    scan.layout = {"P": (0, num_u, 1), "T": (block, num_u, 1)}
    scan.grid_lines = {"log_rho": line, "log_u": line}
    log_rho_min, log_rho_max, log_u_min, log_u_max = bounds
    scan.table = HM80Table(
        log_rho_min=log_rho_min,
        log_rho_max=log_rho_max,
        log_u_min=log_u_min,
        log_u_max=log_u_max,
        P=values[:block].reshape(num_rho, num_u).copy(),
        T=values[block:].reshape(num_rho, num_u).copy(),
        version_date=scan.version_date or 0,
        header=scan.header,
    )
