"""The text of CSV columns: numbers in their shortest round-trip form from any numpy layout."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pyarrow")

from eostool.bulk.points import csv_bytes, numpy_of, text_column


def test_float32_and_float64_print_their_own_shortest_round_trip_text():
    rng = np.random.default_rng(3)
    for dtype in (np.float32, np.float64):
        values = (10 ** rng.uniform(-40, 38, 2000)).astype(dtype)
        cells = text_column(values).to_pylist()
        assert all(dtype(c) == v for c, v in zip(cells, values, strict=True))
        # numpy's repr is the shortest round trip: the same digits
        assert [len(c.split("e")[0].replace(".", "").strip("0")) for c in cells] == [
            len(np.format_float_scientific(v, unique=True).split("e")[0].replace(".", "").strip("0"))
            for v in values
        ]


def test_strided_byte_swapped_and_boolean_columns():
    assert text_column(np.arange(10)[::3]).to_pylist() == ["0", "3", "6", "9"]
    assert text_column(np.array([1, -2], dtype=">i4")).to_pylist() == ["1", "-2"]
    assert text_column(np.array([3.5, 0.1], dtype=">f8")).to_pylist() == ["3.5", "0.1"]
    assert text_column(np.array([True, False])).to_pylist() == ["true", "false"]


def test_rows_are_joined_with_commas_and_text_quoted_where_needed():
    rows = csv_bytes([text_column(np.array([1.0, 2.5])), text_column(np.array(["a", 'b,"c"'], dtype=object))])
    assert rows == b'1,a\n2.5,"b,""c"""\n'


def test_numpy_of_views_an_arrow_slice_at_its_offset():
    import pyarrow as pa

    array = pa.Array.from_buffers(pa.float64(), 5, [None, pa.py_buffer(np.arange(5.0))])
    assert numpy_of(array.slice(2, 2)).tolist() == [2.0, 3.0]
