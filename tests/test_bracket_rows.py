"""The row search of eostool.eos.bracket on tables some of whose rows are not non-decreasing: those
rows are bisected as SWIFT does, the others searched with the buckets, and every cell is the one of
SWIFT's step-by-step bisection (swift_find), checked point by point."""

from __future__ import annotations

import numpy as np
import pytest

from eostool.eos.bracket import RowSearch, clamp_cell, swift_find


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_rows_that_fall_are_bisected_and_the_others_bucketed_alike(dtype):
    rng = np.random.default_rng(11)
    table = np.cumsum(rng.exponential(1.0, (40, 30)), axis=1)
    table[:, 5:8] = table[:, 5:6]  # runs of equal values, as SWIFT's monotonic fix makes
    falling = [3, 17, 18, 39]
    table[falling, 10] -= 5.0  # these rows fall somewhere: SWIFT's bisection ends wherever it ends
    table[22, 4] = np.nan  # and one is not finite
    table = table.astype(dtype)
    search = RowSearch(table)
    assert search.fast
    assert sorted(search.slow_rows.tolist()) == sorted([*falling, 22])
    rows = rng.integers(0, 40, 20000)
    x = rng.uniform(-2.0, 40.0, 20000).astype(dtype)
    x[::97] = table[rows[::97], rng.integers(0, 30, x[::97].size)]  # on the nodes themselves
    cell, low, high = search.cells(rows, x)
    want = clamp_cell(swift_find(table.ravel(), rows * 30, 1, 30, x), 30)
    np.testing.assert_array_equal(cell, want)
    np.testing.assert_array_equal(low, table[rows, want])
    np.testing.assert_array_equal(high, table[rows, want + 1])
    # kept and given back: the same cells; a reader that knows no slow rows sees a slow search
    state = search.state()
    assert not state["fast"]
    again = RowSearch(table, state=state)
    assert again.restored
    np.testing.assert_array_equal(again.cells(rows, x)[0], want)
