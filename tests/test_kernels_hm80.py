"""The compiled HM80 kernels (eostool.eos.kernels.hm80) against the numpy path: the three HM80
tables, both precisions, 1e5 random states over and beyond the grid plus the edge cases (u <= 0,
rho <= 0, NaN, infinities, the grid's nodes and ends), and the H-He sound-speed floor. float64
kernels give the numpy path's bits; float32 ones call the C library's logf and expf as SWIFT's C
does, and where that changes a last bit they give SWIFT's value."""

from __future__ import annotations

import sys

import numpy as np
import pytest

pytest.importorskip("numba", reason="the compiled kernels need numba (the fast extra)")

from eostool.eos import parallel
from eostool.eos.compiled import KERNELS_ENV
from eostool.eos.hm80 import HM80
from eostool.formats import hm80

MATERIALS = ["HM80_HHe", "HM80_ice", "HM80_rock"]
LOOK_UPS = ("pressure", "sound_speed", "temperature")


def _states(table, n: int = 100_000, seed: int = 80) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    rho = np.exp(rng.uniform(table.log_rho_min - 1, table.log_rho_max + 1, n))
    u = np.exp(rng.uniform(table.log_u_min - 1, table.log_u_max + 1, n))
    num_rho, num_u = np.shape(table.P)
    nodes_rho = np.exp(np.linspace(table.log_rho_min, table.log_rho_max, num_rho))
    nodes_u = np.exp(np.linspace(table.log_u_min, table.log_u_max, num_u))
    grid_rho, grid_u = (a.ravel() for a in np.meshgrid(nodes_rho, nodes_u))
    special = np.array([0.0, -0.0, -1.0, np.nan, np.inf, -np.inf, 1e-300, 1e300, 1e-50])
    edge_rho, edge_u = (a.ravel() for a in np.meshgrid([*special, 5.0, 3000.0], [*special, 1e7]))
    return np.concatenate([rho, grid_rho, edge_rho]), np.concatenate([u, grid_u, edge_u])


@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("material", MATERIALS)
def test_compiled_look_ups_equal_the_numpy_path(real_table, monkeypatch, material, precision):
    table = hm80.read(real_table(f"swift/{material}.txt"))
    eos = HM80(table, material, precision=precision)
    rho, u = _states(table)
    for look_up in LOOK_UPS:
        monkeypatch.setenv(KERNELS_ENV, "numpy")
        expected = getattr(eos, look_up)(rho, u)
        monkeypatch.setenv(KERNELS_ENV, "compiled")
        got = getattr(eos, look_up)(rho, u)
        differ = expected.view(np.int64) != got.view(np.int64)
        if precision == "float64":
            assert not differ.any(), f"{material} {precision} {look_up}: {differ.sum()} differ"
        else:  # glibc's logf and expf, not the correctly rounded functions, at a few points in 1e3
            assert differ.mean() < 3e-3, f"{material} {look_up}: {differ.sum()} differ"
            np.testing.assert_array_equal(np.isnan(got), np.isnan(expected))
            finite = np.isfinite(expected) & (expected != 0)
            # a last bit of ln rho, ln u or ln P: up to 1e-4 of P beyond the grid, where the
            # extrapolated weights amplify it
            np.testing.assert_allclose(got[finite], expected[finite], rtol=1e-3, atol=0)
        assert np.isfinite(expected).mean() > 0.9
    assert "_kernel_grid" in eos._log_P.__dict__  # the compiled path did run
    if material == "HM80_HHe":  # the floor sqrt(gamma P_min / rho) where P = 0 (u <= 0)
        c = eos.sound_speed(np.array([2.0, 50.0]), np.array([0.0, -1.0]))
        np.testing.assert_allclose(c, np.sqrt(5 / 3 * 1e3 / np.array([2.0, 50.0])), rtol=1e-6)


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_float32_inputs_are_read_as_they_are_with_the_same_results(real_table, monkeypatch, precision):
    # SWIFT's particles are float32: the kernels read them without a float64 copy, and give the
    # numbers they give after the conversion
    table = hm80.read(real_table("swift/HM80_rock.txt"))
    eos = HM80(table, "HM80_rock", precision=precision)
    with np.errstate(over="ignore"):  # the 1e300 edge states: inf in float32
        rho, u = (a.astype(np.float32) for a in _states(table, n=20_000, seed=32))
    for look_up in LOOK_UPS:
        monkeypatch.setenv(KERNELS_ENV, "compiled")
        expected = getattr(eos, look_up)(rho.astype(np.float64), u.astype(np.float64))
        got = getattr(eos, look_up)(rho, u)
        assert got.dtype == np.float64
        np.testing.assert_array_equal(got, expected)


def test_compiled_results_are_the_same_on_any_number_of_threads(real_table, monkeypatch):
    table = hm80.read(real_table("swift/HM80_rock.txt"))
    eos = HM80(table, "HM80_rock", precision="float32")
    rng = np.random.default_rng(7)
    n = parallel.PARALLEL_MIN * 2 + 12345
    rho, u = np.exp(rng.uniform(0, 10, n)), np.exp(rng.uniform(9, 21, n))
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    for look_up in ("pressure", "temperature"):
        monkeypatch.setenv(parallel.THREADS_ENV, "1")
        one = getattr(eos, look_up)(rho, u)
        monkeypatch.setenv(parallel.THREADS_ENV, "2")
        np.testing.assert_array_equal(one.view(np.int64), getattr(eos, look_up)(rho, u).view(np.int64))


def test_compiled_look_ups_broadcast_and_give_floats_for_scalars(real_table, monkeypatch):
    table = hm80.read(real_table("swift/HM80_ice.txt"))
    eos = HM80(table, "HM80_ice")
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    P = eos.pressure(np.full((2, 3), 1000.0), np.array([1e5, 1e6, 1e7]))
    assert P.shape == (2, 3)
    assert isinstance(eos.temperature(1000.0, 1e6), float)
    monkeypatch.setenv(KERNELS_ENV, "numpy")
    np.testing.assert_array_equal(P, eos.pressure(np.full((2, 3), 1000.0), np.array([1e5, 1e6, 1e7])))


def test_a_pickled_copy_evaluates_with_the_same_kernels(real_table, monkeypatch):
    import pickle

    from eostool.eos.kernels import hm80 as kernels

    eos = HM80(hm80.read(real_table("swift/HM80_ice.txt")), "HM80_ice", precision="float32")
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    rho, u = np.linspace(100.0, 5000.0, 50), np.linspace(1e5, 1e7, 50)
    expected = eos.pressure(rho, u)
    copy = pickle.loads(pickle.dumps(eos))
    signatures = len(kernels.pressure.signatures)
    np.testing.assert_array_equal(copy.pressure(rho, u), expected)
    assert len(kernels.pressure.signatures) == signatures


@pytest.mark.skipif(
    sys.platform != "linux", reason="the values are glibc's logf and expf, which SWIFT's C calls"
)
def test_where_float32_kernels_change_a_last_bit_they_give_swifts_c_value(real_table, monkeypatch):
    """HM80_pressure_from_internal_energy of HM80_rock, SWIFT v2026.04's C (gcc -O3, glibc, SI units)
    at three float32 states where glibc's logf or expf is not the correctly rounded function:
    16311141, 174871.53 and 641251648 Pa (the numpy path's rounded float64 functions give 16311110,
    174871.38 and 641252928)."""
    table = hm80.read(real_table("swift/HM80_rock.txt"))
    rock = HM80(table, "HM80_rock", precision="float32")
    rho = np.array([1.0140721797943115, 1.2680829763412476, 1.1016602516174316], dtype=np.float32)
    u = np.array([16059519.0, 112584.78125, 582054272.0], dtype=np.float32)
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    P = rock.pressure(rho, u).astype(np.float32)
    np.testing.assert_array_equal(P, np.array([16311141.0, 174871.53125, 641251648.0], dtype=np.float32))
