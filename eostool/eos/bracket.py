"""SWIFT's bracket search over table rows, vectorised (``src/utilities.h`` in SWIFTSIM/SWIFT), and the
arithmetic the table look-ups share: the interpolation weight and SWIFT's float32 precision.

``find_value_in_monot_incr_array(x, array, n)`` bisects with ``low = 0, high = n`` and returns -1 for
x below ``array[0]``, n for x at or above ``array[n - 1]``, else the index the bisection ends on;
``vertical_find_value_in_monot_incr_array`` does the same down a column of a row-major table, with
``high = n_row - 1`` to start. The SESAME look-ups clamp the result to a cell, -1 -> 0 and
n -> n - 2, and interpolate with weight (x - v[i]) / (v[i + 1] - v[i]), or 1 when the two are equal.

:func:`swift_find` repeats the bisection step for step (exact for any values); :class:`RowSearch`
gives the same cells much faster for rows that are finite and non-decreasing. Both work on float64
or float32 tables and give their values in the table's own type.

Precision: SWIFT computes in float32. With ``precision="float32"`` the look-ups hold the table in
float32 and do every step in float32 (numpy's float32 arithmetic is IEEE, one rounding per operation,
as C without FMA contraction); :func:`log` and :func:`exp` then take the float64 function of the
float32 value and round it to float32, which is correctly rounded and so almost always equals glibc's
``logf`` and ``expf`` (numpy's own float32 ``log`` and ``exp`` are a few ulps off far more often).
"""

from __future__ import annotations

import dataclasses
import functools
import zlib
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from eostool.errors import InputError
from eostool.model import FloatArray

IntArray = NDArray[np.intp]
#: A row search's buckets as named arrays (:meth:`RowSearch.state`).
StateArrays = dict[str, NDArray[Any]]


class ArrayStore(Protocol):
    """Somewhere to keep named sets of arrays between runs (the table cache gives one): ``load``
    returns None for a set it does not have; ``save`` may silently keep nothing."""

    def load(self, name: str) -> StateArrays | None: ...

    def save(self, name: str, arrays: StateArrays) -> None: ...


#: The precisions the table look-ups offer: float64, or float32 as SWIFT computes.
PRECISIONS: dict[str, type[np.floating[Any]]] = {"float64": np.float64, "float32": np.float32}


def precision_dtype(precision: str) -> type[np.floating[Any]]:
    """The numpy float type of a precision name, ``"float64"`` or ``"float32"``."""
    try:
        return PRECISIONS[precision]
    except (KeyError, TypeError):
        msg = f"unknown precision {precision!r}: choose one of {', '.join(map(repr, PRECISIONS))}"
        raise InputError(msg) from None


def complex_dtype(dtype: Any) -> type[np.complexfloating[Any, Any]]:
    """The complex type whose two parts are of the float type ``dtype``."""
    return np.complex64 if np.dtype(dtype) == np.float32 else np.complex128


def log(x: FloatArray, out: FloatArray | None = None) -> FloatArray:
    """Natural log in x's own precision: float64 ``np.log``; for float32 the float64 log rounded to
    float32 (correctly rounded, as glibc's ``logf`` almost always is). ``out`` may be x itself."""
    if x.dtype == np.float32:
        return np.log(x, dtype=np.float64, out=np.empty_like(x) if out is None else out)
    return np.log(x, out=out)


def exp(x: FloatArray, out: FloatArray | None = None) -> FloatArray:
    """Exponential in x's own precision (float32: the float64 exp rounded, as for :func:`log`);
    float32 results beyond its range overflow to inf and underflow to 0, as ``expf``'s do."""
    if x.dtype == np.float32:
        return np.exp(x, dtype=np.float64, out=np.empty_like(x) if out is None else out)
    return np.exp(x, out=out)


def swift_find(
    flat: FloatArray, base: IntArray | int, stride: int, n: int, x: FloatArray, high: int | None = None
) -> IntArray:
    """SWIFT's bisection ``find_value_in_monot_incr_array``, vectorised and step for step.

    Searches the n values ``flat[base + i * stride]`` for each x: -1 if x is below the first, n if
    x is at or above the last, else the index the bisection ends on (for non-decreasing values, the
    i with v[i] <= x < v[i + 1]; for others, wherever SWIFT's bisection ends). ``high`` is the
    initial upper index: n for the row search, n - 1 for ``vertical_find_...``.
    """
    low = np.zeros(x.shape, dtype=np.intp)
    up = np.full(x.shape, n if high is None else high, dtype=np.intp)
    active = np.flatnonzero(up - low > 1)
    while active.size:
        mid = (up[active] + low[active]) // 2
        offset = base if np.isscalar(base) else base[active]
        goes_up = flat[offset + mid * stride] <= x[active]
        low[active[goes_up]] = mid[goes_up]
        up[active[~goes_up]] = mid[~goes_up]
        active = active[up[active] - low[active] > 1]
    result = low
    result[flat[base + (n - 1) * stride] <= x] = n
    result[x < flat[base]] = -1  # SWIFT tests this first, so it wins
    return result


def clamp_cell(found: IntArray, n: int) -> IntArray:
    """SWIFT's clamping of a search result to a cell: -1 -> 0 and n -> n - 2."""
    return np.clip(found, 0, n - 2)


def _bucket_dtype(dtype: np.dtype[Any]) -> np.dtype[Any]:
    """One bucket's record, with values in the table's float type."""
    f = dtype.str
    return np.dtype(
        [("follow", f), ("low", f), ("high", f), ("follow_2", f), ("cell", "i4"), ("cell_2", "i4")]
    )


@dataclass(frozen=True, eq=False)
class _Level:
    """One level of buckets over segments of rows (level 0: whole rows; then crowded buckets)."""

    low: FloatArray  # per segment: the value at its first node
    scale: FloatArray  # buckets per unit of value
    top: IntArray  # the last bucket, relative to the segment's first
    top_float: FloatArray  # the same, in the table's float type
    offset: IntArray  # the segment's first bucket
    records: NDArray[np.void]
    segment_of: IntArray | None  # the segment number of each bucket of the level above, or -1
    # the buckets holding two or more distinct values: their numbers, rows, k and node counts
    crowded: tuple[IntArray, IntArray, IntArray, IntArray] | None


class RowSearch:
    """Cells of x in given rows of a table whose rows are searched as SWIFT searches them.

    ``cells(rows, x)`` returns the clamped cell i of each x in its row (SWIFT's search result k
    clamped to 0 .. n - 2) and the row's values at i and i + 1. Tables whose rows are not finite and
    non-decreasing use SWIFT's step-by-step bisection (:func:`swift_find`); so do the rows that are
    not, in a table where others are (``slow_rows``: the buckets are made with a copy of a good row
    in their place). For the others (u after SWIFT's monotonic fix, the grids) an exact table-driven
    equivalent of the bisection is used:

    Each row is cut into uniform buckets, and a node's bucket is computed with the same floating-point
    operations as a query's, so nodes in lower buckets are below the query and nodes in higher
    buckets above it. A bucket stores k for a query above its lower nodes, with k's cell and values,
    and the node after k ("follow"): a query at or above it has the next result k2 (the end of the
    run of equal values at k + 1, stored too) unless it also reaches the node after k2
    ("follow_2"). Buckets holding two or more distinct values are cut again into finer buckets over
    their own nodes, the same way, up to ``MAX_LEVELS``; what remains goes to the bisection.
    """

    MAX_LEVELS = 3
    #: Most buckets per level (40 bytes each): huge tables get fewer buckets per node.
    MAX_BUCKETS = 1 << 21
    #: The version of the layout of :meth:`state`: bumped whenever the buckets are made differently.
    LAYOUT = 1

    def __init__(self, table: FloatArray, buckets_per_node: float = 2.0, state: StateArrays | None = None):
        """Buckets over the rows of ``table``; or, with ``state`` (from :meth:`state` of a search
        over the same values), the buckets saved there, checked against the table."""
        dtype = np.float32 if np.asarray(table).dtype == np.float32 else np.float64
        table = np.ascontiguousarray(table, dtype=dtype)
        self.dtype = table.dtype
        self.num_rows, self.n = num_rows, n = table.shape
        self.flat = table.ravel()
        self.buckets_per_node = buckets_per_node
        self.slow_rows = np.zeros(0, dtype=np.intp)
        self.restored = state is not None and self._restore(state)
        if self.restored:
            return
        with np.errstate(invalid="ignore"):
            good = np.isfinite(table).all(axis=1) & (np.diff(table, axis=1) >= 0).all(axis=1)
        self.fast = bool(good.any())
        if not self.fast:
            return
        if not good.all():  # those rows are bisected; the buckets see a good row in their place
            self.slow_rows = np.flatnonzero(~good)
            table = table.copy()
            table[self.slow_rows] = table[np.flatnonzero(good)[0]]
        # the last index of the run of equal values that each node belongs to
        is_end = np.ones(table.shape, dtype=bool)
        is_end[:, :-1] = table[:, 1:] != table[:, :-1]
        ends = np.where(is_end, np.arange(n), n)
        del is_end
        self.run_end = np.minimum.accumulate(ends[:, ::-1], axis=1)[:, ::-1].ravel().astype(np.int32)
        del ends
        first = np.zeros(num_rows, dtype=np.intp)
        per_node = min(buckets_per_node, self.MAX_BUCKETS / table.size)
        top = self._level(np.arange(num_rows), first, first + n - 1, per_node, None)
        self.levels = [top]
        self.buckets = int(top.top[0]) + 1
        self.low_scale = np.empty(top.low.size, dtype=complex_dtype(dtype))
        self.low_scale.real = top.low
        self.low_scale.imag = top.scale
        while len(self.levels) < self.MAX_LEVELS:
            at, rows, k, count = self.levels[-1].crowded
            if not at.size:
                break
            # fewer than MAX_BUCKETS segments
            segment_of = np.full(self.levels[-1].records.size, -1, dtype=np.int32)
            segment_of[at] = np.arange(at.size)
            per_node = min(1.0, self.MAX_BUCKETS / count.sum())
            self.levels.append(self._level(rows, k + 1, k + count, per_node, segment_of))
        # what told the next level where to go is not needed by queries (a third of the memory)
        self.levels = [dataclasses.replace(level, crowded=None) for level in self.levels]

    def state(self) -> StateArrays:
        """The buckets as named arrays, to save and give back to the constructor (which then
        skips building them). They carry a checksum of the table they were made from."""
        arrays: StateArrays = {"check": self._check(), "fast": np.array(self.fast)}
        if not self.fast:
            return arrays
        if self.slow_rows.size:  # "fast" stays False for readers that know no slow rows
            arrays.update(fast=np.array(False), partial=np.array(True), slow_rows=self.slow_rows)
        arrays.update(run_end=self.run_end, low_scale=self.low_scale, buckets=np.array(self.buckets))
        for i, level in enumerate(self.levels):
            for name in ("low", "scale", "top", "top_float", "offset", "records", "segment_of"):
                value = getattr(level, name)
                if value is not None:
                    arrays[f"level{i}.{name}"] = value
        return arrays

    def _check(self) -> NDArray[np.uint64]:
        """What a saved state must match: the layout, the table's shape, type and CRC-32, and the
        buckets per node asked for."""
        crc = zlib.crc32(memoryview(self.flat).cast("B"))
        shape = (self.LAYOUT, self.num_rows, self.n, self.dtype.itemsize, crc)
        per_node = np.float64(self.buckets_per_node).view(np.uint64)
        return np.array([*shape, per_node], dtype=np.uint64)

    def _restore(self, state: StateArrays) -> bool:
        """Take the buckets of a saved state, if it was made from this table; else False."""
        check = state.get("check")
        if check is None or not np.array_equal(check, self._check()):
            return False
        fields = ("low", "scale", "top", "top_float", "offset", "records")
        levels = []
        while f"level{len(levels)}.records" in state:
            prefix = f"level{len(levels)}."
            values = {name: state.get(prefix + name) for name in fields}
            segment_of = state.get(prefix + "segment_of")
            if any(v is None for v in values.values()) or (levels and segment_of is None):
                return False  # an incomplete set
            levels.append(_Level(**values, segment_of=segment_of, crowded=None))
        partial = bool(state.get("partial", False))
        if partial and "slow_rows" not in state:
            return False
        fast = bool(state.get("fast", False)) or partial
        if not fast:  # saved before slow rows were told apart: made again if some rows are good
            table = self.flat.reshape(self.num_rows, self.n)
            with np.errstate(invalid="ignore"):
                if (np.isfinite(table).all(axis=1) & (np.diff(table, axis=1) >= 0).all(axis=1)).any():
                    return False
        if fast and not (levels and all(k in state for k in ("run_end", "low_scale", "buckets"))):
            return False
        self.fast, self.levels = fast, levels
        if partial:
            self.slow_rows = np.asarray(state["slow_rows"], dtype=np.intp)
        if fast:
            self.run_end, self.low_scale = state["run_end"], state["low_scale"]
            self.buckets = int(state["buckets"])
        return True

    @functools.cached_property
    def pairs(self) -> NDArray[np.complexfloating[Any, Any]]:
        """Each cell's two values (v[i], v[i + 1]) as one complex number, row after row: made when
        the bisection first needs them (the buckets rarely leave a point to it)."""
        table = self.flat.reshape(self.num_rows, self.n)
        pairs = np.empty((self.num_rows, self.n - 1), dtype=complex_dtype(self.dtype))
        pairs.real = table[:, :-1]
        pairs.imag = table[:, 1:]
        return pairs.ravel()

    def _level(
        self, rows: IntArray, first: IntArray, last: IntArray, per_node: float, segment_of: Any
    ) -> _Level:
        """Buckets over the nodes first..last of the given rows (the segments), uniform in value."""
        n = self.n
        count = last - first + 1
        num_buckets = np.maximum(np.ceil(per_node * count), 1).astype(np.intp)
        offset = np.concatenate([[0], np.cumsum(num_buckets)[:-1]]).astype(np.intp)
        nodes_before = np.concatenate([[0], np.cumsum(count)[:-1]]).astype(np.intp)
        low = self.flat[rows * n + first]
        span = self.flat[rows * n + last] - low
        # any positive scale keeps a constant row's buckets monotonic; a huge one (inf) does too
        scale = np.ones(rows.size, dtype=self.dtype)
        with np.errstate(over="ignore"):
            np.divide(num_buckets, span, out=scale, where=span > 0)
        of_node = np.repeat(np.arange(rows.size), count)
        node = np.arange(of_node.size) - nodes_before[of_node] + first[of_node]
        flat_node = rows[of_node] * n + node
        t = self.flat[flat_node] - low[of_node]  # the same operations as a query's
        with np.errstate(invalid="ignore"):  # 0 * inf: NaN, bucket 0 as for a query
            t *= scale[of_node]
        np.fmax(t, 0.0, out=t)
        np.fmin(t, (num_buckets - 1)[of_node].astype(self.dtype), out=t)
        bucket = t.astype(np.intp) + offset[of_node]
        del t
        total = int(num_buckets.sum())
        counts = np.bincount(bucket, minlength=total)
        new_value = node == first[of_node]
        new_value[1:] |= self.flat[flat_node[1:]] != self.flat[flat_node[:-1]]
        distinct = np.bincount(bucket[new_value], minlength=total)
        del bucket, new_value, node, flat_node, of_node  # the node arrays: the peak is the bucket arrays
        of_bucket = np.repeat(np.arange(rows.size), num_buckets)
        below = np.cumsum(counts) - counts  # nodes in lower buckets (of all segments so far)
        k = below - nodes_before[of_bucket] + first[of_bucket] - 1
        del below
        base = rows[of_bucket] * n
        # what the next level needs (only for its crowded buckets), taken now so that the big
        # temporaries go before the records come
        at = np.flatnonzero(distinct >= 2)
        crowded = (at, rows[of_bucket[at]], k[at], counts[at])
        del of_bucket, distinct, counts

        def after(k: IntArray) -> FloatArray:  # the node after k; NaN (never reached) after the last
            return np.where(k < n - 1, self.flat[base + np.minimum(k + 1, n - 1)], np.nan)

        records = np.empty(total, dtype=_bucket_dtype(self.dtype))
        records["follow"] = after(k)
        k_2 = self.run_end[base + np.minimum(k + 1, n - 1)]
        records["follow_2"] = after(k_2)
        records["cell_2"] = np.clip(k_2, 0, n - 2)
        del k_2
        cell = np.clip(k, 0, n - 2)
        records["cell"] = cell
        cell += base
        records["low"] = self.flat[cell]
        cell += 1
        records["high"] = self.flat[cell]
        del cell
        top = num_buckets - 1
        return _Level(low, scale, top, top.astype(self.dtype), offset, records, segment_of, crowded)

    def cells(self, rows: IntArray | None, x: FloatArray) -> tuple[IntArray, FloatArray, FloatArray]:
        """Clamped cell index i of each x (SWIFT's search result clamped to 0 .. n - 2) and the
        row's values at i and i + 1. x must be of the table's float type (the buckets of queries
        and nodes must come from the same arithmetic)."""
        if x.dtype != self.dtype:
            msg = f"queries of dtype {x.dtype} in a {self.dtype} row search"
            raise TypeError(msg)
        n = self.n
        if not self.fast:
            found = swift_find(self.flat, 0 if rows is None else rows * n, 1, n, x)
            i = clamp_cell(found, n)
            pair = np.take(self.pairs, i if rows is None else i + rows * (n - 1))
            return i, pair.real, pair.imag
        with np.errstate(invalid="ignore"):
            if rows is None:
                t = x - self.low_scale[0].real
                t *= self.low_scale[0].imag
            else:
                low_scale = np.take(self.low_scale, rows)
                t = x - low_scale.real
                t *= low_scale.imag
        np.fmax(t, 0.0, out=t)  # NaN -> 0: bucket 0, cell 0, as SWIFT's bisection gives NaN
        np.fmin(t, self.buckets - 1, out=t)
        index = t.astype(np.intp)
        if rows is not None:
            index += rows * self.buckets
        record = np.take(self.levels[0].records, index)
        cell, low, high = record["cell"], record["low"], record["high"]
        todo = self._resolve(record, x, cell, low, high)
        index = index[todo]
        for level in self.levels[1:]:  # points in crowded buckets: the finer buckets
            if not todo.size:
                break
            segment = level.segment_of[index]
            x_todo = x[todo]
            t = x_todo - level.low[segment]
            with np.errstate(invalid="ignore"):
                t *= level.scale[segment]
            np.fmax(t, 0.0, out=t)
            np.fmin(t, level.top_float[segment], out=t)
            index = t.astype(np.intp) + level.offset[segment]
            fine = np.take(level.records, index)
            f_cell, f_low, f_high = fine["cell"], fine["low"], fine["high"]
            rest = self._resolve(fine, x_todo, f_cell, f_low, f_high)
            cell[todo], low[todo], high[todo] = f_cell, f_low, f_high
            todo, index = todo[rest], index[rest]
        if self.slow_rows.size and rows is not None:  # rows that are not non-decreasing: bisected
            todo = np.union1d(todo, np.flatnonzero(self._slow_row[rows]))
        if todo.size:  # still crowded: the bisection
            row = 0 if rows is None else rows[todo]
            i = clamp_cell(swift_find(self.flat, row * n, 1, n, x[todo]), n)
            pair = np.take(self.pairs, i + row * (n - 1))
            cell[todo], low[todo], high[todo] = i, pair.real, pair.imag
        return cell, low, high

    @functools.cached_property
    def _slow_row(self) -> NDArray[np.bool_]:
        slow = np.zeros(self.num_rows, dtype=bool)
        slow[self.slow_rows] = True
        return slow

    def _resolve(self, record: Any, x: FloatArray, cell: Any, low: Any, high: Any) -> IntArray:
        """Take the records' second result where x reaches "follow"; return the points that also
        reach "follow_2" (their result lies further on)."""
        second = np.flatnonzero(record["follow"] <= x)
        if not second.size:
            return second
        follow = record["follow"][second]
        follow_2 = record["follow_2"][second]
        # k2 the last node: the cell is the last one, (v[n-2], v[n-1]), where v[n-1] is "follow"
        # and so is v[n-2] unless k = n - 2 (then the record's own values are right)
        top = np.isnan(follow_2)
        new_low = follow.copy()
        keep = top & (cell[second] == self.n - 2)
        new_low[keep] = low[second][keep]
        cell[second] = record["cell_2"][second]
        low[second] = new_low
        high[second] = np.where(top, follow, follow_2)
        return second[follow_2 <= x[second]]


def weight(x: FloatArray, low: FloatArray, high: FloatArray) -> FloatArray:
    """SWIFT's interpolation weight (x - low) / (high - low), and 1 where high == low (SWIFT's test,
    which also holds for two equal infinities), in the inputs' precision."""
    with np.errstate(divide="ignore", invalid="ignore"):
        step = high - low
        result = x - low
        result /= step
    same = step == 0
    undefined = np.isnan(step)  # inf - inf: equal infinities are equal for SWIFT's test
    if undefined.any():
        same |= undefined & (high == low)
    if same.any():
        result[same] = 1.0
    return result
