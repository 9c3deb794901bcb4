"""The numbers after a SWIFT text table's header, checked against its grid sizes, with located diagnostics.

This is the body half of the one grammar of SWIFT text (:mod:`eostool.formats.swift_grammar` is the
header half): :class:`Diagnostic` is one located problem, :class:`TextScan` what a scan found and the
table it built. The numbers are parsed once, fast (:mod:`eostool.formats.swift_numbers`); only when
that fails, or the count is wrong, are they walked token by token to say which line holds what.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from eostool.formats.swift_numbers import (
    Locator,
    parse_numbers,
    regular_locator,
    token_locator,
    walk_tokens,
)
from eostool.model import HM80Table, SesameTable

#: The two kinds of SWIFT text, by their format names.
SESAME_KIND = "swift"
HM80_KIND = "hm80"
#: How many diagnostics of one kind are listed one by one before a single summary.
MAX_LISTED = 10
SESAME_COLUMNS = ("u", "P", "c", "s")
#: Above this many numbers, grid sizes that the file cannot hold are refused before any allocation.
HUGE_COUNT = 10_000_000
_INT = re.compile(rb"[+-]?\d+")


@dataclass(frozen=True, eq=False)
class Diagnostic:
    """One problem of a SWIFT text file, located.

    ``part`` is the part of the grammar it concerns (``format``, ``header``, ``version-date``,
    ``counts``: validate reports each under the check of that name); ``severity`` is ``error`` (the
    strict reader refuses the file), ``warning`` or ``info``; ``line`` and ``column`` are 1-based;
    ``expected`` and ``found`` say what the grammar wanted there and what the file holds;
    ``code`` names the rule (``trailing-numbers`` is the one ``allow_trailing`` forgives);
    ``swift_fails`` is True when SWIFT v2026.04's reader fails on it too. ``hint`` is context that
    the strict reader's one-line error adds to the message (validation locates the point otherwise).
    """

    part: str
    severity: str
    message: str
    line: int | None = None
    column: int | None = None
    expected: str = ""
    found: str = ""
    code: str = ""
    stats: dict[str, Any] = field(default_factory=dict)
    swift_fails: bool = False
    hint: str = ""


@dataclass
class TextScan:
    """What the scan of a SWIFT text table found, and the table it built (None when it could not)."""

    kind: str
    diagnostics: list[Diagnostic] = field(default_factory=list)
    header: tuple[str, ...] = ()
    version_date: int | None = None
    version_line: int | None = None
    table: SesameTable | HM80Table | None = None
    #: per quantity, points whose number was missing or not a number
    unparsed: dict[str, NDArray[np.bool_]] = field(default_factory=dict)
    #: index, in the numbers after the grid sizes, of each quantity's (0, 0) entry and strides
    layout: dict[str, tuple[int, int, int]] = field(default_factory=dict)
    grid_lines: dict[str, int | None] = field(default_factory=dict)
    skipped: str | None = None
    #: extra numbers after the table: (how many, line of the first)
    trailing: tuple[int, int] | None = None
    locator: Locator | None = None
    #: how to build the Locator when a line is first asked for: (buf, start, end, first line,
    #: segments, lines) of the numbers
    pending: tuple[bytearray, int, int, int, list[tuple[int, int]], int] | None = None

    def add(self, part: str, severity: str, message: str, **where: Any) -> None:
        """Record a :class:`Diagnostic`."""
        self.diagnostics.append(Diagnostic(part, severity, message, **where))

    def errors(self, *, allow_trailing: bool = False) -> list[Diagnostic]:
        """The error-level diagnostics in file order (those without a line first)."""
        found = [
            d
            for d in self.diagnostics
            if d.severity == "error" and not (allow_trailing and d.code == "trailing-numbers")
        ]
        return sorted(found, key=lambda d: d.line or 0)

    def line_of(self, quantity: str, i: int, j: int = 0) -> int | None:
        """The file line holding ``quantity`` at (i, j) (grids: ``"rho"``/``"T"`` with index i)."""
        if quantity in self.grid_lines:
            return self.grid_lines[quantity]
        if self.locator is None and self.pending is not None:
            buf, start, end, first_line, segments, lines = self.pending
            self.locator = regular_locator(buf, start, end, first_line, segments, lines)
            if self.locator is None:
                self.locator = token_locator(buf, start, end, first_line)
            self.pending = None
        if self.locator is None or quantity not in self.layout:
            return None
        start, stride_i, stride_j = self.layout[quantity]
        return self.locator.line(start + i * stride_i + j * stride_j)


def counted(n: int, singular: str, plural: str | None = None) -> str:
    """``1 number``, ``2 numbers``."""
    return f"{n} {singular if n == 1 else plural or singular + 's'}"


def show_token(token: bytes) -> str:
    """A token as messages quote it (latin-1, at most 40 characters)."""
    text = bytes(token).decode("latin-1")
    return repr(text if len(text) <= 40 else text[:37] + "...")


# --- grid sizes ------------------------------------------------------------------------------------


Token = tuple[bytes, int, int, int]  # (token, line, column, end offset)


def read_sizes(
    head: list[Token], positions: tuple[int, ...], names: tuple[str, str], scan: TextScan
) -> list[int] | None:
    """The grid sizes at ``positions`` of ``head``, or None after a ``counts`` error (sizes of 1
    are errors too, but the scan goes on: the table can still be built and checked)."""
    both = " ".join(names)
    if len(head) <= max(positions):
        line = head[-1][1]
        msg = f"the file ends on line {line}, before {both}"
        scan.add(
            "counts", "error", msg, line=line, expected=both, found="the end of the file", swift_fails=True
        )
        return None
    placed = [(name, *head[position][:3]) for name, position in zip(names, positions, strict=True)]
    for name, token, line, column in placed:
        if not _INT.fullmatch(token):
            found = show_token(token)
            msg = (
                f"expected {name} to be an integer on line {line} (the grid sizes {both} are "
                f"positive integers), found {found}"
            )
            where = {"line": line, "column": column, "expected": f"{name} (an integer)", "found": found}
            scan.add("counts", "error", msg, **where, swift_fails=True)
            return None
    sizes = [int(token) for _, token, _, _ in placed]
    for minimum, rule in (
        (1, "must be positive (SWIFT needs at least 2 grid points)"),
        (2, "must be at least 2 (SWIFT interpolates between grid points)"),
    ):
        small = [(p, size) for p, size in zip(placed, sizes, strict=True) if size < minimum]
        for (name, _, line, column), size in small:
            msg = f"{name} {rule}, found {size} on line {line}"
            where = {"line": line, "column": column, "expected": f"{name} >= 2", "found": str(size)}
            scan.add("counts", "error", msg, **where, swift_fails=True)
        if small:
            return None if minimum == 1 else sizes
    return sizes


def _too_big(expected: int, available: int, line: int, scan: TextScan) -> bool:
    # Every number takes at least two bytes (a digit and a separator). A truncated file is reported
    # number by number below; only sizes both absurd and impossible stop the scan here, before any
    # array is allocated.
    if expected <= available // 2 + 1 or expected <= HUGE_COUNT:
        return False
    msg = (
        f"the grid sizes on line {line} imply {expected} numbers, more than the "
        f"{available} bytes after them could hold"
    )
    scan.add(
        "counts",
        "error",
        msg,
        line=line,
        expected=f"at most {available // 2 + 1} numbers",
        found=f"{expected} numbers",
        code="claimed-size",
        swift_fails=True,
    )
    scan.skipped = "the grid sizes do not fit the file"
    return True


# --- describing places ---------------------------------------------------------------------------


def describe(index: int, kind: str, sizes: list[int]) -> str:
    """What the number at ``index`` (after the grid sizes) stands for."""
    if kind == SESAME_KIND:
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


def _row_note(index: int, kind: str, sizes: list[int]) -> str:
    if kind != SESAME_KIND or index < sum(sizes):
        return ""
    row, column = divmod(index - sum(sizes), 4)
    return f" (the {SESAME_COLUMNS[column]} of row {row + 1})"


def _last_name(kind: str, sizes: list[int]) -> str:
    return (
        f"s[{sizes[0] - 1}, {sizes[1] - 1}]" if kind == SESAME_KIND else f"T[{sizes[0] - 1}, {sizes[1] - 1}]"
    )


def _line_span(first: int, last: int) -> str:
    return f" (line {first})" if first == last else f" (lines {first}-{last})"


# --- reports -------------------------------------------------------------------------------------


def _report_bad_tokens(
    bad: list[tuple[int, int, int, bytes]], kind: str, sizes: list[int], scan: TextScan
) -> None:
    for index, line, column, token in bad[:MAX_LISTED]:
        what = describe(index, kind, sizes)
        msg = f"expected a number ({what}) on line {line}, found {show_token(token)}"
        scan.add(
            "counts",
            "error",
            msg,
            line=line,
            column=column,
            expected=f"a number ({what})",
            found=show_token(token),
            code="not-a-number",
            swift_fails=True,
            hint=_row_note(index, kind, sizes),
        )
    if len(bad) > MAX_LISTED:
        more = counted(len(bad) - MAX_LISTED, "more token is not a number", "more tokens are not numbers")
        scan.add(
            "counts",
            "error",
            more + _line_span(bad[MAX_LISTED][1], bad[-1][1]),
            line=bad[MAX_LISTED][1],
            stats={"non_numeric_tokens": len(bad)},
            code="not-a-number",
            swift_fails=True,
        )


def _report_count(
    found: int,
    expected: int,
    formula: str,
    locator: Locator,
    kind: str,
    sizes: list[int],
    swift_needs: int,
    scan: TextScan,
) -> None:
    """A ``counts`` error when the numbers after the grid sizes do not add up."""
    last_line = int(locator.first_line[-1]) if locator.first_line.size else scan.version_line
    stats = {"expected": expected, "found": found}
    if found < expected:
        missing = expected - found
        where = describe(found, kind, sizes)
        msg = (
            f"too few numbers: expected {formula}, found {found}: the file ends on line {last_line}, "
            f"{missing} short (from {where} to {_last_name(kind, sizes)}, the end of the table)"
        )
        scan.add(
            "counts",
            "error",
            msg,
            line=last_line,
            stats=stats,
            expected=f"{expected} numbers",
            found=f"{found} numbers",
            code="too-few-numbers",
            swift_fails=found < swift_needs,
        )
        return
    extra = found - expected
    extra_line = locator.line(expected)
    scan.trailing = (extra, extra_line)
    msg = (
        f"expected {formula}, found {found}: {extra} extra from line {extra_line}, after the end of the "
        f"table; SWIFT ignores {'it' if extra == 1 else 'them'}, eostool does not: it hides grid sizes "
        "that do not match the data (check the grid sizes)"
    )
    scan.add(
        "counts",
        "error",
        msg,
        line=extra_line,
        stats=stats,
        expected=f"{expected} numbers",
        found=f"{found} numbers",
        code="trailing-numbers",
    )


def _report_layout(locator: Locator, row_start: int, per_row: int, what: str, scan: TextScan) -> None:
    """``counts`` errors for lines in the data blocks that hold the wrong number of numbers."""
    in_rows = (locator.first_token >= row_start) & (locator.per_line != per_row)
    odd = np.flatnonzero(in_rows)
    if odd.size and odd[-1] == locator.first_token.size - 1:
        odd = odd[:-1]  # a short last line is what the count error already says
    for seg in odd[:MAX_LISTED]:
        line, count = int(locator.first_line[seg]), int(locator.per_line[seg])
        msg = f"line {line} has {counted(count, 'number')}, expected {per_row} ({what})"
        scan.add(
            "counts",
            "error",
            msg,
            line=line,
            stats={"found": count, "expected": per_row},
            expected=f"{per_row} numbers",
            found=f"{count}",
            code="line-layout",
        )
    if odd.size > MAX_LISTED:
        first = int(locator.first_line[odd[MAX_LISTED]])
        lines = counted(int(odd.size) - MAX_LISTED, "more line holds", "more lines hold")
        msg = f"{lines} other than {per_row} numbers, from line {first}"
        scan.add("counts", "error", msg, line=first, stats={"lines": int(odd.size)}, code="line-layout")


def _report_grid_lines(locator: Locator, sizes: list[int], scan: TextScan) -> None:
    """When the grids sit one per line, say which grid line holds the wrong number of entries."""
    if locator.per_line.size < 2:
        return
    for seg, (name, size) in enumerate(zip(("rho", "T"), sizes, strict=True)):
        count = int(locator.per_line[seg])
        if count != size and count > 4:
            line = int(locator.first_line[seg])
            msg = f"the {name} grid line holds {count} numbers, num_{name} is {size} (line {line})"
            scan.add(
                "counts",
                "error",
                msg,
                line=line,
                stats={"found": count, "expected": size},
                expected=f"{size} numbers",
                found=str(count),
                code="grid-line",
            )
            return


def _fit(
    values: NDArray[np.float64], expected: int, bad: list[tuple[int, int, int, bytes]]
) -> tuple[NDArray[np.float64], NDArray[np.bool_] | None]:
    """``values`` cut or NaN-padded to ``expected``, and the mask of entries that are missing or
    not numbers (None when there are none: the usual case, which allocates nothing)."""
    if values.size >= expected and not bad:
        return values[:expected], None
    missing = np.zeros(expected, dtype=bool)
    missing[values.size :] = True
    for index, *_ in bad:
        if index < expected:
            missing[index] = True
    if values.size >= expected:
        return values[:expected], missing
    padded = np.full(expected, np.nan)
    padded[: values.size] = values
    return padded, missing


def _numbers(
    buf: bytearray, start: int, end: int, expected: int, first_line: int
) -> tuple[NDArray[np.float64], Locator | None, list[tuple[int, int, int, bytes]]]:
    """The numbers of ``buf[start:end]``: the fast parse when it gives ``expected`` of them,
    else the walk, with its Locator and bad tokens."""
    values = parse_numbers(buf, start, end, expected)
    if values is not None:
        return values, None, []
    return walk_tokens(buf, start, end, first_line)


# --- the two bodies ------------------------------------------------------------------------------


def scan_sesame_body(buf: bytearray, size: int, head: list[Token], scan: TextScan) -> None:
    """``num_rho num_T``, the rho and T grids and the ``u P c s`` rows (rho fastest), into
    ``scan.table``; SWIFT's ``load_table_SESAME`` (``sesame.h``) reads the same stream."""
    sizes = read_sizes(head, (1, 2), ("num_rho", "num_T"), scan)
    if sizes is None:
        scan.skipped = "the grid sizes could not be read"
        return
    num_rho, num_T = sizes
    counts_line, start = head[2][1], head[2][3]
    num_rows = num_rho * num_T
    expected = num_rho + num_T + 4 * num_rows
    if _too_big(expected, size - start, counts_line, scan):
        return
    values, locator, bad = _numbers(buf, start, size, expected, counts_line)
    formula = (
        f"{expected} numbers after the grid sizes (num_rho + num_T + 4 x num_rho x num_T = "
        f"{num_rho} + {num_T} + 4 x {num_rows})"
    )
    _report_bad_tokens(bad, SESAME_KIND, sizes, scan)
    if locator is not None and values.size != expected:
        _report_count(values.size, expected, formula, locator, SESAME_KIND, sizes, expected, scan)
        _report_layout(locator, num_rho + num_T, 4, "u P c s of one (rho, T) point", scan)
        _report_grid_lines(locator, sizes, scan)
    scan.locator = locator
    if locator is None:
        segments = [(0, num_rho), (num_rho, num_T), (num_rho + num_T, 4)]
        scan.pending = (buf, start, size, counts_line, segments, 2 + num_rows)
    if values.size < num_rho + num_T:
        scan.skipped = "the file ends inside the grids"
        return
    values, missing = _fit(values, expected, bad)
    base = num_rho + num_T
    rows = values[base:].reshape(num_T, num_rho, 4)
    columns = {q: np.ascontiguousarray(rows[:, :, k].T) for k, q in enumerate(SESAME_COLUMNS)}
    rows_missing = None if missing is None else missing[base:].reshape(num_T, num_rho, 4)
    if rows_missing is not None and rows_missing.any():
        scan.unparsed = {
            q: np.ascontiguousarray(rows_missing[:, :, k].T) for k, q in enumerate(SESAME_COLUMNS)
        }
    scan.layout = {q: (base + k, 4, 4 * num_rho) for k, q in enumerate(SESAME_COLUMNS)}
    scan.layout.update({"rho": (0, 1, 0), "T": (num_rho, 1, 0)})
    scan.table = SesameTable(
        rho=values[:num_rho].copy(),
        T=values[num_rho:base].copy(),
        version_date=scan.version_date or 0,
        header=scan.header,
        **columns,
    )


_HM80_GRID = "log_rho_min log_rho_max num_rho log_u_min log_u_max num_u"


def _hm80_bounds(head: list[Token], scan: TextScan) -> list[float] | None:
    """log_rho_min, log_rho_max, log_u_min, log_u_max from the grid line, or None after an error."""
    if len(head) < 7:
        line = head[-1][1]
        scan.add(
            "counts",
            "error",
            f"the file ends on line {line}, before '{_HM80_GRID}'",
            line=line,
            expected=_HM80_GRID,
            found="the end of the file",
            swift_fails=True,
        )
        return None
    bounds = []
    for position in (1, 2, 4, 5):
        token, line, column, _ = head[position]
        try:
            bounds.append(float(token))
        except ValueError:
            found = " ".join(show_token(t[0]) for t in head[1:7])
            scan.add(
                "counts",
                "error",
                f"expected '{_HM80_GRID}' on line {line}, found {found}",
                line=line,
                column=column,
                expected=_HM80_GRID,
                found=found,
                swift_fails=True,
            )
            return None
    log_rho_min, log_rho_max, log_u_min, log_u_max = bounds
    if not (log_rho_max > log_rho_min and log_u_max > log_u_min):
        line = head[1][1]
        msg = (
            f"the grid needs log_rho_max > log_rho_min and log_u_max > log_u_min, found "
            f"{log_rho_min}..{log_rho_max} and {log_u_min}..{log_u_max} on line {line}"
        )
        scan.add(
            "counts", "error", msg, line=line, expected="increasing grid ends", found=msg.split("found ")[1]
        )
    return bounds


def scan_hm80_body(buf: bytearray, size: int, head: list[Token], scan: TextScan) -> None:
    """The grid line, then the P block and the T block (num_rho lines of num_u), into
    ``scan.table``; SWIFT's ``load_table_HM80`` (``hm80.h``) reads the same stream (the P block only)."""
    bounds = _hm80_bounds(head, scan)
    if bounds is None:
        scan.skipped = "the grid line could not be read"
        return
    sizes = read_sizes(head, (3, 6), ("num_rho", "num_u"), scan)
    if sizes is None:
        scan.skipped = "the grid sizes could not be read"
        return
    num_rho, num_u = sizes
    block = num_rho * num_u
    expected = 2 * block
    line, start = head[1][1], head[6][3]
    if _too_big(expected, size - start, line, scan):
        return
    values, locator, bad = _numbers(buf, start, size, expected, line)
    _report_bad_tokens(bad, HM80_KIND, sizes, scan)
    formula = (
        f"2 x {num_rho} x {num_u} = {expected} numbers after the grid line (a P block and a T block "
        "of num_rho x num_u)"
    )
    if locator is not None and values.size != expected:
        _report_count(values.size, expected, formula, locator, HM80_KIND, sizes, block, scan)
        _report_layout(locator, 0, num_u, "one density's values at every u", scan)
    scan.locator = locator
    if locator is None:
        scan.pending = (buf, start, size, line, [(0, num_u)], 2 * num_rho)
    values, missing = _fit(values, expected, bad)
    if missing is not None and missing.any():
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
