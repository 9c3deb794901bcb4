"""Exhaustive check of :mod:`eostool.eos.kernels.exact32` (needs numba; ~4 min on one core): log32
and exp32 on every float32 bit pattern against numpy's float64 log and exp rounded to float32 (the
numpy path's :func:`eostool.eos.bracket.log` and ``exp``); NaN results must be NaN, others equal bit
for bit.
Prints the number of float32 inputs whose results differ (and the first few). Not run by ``make
bench``: ``python benchmarks/check_exact32.py``."""

from __future__ import annotations

import sys

import numba
import numpy as np

from eostool.eos.kernels.exact32 import exp32, log32

CHUNK = 1 << 24


@numba.njit(nogil=True, error_model="numpy")
def _logs(x, out):
    for k in range(x.size):
        out[k] = log32(x[k])


@numba.njit(nogil=True, error_model="numpy")
def _exps(x, out):
    for k in range(x.size):
        out[k] = exp32(x[k])


def _check(name, kernel, reference, first, last):
    """Every float32 whose bits run from ``first`` to ``last`` (inclusive)."""
    bad = []
    count = 0
    for start in range(first, last + 1, CHUNK):
        x = np.arange(start, min(start + CHUNK, last + 1), dtype=np.int64).astype(np.uint32).view(np.float32)
        ours = np.empty_like(x)
        kernel(x, ours)
        with np.errstate(all="ignore"):
            ref = reference(x.astype(np.float64)).astype(np.float32)
        differ = ours.view(np.uint32) != ref.view(np.uint32)
        differ &= ~(np.isnan(ours) & np.isnan(ref))
        count += int(differ.sum())
        bad.extend(x[differ][: 5 - len(bad)].tolist() if len(bad) < 5 else [])
    print(f"{name}: {count} of {abs(last - first) + 1} float32 inputs differ; first: {bad}", flush=True)
    return count


def main() -> int:
    """Every float32 bit pattern for both (NaNs, infinities, zeros, subnormals, negatives included)."""
    differ = _check("log32 x >= +0 (and +inf, NaNs)", _logs, np.log, 0, 0x7FFFFFFF)
    differ += _check("log32 x <= -0 (and -inf, NaNs)", _logs, np.log, 0x80000000, 0xFFFFFFFF)
    differ += _check("exp32 y >= +0 (and +inf, NaNs)", _exps, np.exp, 0, 0x7FFFFFFF)
    differ += _check("exp32 y <= -0 (and -inf, NaNs)", _exps, np.exp, 0x80000000, 0xFFFFFFFF)
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
