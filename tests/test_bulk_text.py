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


# --- csv_rows: orjson's printer for runs of float columns --------------------------------------
def _random_floats(dtype, count, seed):
    """Floats of every magnitude: random bit patterns, non-finite ones dropped."""
    bits = np.random.default_rng(seed).integers(
        0, 2 ** (8 * np.dtype(dtype).itemsize), count, dtype=np.uint64
    )
    values = bits.astype(np.uint32 if dtype == np.float32 else np.uint64).view(dtype)
    return values[np.isfinite(values)]


def _cells(text):
    return [line.split(",") for line in text.decode().splitlines()]


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_csv_rows_print_each_float_as_numpys_shortest_round_trip_decimal(dtype):
    from decimal import Decimal

    from eostool.bulk.csv_text import csv_rows

    values = _random_floats(dtype, 20_000, seed=11)
    values = values[: values.size // 2 * 2]
    rows = _cells(csv_rows([values[0::2], values[1::2]]))
    printed = [cell for row in rows for cell in row]
    assert len(rows) == values.size // 2
    for cell, value in zip(printed, values, strict=True):
        assert dtype(cell) == value
        # the same decimal number as numpy's shortest unique repr (Dragon4), so no digit too many
        assert Decimal(cell) == Decimal(np.format_float_scientific(value, unique=True))


def test_csv_rows_write_non_finite_values_and_signed_zeros_in_any_column():
    from eostool.bulk.csv_text import csv_rows

    special = [np.nan, np.inf, -np.inf, -0.0, 0.0, 1.5]
    first = np.array(special)
    middle = np.array(special[::-1], dtype=np.float32)
    last = np.array(special[2:] + special[:2], dtype=np.float32)
    rows = _cells(csv_rows([first, middle, last]))
    assert [row[0] for row in rows] == ["nan", "inf", "-inf", "-0.0", "0.0", "1.5"]
    assert [row[1] for row in rows] == ["1.5", "0.0", "-0.0", "-inf", "inf", "nan"]
    assert [row[2] for row in rows] == ["-inf", "-0.0", "0.0", "1.5", "nan", "inf"]


def test_csv_rows_mix_floats_integers_and_quoted_text_as_the_arrow_writer_does():
    from eostool.bulk.csv_text import csv_rows

    rho = np.array([1000.0, 2.5e-7, 3e20])
    P = np.array([10.056534, 1e-45, 3.4028235e38], dtype=np.float32)
    ids = np.array([401, 402, 0])
    label = np.array(["a", 'b,"c"', "d\ne"], dtype=object)
    text = csv_rows([label, rho, P, ids, rho.astype(">f8"), P])
    assert text == (
        b"a,1000.0,10.056534,401,1000.0,10.056534\n"
        b'"b,""c""",2.5e-7,1e-45,402,2.5e-7,1e-45\n'
        b'"d\ne",3e+20,3.4028235e+38,0,3e+20,3.4028235e+38\n'
    )
    # the numbers read back as the old writer's, column by column
    arrow = csv_bytes([text_column(c) for c in (rho, P, ids)])
    assert [list(map(float, r)) for r in _cells(csv_rows([rho, P, ids]))] == [
        list(map(float, r)) for r in _cells(arrow)
    ]


def test_csv_rows_of_no_rows_is_empty():
    from eostool.bulk.csv_text import csv_rows

    assert csv_rows([np.empty(0), np.empty(0, dtype=np.float32)]) == b""
    assert csv_rows([np.empty(0)]) == b""


def test_without_orjson_pyarrow_prints_the_same_numbers(monkeypatch):
    from eostool.bulk.csv_text import csv_rows

    rng = np.random.default_rng(5)
    columns = [10 ** rng.uniform(-10, 20, 300), (10 ** rng.uniform(-10, 20, 300)).astype(np.float32)]
    columns[1][::7] = np.nan
    fast = _cells(csv_rows(columns))
    monkeypatch.setitem(__import__("sys").modules, "orjson", None)  # import orjson now raises ImportError
    slow = _cells(csv_rows(columns))
    assert len(slow) == len(fast) == 300
    for a, b in zip(fast, slow, strict=True):
        assert np.array_equal(np.array(a, dtype=float), np.array(b, dtype=float), equal_nan=True)
