"""Exhaustive check of :mod:`eostool.eos.kernels.powf` (needs numba; about a minute per exponent on
one core): x^y on every float32 bit pattern x, for the exponents y = 1 - gamma of the ideal gases
people run (gamma 5/3, 7/5, 4/3, 1.1, 2), against the C library's ``powf`` (numba's float32
``math.pow``); NaN results must be NaN, the others equal bit for bit. Counts too how many points
:func:`~eostool.eos.kernels.powf.power32` leaves to ``powf``. Not run by ``make bench``:
``python benchmarks/check_powf.py``."""

from __future__ import annotations

import math
import sys

import numba
import numpy as np

from eostool.eos.kernels.powf import power32

CHUNK = 1 << 24
GAMMAS = (5.0 / 3.0, 1.4, 4.0 / 3.0, 1.1, 2.0)


@numba.njit(nogil=True, error_model="numpy")
def _ours(x, y, out):
    for k in range(x.size):
        out[k] = power32(x[k], y)


@numba.njit(nogil=True, error_model="numpy")
def _libm(x, y, out):
    for k in range(x.size):
        out[k] = math.pow(x[k], y)


def _check(y: np.float32) -> int:
    """Every float32 bit pattern as x; the number of results that differ from powf's."""
    bad: list[float] = []
    count = left = 0
    for start in range(0, 1 << 32, CHUNK):
        x = np.arange(start, start + CHUNK, dtype=np.int64).astype(np.uint32).view(np.float32)
        ours, ref = np.empty_like(x), np.empty_like(x)
        _ours(x, y, ours)
        _libm(x, y, ref)
        unsure = np.isnan(ours)
        left += int((unsure & (x >= np.float32(2.0**-126)) & (x < np.inf)).sum())
        ours[unsure] = ref[unsure]  # as the kernels do
        differ = (ours.view(np.uint32) != ref.view(np.uint32)) & ~(np.isnan(ours) & np.isnan(ref))
        count += int(differ.sum())
        bad.extend(x[differ][: 5 - len(bad)].tolist() if len(bad) < 5 else [])
    normal = 0x7F800000 - 0x00800000  # positive normal float32 values
    print(f"y = {y!r}: {count} of 2^32 float32 x differ; powf called for {left / normal:.2%} of the")
    print(f"    positive normal x (and for every other x); first that differ: {bad}", flush=True)
    return count


def main() -> int:
    differ = 0
    for gamma in GAMMAS:
        differ += _check(np.float32(1.0) - np.float32(gamma))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
