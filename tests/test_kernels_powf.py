"""The compiled float32 x^y (:mod:`eostool.eos.kernels.powf`) gives the C library's ``powf`` bits:
it answers where no float32 rounding boundary lies within powf's documented error and its own, and
leaves the rest (NaN) to powf, which the ideal-gas entropy kernel then calls."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("numba", reason="the fast extra (numba) is not installed: no compiled kernels to test")

import numba

from eostool.eos.kernels import powf

F4 = np.float32
#: the exponents 1 - gamma of SWIFT's usual ideal gases (5/3, 7/5, 4/3) and of two others
EXPONENTS = [F4(1) - F4(g) for g in (5.0 / 3.0, 1.4, 4.0 / 3.0, 1.1, 2.5)]


@numba.njit(error_model="numpy")
def _ours(x, y, out):
    for k in range(x.size):
        out[k] = powf.power32(x[k], y)


@numba.njit(error_model="numpy")
def _libm(x, y, out):
    for k in range(x.size):
        out[k] = math.pow(x[k], y)  # float32 arguments: the C library's powf


def _both(x, y):
    ours, ref = np.empty_like(x), np.empty_like(x)
    _ours(x, y, ours)
    _libm(x, y, ref)
    return ours, ref


def _random_float32(n, seed):
    """n random bit patterns (every sign, exponent and mantissa, NaNs and infinities too) and the
    edges: zeros, the subnormal and normal limits, one, the largest float32."""
    bits = np.random.default_rng(seed).integers(0, 1 << 32, n, dtype=np.uint64).astype(np.uint32)
    edges = [0.0, -0.0, 1e-45, 1.1754942e-38, 1.17549435e-38, 0.5, 1.0, 2.0, 3.4028235e38, np.inf, np.nan]
    return np.concatenate([bits.view(F4), np.array(edges, dtype=F4)])


@pytest.mark.parametrize("y", EXPONENTS, ids=lambda y: f"y={y:.4f}")
def test_answers_are_powfs_bits_and_the_rest_is_left_to_powf(y):
    x = _random_float32(400_000, seed=int(-y * 1000))
    with np.errstate(all="ignore"):
        ours, ref = _both(x, y)
    sure = ~np.isnan(ours)
    np.testing.assert_array_equal(ours[sure].view(np.uint32), ref[sure].view(np.uint32))
    positive_normal = (x >= F4(2.0**-126)) & (x < np.inf)
    assert not sure[~positive_normal].any(), "outside the positive normal floats powf itself answers"


def test_almost_every_ideal_gas_density_is_answered_without_powf():
    rho = np.exp(np.random.default_rng(3).uniform(np.log(1e-3), np.log(1e4), 200_000)).astype(F4)
    ours, ref = _both(rho, EXPONENTS[0])
    left = np.isnan(ours).mean()
    assert 0 < left < 0.05, f"{left:.2%} left to powf"
    assert (ours[~np.isnan(ours)] == ref[~np.isnan(ours)]).all()


@pytest.mark.skipif(np.finfo(np.longdouble).nmant < 63, reason="needs an 80-bit long double for x^y")
def test_points_beside_a_rounding_boundary_are_left_to_powf():
    """Where the exact x^y (in 80-bit long double) lies within powf's own error bound of a float32
    rounding boundary, powf's result may round either way: power32 must not answer there."""
    y = EXPONENTS[0]
    x = np.exp(np.random.default_rng(5).uniform(np.log(1e-6), np.log(1e6), 2_000_000)).astype(F4)
    exact = np.power(x.astype(np.longdouble), np.longdouble(y))
    mantissa, _ = np.frexp(exact)  # exact = mantissa 2^e, mantissa in [0.5, 1)
    scaled = mantissa * np.longdouble(2.0**24)  # float32 neighbours are the integers here
    from_boundary = np.abs(scaled - np.floor(scaled) - np.longdouble(0.5)) / scaled  # relative
    t = np.abs(y * np.log(x.astype(np.float64)))
    near = from_boundary.astype(np.float64) < 0.5 * (t * powf.RELERR_LOG + 1.69 * 2.0**-34)
    assert near.sum() > 1000  # the test sees such points
    ours, _ = _both(x, y)
    assert np.isnan(ours[near]).all()
