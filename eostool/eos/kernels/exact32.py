"""ln and exp of float32 values for the compiled float32 kernels: the float64 function rounded to
float32, as :func:`eostool.eos.bracket.log` and :func:`~eostool.eos.bracket.exp` compute them, but
inline and without a call into libm (several times faster than ``math.log`` of a float64).

Both work in float64 on the exact float64 value of a float32: ``log32`` splits x into 2^e m with m
in [sqrt(1/2), sqrt(2)) and sums e ln 2 (in two parts) and 2 atanh((m - 1) / (m + 1)) (its series
to s^21, truncation below 1e-18); ``exp32`` splits y into k ln 2 + r with |r| <= ln 2 / 2 and
scales the Taylor series of e^r (to r^13, truncation below 5e-18) by 2^k; both polynomials by
Estrin's scheme, with selects rather than branches, so that loops of them vectorise. Their float64 results are
within a few float64 ulps of the exact value, so their float32 roundings are those of the
correctly rounded functions except where the exact value lies within ~1e-16 (relative) of a float32
rounding boundary: tested against numpy's float64 functions rounded on every positive float32 (log)
and every float32 in exp's range (see ``benchmarks/check_exact32.py``).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic, overload

LN2_HI = 6.93147180369123816490e-01  # ln 2 in 32 bits: k * LN2_HI is exact for |k| < 2^20 (fdlibm)
LN2_LO = 1.90821492927058770002e-10
INV_LN2 = 1.44269504088896338700e00
SQRT2 = 1.4142135623730951
MANTISSA = (1 << 52) - 1
ONE_BITS = 1023 << 52
TWO_52 = 4503599627370496.0  # 2^52, whose bits are 0x433 << 52
TWO_52_BITS = 0x433 << 52
ROUND_BITS_OFFSET = 6755399441055744.0  # 1.5 2^52: k + it has k in its low mantissa bits
ROUND_BITS = 0x4338000000000000  # its bits


@intrinsic
def _bits(typingctx, x):
    """The IEEE bits of a float64, as an int64."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _from_bits(typingctx, bits):
    """The float64 of IEEE bits given as an int64."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def log32(x):
    """ln x of a float32 x, as the float64 log rounded to float32 (NaN for x < 0, -inf for 0)."""
    d = np.float64(x)
    bits = _bits(d)
    # the biased exponent as a float64, by integer operations and one subtraction (AVX2 has no
    # int64 -> float64 conversion, which would keep the loop from vectorising)
    biased = _from_bits((bits >> 52) | TWO_52_BITS) - TWO_52
    m = _from_bits((bits & MANTISSA) | ONE_BITS)  # in [1, 2)
    big = m > SQRT2  # (selects, not branches: no mispredictions on random mantissas)
    m = m * (0.5 if big else 1.0)
    k = biased - (1022.0 if big else 1023.0)
    s = (m - 1.0) / (m + 1.0)
    z = s * s
    z2 = z * z
    z4 = z2 * z2
    # 1/3 + z/5 + ... + z^9/21, by Estrin's scheme (a short chain of dependent operations)
    p01 = 1.0 / 3.0 + z * (1.0 / 5.0)
    p23 = 1.0 / 7.0 + z * (1.0 / 9.0)
    p45 = 1.0 / 11.0 + z * (1.0 / 13.0)
    p67 = 1.0 / 15.0 + z * (1.0 / 17.0)
    p89 = 1.0 / 19.0 + z * (1.0 / 21.0)
    p = (p01 + z2 * p23) + z4 * ((p45 + z2 * p67) + z4 * p89)
    result = k * LN2_HI + (k * LN2_LO + (2.0 * s + 2.0 * s * (z * p)))
    if not d > 0.0 or d == np.inf:  # NaN, x <= 0, inf: as log
        if d == 0.0:
            result = -np.inf
        elif d == np.inf:
            result = np.inf
        else:
            result = np.nan
    return np.float32(result)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def exp32(y):
    """e^y of a float32 y, as the float64 exp rounded to float32 (inf above its range, 0 below)."""
    d = np.float64(y)
    c = min(max(d, -120.0), 100.0)  # beyond: 0 or inf once rounded to float32; NaN stays NaN
    fk = math.floor(c * INV_LN2 + 0.5)
    fk = np.float64(fk)
    r = (c - fk * LN2_HI) - fk * LN2_LO
    # 2^k from the bits of k + 1.5 2^52, whose low bits hold k (no float64 -> int64 conversion)
    scale = _from_bits((_bits(fk + ROUND_BITS_OFFSET) - ROUND_BITS + 1023) << 52)
    r2 = r * r
    r4 = r2 * r2
    r8 = r4 * r4
    # 1 + r + r^2/2 + ... + r^13/13!, by Estrin's scheme
    q0 = 1.0 + r
    q1 = 0.5 + r * (1.0 / 6.0)
    q2 = 1.0 / 24.0 + r * (1.0 / 120.0)
    q3 = 1.0 / 720.0 + r * (1.0 / 5040.0)
    q4 = 1.0 / 40320.0 + r * (1.0 / 362880.0)
    q5 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0)
    q6 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0)
    p = (q0 + r2 * q1) + r4 * (q2 + r2 * q3) + r8 * ((q4 + r2 * q5) + r4 * q6)
    result = p * scale
    if d != d:
        result = d
    return np.float32(result)


def log(x):
    """ln x in x's precision: :func:`log32` for float32, ``math.log`` for float64."""
    raise NotImplementedError


def exp(x):
    """e^x in x's precision: :func:`exp32` for float32, ``math.exp`` for float64."""
    raise NotImplementedError


@overload(log)
def _log_overload(x):
    if x == types.float32:
        return lambda x: log32(x)
    return lambda x: math.log(x)


@overload(exp)
def _exp_overload(x):
    if x == types.float32:
        return lambda x: exp32(x)
    return lambda x: math.exp(x)
