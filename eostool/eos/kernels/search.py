"""Compiled bracket search of table rows (numba): the cell SWIFT's ``find_value_in_monot_incr_array``
(``src/utilities.h``) gives, clamped to 0 .. n - 2 as the SESAME look-ups clamp it, found through a
bucket index instead of the bisection.

For a row that is non-decreasing and holds no NaN, SWIFT's bisection ends on the last node <= x
(the invariant ``v[low] <= x < v[high]`` holds at every step), so the clamped cell is
``clamp(count(v <= x) - 1, 0, n - 2)``: NaN x counts 0 nodes (cell 0, as the bisection gives), x
at or above the last node counts n (cell n - 2). The count is found from a bucket index: each row
is cut into ``buckets`` buckets uniform in value, a value's bucket being
``int(clamp((x - low) * scale, 0, buckets - 1))`` (NaN -> 0) in the table's float type. That
function is non-decreasing in x, and nodes and queries go through the very same compiled code, so
every node in a lower bucket than x is <= x and every node in a higher one is > x: only the nodes
of x's own bucket (``start[b]`` .. ``start[b + 1]``) are compared with x. Rows that are not
non-decreasing or hold NaN are searched by SWIFT's own bisection, step for step.
"""

from __future__ import annotations

import numba
import numpy as np

#: Buckets per node of a table's rows (queries uniform in value then meet about one node each).
BUCKETS_PER_NODE = 1
#: A bucket with more nodes than this is bisected before the last few are scanned.
SCAN = 4


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def bucket(x, low, scale, top):
    """The bucket of x: int(clamp((x - low) * scale, 0, top)), NaN -> 0, in x's float type."""
    t = (x - low) * scale
    if t > top:
        t = top
    if not t >= 0:  # NaN or negative
        t = top - top
    return int(t)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def build_index(table, low, scale, top, start):
    """Fill ``start`` (rows x (buckets + 1), int32): the number of the row's nodes in lower buckets."""
    rows, n = table.shape
    buckets = start.shape[1] - 1
    for r in range(rows):
        for b in range(buckets + 1):
            start[r, b] = 0
        for j in range(n):
            start[r, bucket(table[r, j], low[r], scale[r], top) + 1] += 1
        for b in range(buckets):
            start[r, b + 1] += start[r, b]


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def bucket_nodes(r, x, monotone, low, scale, top, start):
    """The nodes of row r that x's bucket holds, ``(first, stop)``: every node before ``first`` is
    <= x, every node from ``stop`` on is > x. ``(-1, -1)`` for a row searched by bisection."""
    if not monotone[r]:
        return -1, -1
    b = bucket(x, low[r], scale[r], top)
    return start[r, b], start[r, b + 1]


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def cell_in(table, r, x, first, stop):
    """The clamped SWIFT cell (0 .. n - 2) of x in row r of ``table``, from :func:`bucket_nodes`."""
    n = table.shape[1]
    j = first
    if j >= 0:
        high = stop
        while high - j > SCAN:  # every node before j is <= x, every node from high on is > x
            mid = (j + high) >> 1
            if table[r, mid] <= x:
                j = mid + 1
            else:
                high = mid
        while j < high and table[r, j] <= x:
            j += 1
        k = j - 1
    else:  # SWIFT's bisection, step for step
        lo = 0
        hi = n
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if table[r, mid] <= x:
                lo = mid
            else:
                hi = mid
        if x < table[r, 0]:
            k = -1
        elif table[r, n - 1] <= x:
            k = n
        else:
            k = lo
    if k < 0:
        return 0
    if k > n - 2:
        return n - 2
    return k


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def find_cell(table, r, x, monotone, low, scale, top, start):
    """The clamped SWIFT cell (0 .. n - 2) of x in row r of ``table``."""
    first, stop = bucket_nodes(r, x, monotone, low, scale, top, start)
    return cell_in(table, r, x, first, stop)


def frozen(values: np.ndarray, dtype: object = None) -> np.ndarray:
    """A read-only C-contiguous view of ``values`` (a copy only where the layout or type needs one):
    the kernels then see one array type whatever the caller's flags (read-only tables from the
    cache, writable arrays), so that numba compiles and caches each kernel once per precision."""
    view = np.ascontiguousarray(values, dtype=dtype).view()
    view.flags.writeable = False
    return view


class RowIndex:
    """The bucket index of the rows of a 2-D table (float32 or float64), for :func:`find_cell`."""

    def __init__(self, table: np.ndarray, buckets: int | None = None):
        """``buckets`` per row: by default :data:`BUCKETS_PER_NODE` per node."""
        self.table = table = frozen(table)
        real = table.dtype.type
        rows, n = table.shape
        buckets = max(int(buckets or BUCKETS_PER_NODE * n), 1)
        with np.errstate(invalid="ignore"):
            monotone = ~np.isnan(table).any(axis=1) & (np.diff(table, axis=1) >= 0).all(axis=1)
            self.monotone = frozen(monotone, np.uint8)
            self.low = frozen(table[:, 0])
            span = table[:, -1] - table[:, 0]
            scale = np.ones(rows, dtype=table.dtype)
            with np.errstate(over="ignore", divide="ignore"):
                np.divide(real(buckets), span, out=scale, where=span > 0)
        self.scale = frozen(scale)
        self.top = real(buckets - 1)
        self.start = np.empty((rows, buckets + 1), dtype=np.int32)
        build_index(table, self.low, self.scale, self.top, self.start)
        self.start = frozen(self.start)

    def arrays(self) -> tuple:
        """(table, monotone, low, scale, top, start), as :func:`find_cell` takes them after ``r, x``."""
        return self.table, self.monotone, self.low, self.scale, self.top, self.start
