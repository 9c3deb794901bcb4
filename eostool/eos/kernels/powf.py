"""x^y of float32 values with the bits of the C library's ``powf``, at a fraction of its cost.

SWIFT's ideal-gas entropic function calls ``powf`` once per particle (``ideal_gas.h``,
``idg_entropy_from_internal_energy``), and that call is nearly all of its time. glibc's ``powf``
(since 2.28; ``sysdeps/ieee754/flt-32/e_powf.c``) computes 2^(y log2 x) in float64 and rounds it
once to float32. Its comments bound that float64 result's relative error by
ln 2 |y log2 x| relerr_log2 + relerr_exp2 = |y ln x| 1.83 2^-33 + 1.69 2^-34.

:func:`power32` computes x^y in float64 as exp(y ln x) with polynomials that vectorise (no table,
no call; relative error below 2^-40 (1 + |y|)), and rounds it to float32. Where no float32 rounding boundary
lies within both errors of its float64 result, libm's rounding and this one give the same float32,
whatever either's exact error. Where one may (about 2 % of densities between 1e-3 and 1e4 kg/m^3
with gamma = 5/3, more for very large |ln x|), and for every x outside the positive normal
float32 range, it says so, and the caller asks ``powf`` itself: the answer is the C library's bit
for bit at every point (tests/test_kernels_powf.py; ``benchmarks/check_powf.py`` runs every
positive float32). On a C library whose ``powf`` errs by more than glibc's bound (none that we
know), the agreement would hold only where both round correctly.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

from eostool.eos.kernels.exact32 import MANTISSA, ONE_BITS, ROUND_BITS, ROUND_BITS_OFFSET, SQRT2, TWO_52
from eostool.eos.kernels.exact32 import _bits as _bits_of
from eostool.eos.kernels.exact32 import _from_bits as _float_of

LN2 = math.log(2.0)
INV_LN2 = 1.0 / LN2
TWO_52_BITS = 0x433 << 52
#: glibc's bounds on its float64 result (relerr_log2, relerr_exp2)
RELERR_LOG = 1.83 * 2.0**-33
RELERR_EXP = 1.69 * 2.0**-34
#: ours, relative, as OWN + OWN_PER_Y |y|: the series below stop 2.2e-13 short of e^r and 4.4e-13
#: (absolute) short of ln m, which y multiplies; each operation adds about 1e-16
OWN, OWN_PER_Y = 2.0**-40, 2.0**-40
#: the float32 rounding of a float64 v looks at the low 29 of v's 52 mantissa bits; the boundary
#: lies at 2^28 of them, and |v| is below 2^53 of v's float64 ulps
LOW_BITS = (1 << 29) - 1
HALF = float(1 << 28)
ULPS = 2.0**53
#: biased float64 exponents of the positive normal float32 values (2^-126 .. 2^128)
EXPONENT_MIN, EXPONENT_MAX = 1023 - 126, 1023 + 127
#: |y ln x| below which x^y is a normal float32 (e^-83 and e^83 are 2^-119.7 and 2^119.7)
T_MAX = 83.0
LN_SQRT2 = math.log(SQRT2)  # of the float64 sqrt 2, to within an ulp


@intrinsic
def _muladd(typingctx, a, b, c):
    """a b + c, fused where the CPU has FMA (llvm.fmuladd): either way within the error above."""

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fmuladd", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return types.float64(types.float64, types.float64, types.float64), codegen


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def y_ln(x, y):
    """y ln x in float64 for float32 x and y (error below 4.4e-13 |y| + 1e-16 |t|), NaN unless x is a
    positive normal float32 and |y ln x| < 83 (a normal float32 x^y). Selects only: it vectorises."""
    d = np.float64(x)
    bits = _bits_of(d)
    biased = bits >> 52
    e = _float_of(biased | TWO_52_BITS) - (TWO_52 + 1023.0)  # no int64 -> float64 (AVX2 has none)
    m = _float_of((bits & MANTISSA) | ONE_BITS)  # in [1, 2)
    # ln m = ln sqrt2 + 2 atanh(s), s = (m - sqrt2) / (m + sqrt2) in +-0.1716 (m - sqrt2 is exact),
    # 2 atanh(s) = 2 s (1 + w/3 + w^2/5 + ... + w^6/13), w = s^2, by Estrin's scheme
    s = (m - SQRT2) / (m + SQRT2)
    w = s * s
    w2 = w * w
    a = _muladd(w, 1.0 / 3.0, 1.0)
    b = _muladd(w, 1.0 / 7.0, 1.0 / 5.0)
    c = _muladd(w2, 1.0 / 13.0, _muladd(w, 1.0 / 11.0, 1.0 / 9.0))
    series = _muladd(w2, b, a) + (w2 * w2) * c
    t = np.float64(y) * _muladd(e, LN2, _muladd(s + s, series, LN_SQRT2))
    t = t if biased >= EXPONENT_MIN else np.nan
    t = t if biased <= EXPONENT_MAX else np.nan
    return t if abs(t) < T_MAX else np.nan


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def exp_rounded(t, y):
    """e^t rounded to float32 where that is surely ``powf``'s x^y (t = :func:`y_ln` of x and y),
    else NaN."""
    # e^t = 2^k e^r, |r| <= ln2 / 2; k from the low bits of t / ln 2 + 1.5 2^52
    shifted = _muladd(t, INV_LN2, ROUND_BITS_OFFSET)
    k = shifted - ROUND_BITS_OFFSET
    r = _muladd(k, -LN2, t)
    r2 = r * r
    r4 = r2 * r2
    q03 = _muladd(r2, _muladd(r, 1.0 / 6.0, 0.5), r + 1.0)
    q47 = _muladd(r2, _muladd(r, 1.0 / 5040.0, 1.0 / 720.0), _muladd(r, 1.0 / 120.0, 1.0 / 24.0))
    q8a = _muladd(r2, 1.0 / 3628800.0, _muladd(r, 1.0 / 362880.0, 1.0 / 40320.0))
    e_r = _muladd(r4, _muladd(r4, q8a, q47), q03)  # 1 + r + ... + r^10 / 10!
    v = e_r * _float_of((_bits_of(shifted) - ROUND_BITS + 1023) << 52)
    # v's distance from the float32 rounding boundary, in v's float64 ulps, against both errors
    low = _float_of((_bits_of(v) & LOW_BITS) | TWO_52_BITS) - (TWO_52 + HALF)
    slack = _muladd(abs(np.float64(y)), OWN_PER_Y * ULPS, (RELERR_EXP + OWN) * ULPS)  # loop-invariant
    v = v if abs(low) > _muladd(abs(t), RELERR_LOG * ULPS, slack) else np.nan
    return np.float32(v)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def power32(x, y):
    """x^y for float32 x and y as the C library's ``powf``, or NaN where that is not sure: then
    call ``powf``. (A loop of it vectorises; a loop of :func:`y_ln` then one of
    :func:`exp_rounded`, over a block in cache, runs faster still.)"""
    return exp_rounded(y_ln(x, y), y)
