"""CSV rows of results, with every number in its shortest round-trip text, at the speed of a
compiled float printer.

Runs of neighbouring float columns of one type (float64 inputs, float32 results) are printed by
orjson's compiled shortest round-trip printer, row after row in one call: a float32 prints as the
fewest digits that read back as the same float32 (``10.056534``), a float64 as the fewest that read
back as the same float64. Non-finite values are written ``nan``, ``inf`` and ``-inf``. Other
columns (integers, text carried over from the input) go through pyarrow, text quoted where CSV
needs it. The pieces of a row are joined by pyarrow's compiled string join.

orjson and pyarrow come with the extra ``eostool[bulk]``. Without orjson, pyarrow prints every column;
without pyarrow, :func:`csv_rows` raises ImportError and the caller uses Python's csv module; the
numbers are the same either way, only some texts differ (``7.56255e+11`` where orjson writes
``756255000000.0``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

#: Each non-finite value (orjson would write null), the finite value printed in its place, and the
#: text of the same length written over that.
_NON_FINITE = ((np.nan, 0.0, b"nan"), (np.inf, 0.0, b"inf"), (-np.inf, -0.0, b"-inf"))
_COMMA, _NEWLINE = ord(","), ord("\n")


def csv_rows(columns: list[Any]) -> bytes:
    """The CSV text of rows made of ``columns`` (numpy arrays, or pyarrow text), each row ended
    by a newline. Without orjson, pyarrow prints every column (5x slower, the same numbers)."""
    from eostool.bulk.points import csv_bytes, csv_fragments, text_column

    try:
        import orjson  # noqa: F401
    except ImportError:
        return csv_bytes([text_column(column) for column in columns])
    pieces = _pieces(columns)
    return pieces[0].tobytes() if len(pieces) == 1 else csv_fragments(pieces)


def _pieces(columns: list[Any]) -> list[Any]:
    """The row fragments, each ending in its separator: a uint8 array of text for a run of float
    columns of one type (with its row offsets), a pyarrow string array for any other column."""
    from eostool.bulk.points import text_column, with_separator

    pieces: list[Any] = []
    start = 0
    while start < len(columns):
        end = start + 1
        kind = _float_kind(columns[start])
        if kind is None:
            last = end == len(columns)
            pieces.append(with_separator(text_column(columns[start]), "\n" if last else ","))
        else:
            while end < len(columns) and _same_kind(_float_kind(columns[end]), kind):
                end += 1
            pieces.append(FloatRows.of(columns[start:end], last=end == len(columns)))
        start = end
    return pieces


def _same_kind(a: np.dtype[Any] | None, b: np.dtype[Any]) -> bool:
    return a is not None and a == b  # (numpy takes None == float64 for true)


def _float_kind(column: Any) -> np.dtype[Any] | None:
    if isinstance(column, np.ndarray) and column.dtype.kind == "f" and column.dtype.itemsize in (4, 8):
        return column.dtype.newbyteorder("=")
    return None


class FloatRows:
    """The text of float columns of one type, row after row: ``text`` (uint8) holds the rows, each
    ending in ``,`` (or a newline, for the last piece of a row); row i is
    ``text[offsets[i]:offsets[i + 1]]``."""

    def __init__(self, text: NDArray[np.uint8], offsets: NDArray[np.int64]):
        self.text, self.offsets = text, offsets

    def __len__(self) -> int:
        return self.offsets.size - 1

    def tobytes(self) -> bytes:
        return self.text.tobytes()

    @classmethod
    def of(cls, columns: list[NDArray[np.floating[Any]]], last: bool) -> FloatRows:
        import orjson

        rows, width = len(columns[0]), len(columns)
        if not rows:
            return cls(np.empty(0, dtype=np.uint8), np.zeros(1, dtype=np.int64))
        grid = np.empty((rows, width), dtype=columns[0].dtype.newbyteorder("="))
        for j, column in enumerate(columns):
            grid[:, j] = column
        values = grid.ravel()
        special = ~np.isfinite(values)
        patches = []
        if special.any():  # orjson writes null: print a placeholder of the same length, then patch it
            for value, placeholder, text in _NON_FINITE:
                where = np.flatnonzero(np.isnan(values) if np.isnan(value) else values == value)
                patches.append((where, text))
                values[where] = placeholder
        printed = orjson.dumps(values, option=orjson.OPT_SERIALIZE_NUMPY)
        text = np.frombuffer(printed, dtype=np.uint8)[1:].copy()  # "[a,b,...]" -> "a,b,...]"
        ends = np.flatnonzero(text == _COMMA)  # the end of every value but the last
        ends = np.append(ends, text.size - 1)
        for where, patch in patches:
            starts = np.where(where > 0, ends[where - 1] + 1, 0)
            for k, byte in enumerate(patch):
                text[starts + k] = byte
        row_ends = ends[width - 1 :: width]
        if last:
            text[row_ends] = _NEWLINE
        else:
            text[-1] = _COMMA
        offsets = np.empty(rows + 1, dtype=np.int64)
        offsets[0] = 0
        offsets[1:] = row_ends + 1
        return cls(text, offsets)
