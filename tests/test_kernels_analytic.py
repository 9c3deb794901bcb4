"""The compiled Tillotson and ideal-gas kernels (the ``fast`` extra) give the numpy path's numbers,
bit for bit, over each model's range and at its edges, in both precisions, on any number of threads;
and SWIFT's float32 ideal gas is what its C computes."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from eostool.eos import compiled, parallel
from eostool.eos.ideal_gas import IdealGas
from eostool.eos.tillotson import PARAMS, Tillotson, TillotsonParams

pytest.importorskip("numba", reason="the fast extra (numba) is not installed: no compiled kernels to test")

N = 100_000
#: numpy's float64 exp is the C library's here (on AVX-512 machines numpy has its own, which can
#: differ in the last bit): then the float64 kernels, which call the C library's, give its bits
_X = np.linspace(-50.0, 1.0, 20001)
NUMPY_EXP_IS_LIBM = bool((np.exp(_X) == np.array([math.exp(x) for x in _X])).all())
_Y = np.exp(_X / 3.0)
NUMPY_POW_IS_LIBM = bool((np.power(_Y, -2.0 / 3.0) == np.array([math.pow(y, -2.0 / 3.0) for y in _Y])).all())
# custom parameters beyond SWIFT's five: a cut with eta_min != eta_zero, a negative P_min, a wide
# hybrid band, B < 0 (P_c can fall with eta)
CUSTOM = TillotsonParams(
    3000.0, 0.4, 1.2, 5e10, -2e10, 1e7, 1e6, 5e6, 7.0, 3.0, 0.95, 0.8, -1e8, 800.0, name="custom"
)
MATERIALS = [*PARAMS.values(), CUSTOM]


def _bits_equal(a, b):
    """Bit for bit, every NaN counted equal to every NaN."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    assert a.shape == b.shape
    nan = np.isnan(a)
    np.testing.assert_array_equal(nan, np.isnan(b))
    differ = np.flatnonzero(a.view(np.uint64)[~nan] != b.view(np.uint64)[~nan])
    assert differ.size == 0, f"{differ.size} differ, e.g. {a[~nan][differ[:3]]} vs {b[~nan][differ[:3]]}"


def _ulps(a, b):
    """Distance in float32 units in the last place (0 where both are NaN)."""
    a, b = (np.asarray(x, dtype=np.float32).view(np.int32).astype(np.int64) for x in (a, b))
    ulps = np.abs(a - b)
    ulps[np.isnan(a.astype(np.int32).view(np.float32)) & np.isnan(b.astype(np.int32).view(np.float32))] = 0
    return ulps


def _both(monkeypatch, call):
    monkeypatch.setenv(compiled.KERNELS_ENV, "numpy")
    expected = call()
    monkeypatch.setenv(compiled.KERNELS_ENV, "compiled")
    return expected, call()


def _tillotson_states(p: TillotsonParams, seed: int):
    """1e5 random states over the model's range (rho 1..1e5 kg/m^3, u 1e-3..1e12 J/kg, log-uniform)
    and the edges: each region's boundaries in rho (eta = 1, eta_zero, eta_min and their float32
    neighbours) and u (u_iv, u_cv), u <= 0, NaN and inf."""
    rng = np.random.default_rng(seed)
    rho = np.exp(rng.uniform(np.log(1.0), np.log(1e5), N))
    u = np.exp(rng.uniform(np.log(1e-3), np.log(1e12), N))
    f4 = np.float32
    etas = [1.0, p.eta_zero, p.eta_min, 0.5, 2.0]
    rho_edges = [float(f4(p.rho_0) * f4(e)) for e in etas]
    rho_edges += [float(np.nextafter(f4(r), f4(np.inf))) for r in rho_edges]
    rho_edges += [float(np.nextafter(f4(r), f4(0))) for r in rho_edges]
    rho_edges += [0.0, -1.0, 1e-30, 99.99, 100.0, 1e5, 100007.0, 2e5, np.nan, np.inf, -np.inf]
    u_edges = [p.u_iv, p.u_cv, 0.5 * (p.u_iv + p.u_cv), 0.0, -0.0, -1e6, 1e-9, np.nan, np.inf, -np.inf]
    u_edges += [float(np.nextafter(f4(v), f4(np.inf))) for v in (p.u_iv, p.u_cv)]
    grid_rho, grid_u = np.meshgrid(rho_edges, u_edges)
    return np.concatenate([rho, grid_rho.ravel()]), np.concatenate([u, grid_u.ravel()])


@pytest.mark.parametrize("params", MATERIALS, ids=lambda p: p.name)
@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_tillotson_kernels_give_the_numpy_bits(monkeypatch, params, precision):
    eos = Tillotson(params, precision=precision)
    rho, u = _tillotson_states(params, seed=len(params.name))
    with np.errstate(all="ignore"):
        for method in ("pressure", "sound_speed", "temperature"):
            expected, got = _both(monkeypatch, lambda m=method: getattr(eos, m)(rho, u))
            assert got.dtype == np.float64
            if method == "temperature" or (precision == "float64" and NUMPY_EXP_IS_LIBM):
                _bits_equal(got, expected)
                continue
            if precision == "float64":  # numpy's own SIMD exp (AVX-512): the last float64 bit may differ
                np.testing.assert_allclose(got, expected, rtol=1e-14, atol=0)
                continue
            # float32 P and c: the kernels call the C library's expf, as SWIFT's C does, where numpy
            # rounds the float64 exp; the two differ in the last bit at a few points in 1e5
            ulps = _ulps(got, expected)
            assert ulps.max() <= 1
            assert np.mean(ulps != 0) < 1e-4


@pytest.mark.skipif(sys.platform != "linux", reason="the values are glibc's expf, which SWIFT's C calls")
def test_where_float32_kernels_change_a_last_bit_they_give_swifts_c_value(monkeypatch):
    """Til_soundspeed_from_internal_energy of granite, SWIFT v2026.04's C (gcc -O3, glibc) at two
    float32 states where glibc's expf is not the correctly rounded exp: 7203.98242 and 12259.7529 m/s
    (numpy's rounded float64 exp gives 7203.98193 and 12259.7520)."""
    granite = Tillotson(PARAMS["Til_granite"], precision="float32")
    rho = np.array([2625.13427734375, 2014.5010986328125], dtype=np.float32)
    u = np.array([16722476.0, 136730640.0], dtype=np.float32)
    monkeypatch.setenv(compiled.KERNELS_ENV, "compiled")
    c = granite.sound_speed(rho, u).astype(np.float32)
    np.testing.assert_array_equal(c, np.array([7203.98242, 12259.7529], dtype=np.float32))


def test_the_tillotson_states_reach_every_region():
    """The random states above cover compressed, expanded, hybrid and floored points of iron."""
    p = PARAMS["Til_iron"]
    rho, u = _tillotson_states(p, 1)
    eta = rho / p.rho_0
    assert np.sum((eta > 1) & (u > 0)) > 1000  # compressed
    assert np.sum((eta < 1) & (u > p.u_cv)) > 1000  # expanded
    assert np.sum((eta <= 1) & (u >= p.u_iv) & (u <= p.u_cv)) > 1000  # hybrid
    P = Tillotson(p).pressure(rho[:N], u[:N])
    assert np.sum(P == p.P_min) > 1000  # the floor


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_tillotson_float32_inputs_are_read_as_float64_ones(monkeypatch, precision):
    """float32 arrays go to the kernels without a float64 copy and give the float64 inputs' results."""
    eos = Tillotson(PARAMS["Til_granite"], precision=precision)
    rho, u = (a.astype(np.float32) for a in _tillotson_states(eos.params, 3))
    monkeypatch.setenv(compiled.KERNELS_ENV, "compiled")
    with np.errstate(all="ignore"):
        for method in ("pressure", "sound_speed", "temperature"):
            func = getattr(eos, method)
            _bits_equal(func(rho, u), func(rho.astype(np.float64), u.astype(np.float64)))


def test_scalars_broadcasts_and_other_types_through_the_compiled_switch(monkeypatch):
    iron = Tillotson(PARAMS["Til_iron"])
    expected, got = _both(monkeypatch, lambda: iron.pressure(7800.0, 1e6))
    assert isinstance(got, float)
    assert got == expected
    rho = np.linspace(5000.0, 12000.0, 12).reshape(3, 4)
    expected, got = _both(monkeypatch, lambda: iron.sound_speed(rho, 3e6))
    assert got.shape == (3, 4)
    _bits_equal(got, expected)
    expected, got = _both(monkeypatch, lambda: iron.pressure(np.arange(7000, 9000, 100), [2e6] * 20))
    _bits_equal(got, expected)  # int and list inputs: converted as the numpy path converts them


def test_results_are_the_same_on_one_and_two_threads(monkeypatch):
    n = parallel.PARALLEL_MIN + 4321  # split in two
    rng = np.random.default_rng(9)
    rho = np.exp(rng.uniform(np.log(1e2), np.log(1e5), n))
    u = np.exp(rng.uniform(np.log(1e3), np.log(1e9), n))
    monkeypatch.setenv(compiled.KERNELS_ENV, "compiled")
    for eos, methods in (
        (Tillotson(PARAMS["Til_water"]), ("pressure", "sound_speed", "temperature")),
        (Tillotson(PARAMS["Til_iron"], precision="float32"), ("pressure", "sound_speed", "temperature")),
        (IdealGas(precision="float32", c_v=700.0), ("pressure", "sound_speed", "entropy", "temperature")),
    ):
        for method in methods:
            results = []
            for count in ("1", "2"):
                monkeypatch.setenv(parallel.THREADS_ENV, count)
                results.append(getattr(eos, method)(rho, u))
            _bits_equal(results[0], results[1])


def test_split_map_writes_parts_and_tuples_into_one_output(monkeypatch):
    monkeypatch.setenv(parallel.THREADS_ENV, "3")
    x = np.arange(parallel.PARALLEL_MIN * 2 + 7, dtype=float).reshape(-1, 1)
    doubled, flags = parallel.split_map(lambda a: (2 * a, (a % 3).astype(np.int64)), [x])
    np.testing.assert_array_equal(doubled, 2 * x)
    assert flags.dtype == np.int64
    assert flags.shape == x.shape
    np.testing.assert_array_equal(flags, x.astype(np.int64) % 3)


@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("gamma", [5.0 / 3.0, 1.4])
def test_ideal_gas_kernels_give_the_numpy_bits(monkeypatch, precision, gamma):
    eos = IdealGas(gamma, c_v=718.0, precision=precision)
    rng = np.random.default_rng(4)
    edges_rho, edges_u = [0.0, -1.0, np.nan, np.inf, 1e-45], [1e6, 0.0, -1.0, np.nan, np.inf]
    rho = np.concatenate([np.exp(rng.uniform(np.log(1e-3), np.log(1e4), N)), edges_rho])
    u = np.concatenate([np.exp(rng.uniform(np.log(1e3), np.log(1e9), N)), edges_u])
    with np.errstate(all="ignore"):
        for method in ("pressure", "sound_speed", "temperature"):
            _bits_equal(*_both(monkeypatch, lambda m=method: getattr(eos, m)(rho, u)))
        expected, got = _both(monkeypatch, lambda: eos.entropy(rho, u))
    if NUMPY_POW_IS_LIBM:
        _bits_equal(got, expected)
    else:  # numpy's own SIMD power (AVX-512); the kernels call the C library's pow / powf
        np.testing.assert_allclose(got, expected, rtol=1e-14 if precision == "float64" else 5e-7)


def test_the_float32_ideal_gas_rounds_as_swifts_c():
    """idg_pressure_from_internal_energy and idg_soundspeed_from_internal_energy in float32, term by
    term in C's order with gamma the float32 5/3; the float64 values rounded once differ often."""
    rng = np.random.default_rng(8)
    rho, u = (np.exp(rng.uniform(0.0, 20.0, 1000)).astype(np.float32) for _ in range(2))
    g = np.float32(1.66666666666666667)
    gm1 = g - np.float32(1.0)
    P_c = np.array([gm1 * ui * ri for ri, ui in zip(rho, u, strict=True)], dtype=np.float32)
    c_c = np.array([np.sqrt(ui * g * gm1) for ui in u], dtype=np.float32)
    for mode in ("numpy", "compiled"):
        with pytest.MonkeyPatch.context() as mp:
            mp.setenv(compiled.KERNELS_ENV, mode)
            eos = IdealGas(precision="float32")
            np.testing.assert_array_equal(eos.pressure(rho, u), P_c)
            np.testing.assert_array_equal(eos.sound_speed(rho, u), c_c)
    rounded = IdealGas().pressure(rho, u).astype(np.float32)
    assert np.mean(rounded != P_c) > 0.2
    assert IdealGas(gamma=1.5, precision="float32").pressure(2.0, 5.0) == 5.0


def test_compiled_without_numba_is_an_error(monkeypatch):
    monkeypatch.setattr(compiled, "_HAVE_NUMBA", False)
    monkeypatch.setenv(compiled.KERNELS_ENV, "compiled")
    with pytest.raises(compiled.UnsupportedError, match="needs numba"):
        Tillotson(PARAMS["Til_iron"]).pressure(np.ones(10), np.ones(10))
    monkeypatch.setenv(compiled.KERNELS_ENV, "auto")
    assert Tillotson(PARAMS["Til_iron"]).pressure(np.full(2, 7800.0), 1e6).shape == (2,)


def test_a_nan_in_a_block_does_not_skip_the_tillotson_cut(monkeypatch):
    """Water below eta_zero has P_c = 0, so P = P_min, and c^2 = (A + B (eta^2 - 1)) / rho there
    (P_c = 0 drops the other terms) floored at A / rho_0, whatever else is in the array."""
    water = PARAMS["Til_water"]
    rho = np.array([0.5 * water.rho_0, np.nan])
    for mode in ("numpy", "compiled"):
        monkeypatch.setenv(compiled.KERNELS_ENV, mode)
        for precision in ("float64", "float32"):
            eos = Tillotson(water, precision=precision)
            P_min = float(np.float32(water.P_min)) if precision == "float32" else water.P_min
            assert eos.pressure(rho, 1e3)[0] == P_min
            eta = 0.5
            c2 = max((water.A + water.B * (eta * eta - 1.0)) / rho[0], water.A / water.rho_0)
            np.testing.assert_allclose(eos.sound_speed(rho, 1e3)[0], np.sqrt(c2), rtol=1e-6)


def test_shapes_that_do_not_broadcast_are_the_numpy_paths_error(monkeypatch):
    from eostool.errors import InputError

    monkeypatch.setenv(compiled.KERNELS_ENV, "compiled")
    with pytest.raises(InputError, match="do not broadcast"):
        Tillotson(PARAMS["Til_iron"]).pressure(np.ones(3), np.ones(4))
    with pytest.raises(InputError, match="numbers"):
        IdealGas().pressure(np.array(["a", "b"]), 1.0)


def test_kernels_called_from_several_threads_at_once_give_the_serial_numbers(monkeypatch):
    """As ``query --input -j`` and Dask workers call them: each call in its own thread, unsplit."""
    from concurrent.futures import ThreadPoolExecutor

    monkeypatch.setenv(compiled.KERNELS_ENV, "compiled")
    iron = Tillotson(PARAMS["Til_iron"], precision="float32")
    rng = np.random.default_rng(12)
    parts = [(rng.uniform(1e3, 3e4, 50_000), np.exp(rng.uniform(9.0, 18.0, 50_000))) for _ in range(8)]
    serial = [iron.sound_speed(r, v) for r, v in parts]
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(lambda p: iron.sound_speed(*p), parts))
    for a, b in zip(serial, threaded, strict=True):
        _bits_equal(a, b)
