"""The compiled SESAME-style kernels (eostool.eos.kernels.sesame) against the numpy path, bit for bit.

Both precisions, every SESAME-style and ANEOS table of the real-table set (``swift/``), 1e5 random
states over and beyond the grids plus the edge cases of each rule, and hand-made tables for the
rules the real tables never reach (rows holding NaN, which SWIFT's bisection searches; P_tiny = 0
with non-positive P corners; non-positive c; equal u along a row). The compiled results must equal
the numpy path's to the bit: the float32 logs and exps (eostool.eos.kernels.exact32) are the same
roundings as the numpy path's on every float32 (benchmarks/check_exact32.py).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba", reason="the compiled kernels need numba (the fast extra)")

from eostool.eos import parallel
from eostool.eos.compiled import KERNELS_ENV
from eostool.eos.sesame import Sesame
from eostool.formats import swift
from eostool.model import SesameTable

TABLES = [
    "swift/ANEOS_iron_S20.txt.gz",
    "swift/ANEOS_forsterite_S19.txt.gz",
    "swift/SESAME_iron_2140.txt",
    "swift/SESAME_basalt_7530.txt",
    "swift/SESAME_water_7154.txt",
    "swift/SS08_water.txt",
    "swift/CMS19_H.txt",
    "swift/CMS19_He.txt",
    "swift/CD21_HHe.txt",
]
LOOK_UPS = ("pressure", "sound_speed", "temperature", "entropy")
_READ: dict[str, SesameTable] = {}


def _read(path) -> SesameTable:
    if str(path) not in _READ:
        _READ[str(path)] = swift.read(path)
    return _READ[str(path)]


def _states(eos: Sesame, n: int = 100_000, seed: int = 26) -> tuple[np.ndarray, np.ndarray]:
    """Random states over the grid and a unit of ln beyond it, then the edge cases: grid nodes
    exactly (rho and u of the prepared table), the first density cell, u below the rows (the
    lowest-T fall-back), u <= 0, rho <= 0, NaN and infinities."""
    prep = eos.prepared
    log_rho, log_u = prep.log_rho.astype(float), prep.log_u.astype(float)
    rng = np.random.default_rng(seed)
    rho = np.exp(rng.uniform(log_rho[0] - 1, log_rho[-1] + 1, n))
    row = np.clip(np.searchsorted(log_rho, np.log(rho)) - 1, 0, log_rho.size - 1)
    u = np.exp(rng.uniform(log_u[row, 0] - 1, log_u[row, -1] + 1))
    i = rng.integers(0, prep.rho.size, 2000)
    j = rng.integers(0, prep.T.size, 2000)
    nodes_rho, nodes_u = prep.rho[i].astype(float), prep.u[i, j].astype(float)
    first_rho = np.exp(rng.uniform(log_rho[0], log_rho[1], 500))
    first_u = np.exp(rng.uniform(log_u[0, 0] - 2, log_u[1, -1], 500))
    k = rng.integers(1, prep.rho.size - 1, 500)
    low_rho = np.exp(log_rho[k] + rng.uniform(0, 1, 500) * (log_rho[k + 1] - log_rho[k]))
    low_u = np.exp(np.minimum(log_u[k, 0], log_u[k + 1, 0]) - rng.uniform(0, 3, 500))
    special = np.array([0.0, -0.0, -1.0, np.nan, np.inf, -np.inf, 1e-300, 1e300, 1e-50])
    edge_rho, edge_u = (a.ravel() for a in np.meshgrid(special, [*special, 1e6, 7e3]))
    edge_rho2, edge_u2 = (a.ravel() for a in np.meshgrid([*special, 7e3, 1e3], special))
    rho = np.concatenate([rho, nodes_rho, first_rho, low_rho, edge_rho, edge_rho2, nodes_rho])
    u = np.concatenate([u, nodes_u, first_u, low_u, edge_u, edge_u2, np.nextafter(nodes_u, 0)])
    return rho, u


def _both(eos: Sesame, name: str, rho, u, monkeypatch) -> tuple[np.ndarray, np.ndarray]:
    monkeypatch.setenv(KERNELS_ENV, "numpy")
    expected = getattr(eos, name)(rho, u)
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    return expected, getattr(eos, name)(rho, u)


def _assert_same_bits(expected: np.ndarray, got: np.ndarray, what: str) -> None:
    differ = expected.view(np.int64) != got.view(np.int64)
    assert not differ.any(), (
        f"{what}: {differ.sum()} of {differ.size} differ, e.g. {expected[differ][:3]} vs {got[differ][:3]}"
    )


@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("name", TABLES)
def test_compiled_look_ups_equal_the_numpy_path_on_real_tables(real_table, monkeypatch, name, precision):
    eos = Sesame(_read(real_table(name)), precision=precision)
    rho, u = _states(eos, 100_000 if "ANEOS" in name else 30_000)
    for look_up in LOOK_UPS if eos.has_entropy else LOOK_UPS[:3]:
        expected, got = _both(eos, look_up, rho, u, monkeypatch)
        _assert_same_bits(expected, got, f"{name} {precision} {look_up}")
    assert "_kernel_tables" in eos.__dict__  # the compiled path did run


def _hand_made() -> SesameTable:
    """Four densities x five temperatures with NaN in one row's u, equal u along another, P that
    falls with T, P_tiny = 0 (the smallest positive P underflows when multiplied by 1e-3), negative
    P and non-positive c corners."""
    rho = np.array([0.0, 10.0, 100.0, 1000.0])
    T = np.array([0.0, 100.0, 1000.0, 1e4, 1e5])
    u = np.array(
        [
            [1e3, 2e3, 4e3, 8e3, 1.6e4],
            [1e3, 1e3, 1e3, 9e3, 2e4],  # equal u (the cold part of a real table)
            [2e3, np.nan, 6e3, 1e4, 3e4],  # NaN: SWIFT's bisection
            [3e3, 5e3, 7e3, 2e4, 5e4],
        ]
    )
    P = np.array(
        [
            [1e5, 2e5, 3e5, 4e5, 5e5],
            [1e6, 5e-324, 1e-45, 3e6, 2e6],  # falls with T at the end; smallest positive P
            [-1e6, 2e6, -3.0, 4e6, 8e6],
            [1e7, 2e7, 4e7, 8e7, 1.6e8],
        ]
    )
    c = np.array(
        [
            [1e3, 2e3, 0.0, 4e3, 5e3],
            [1e3, -2e3, 3e3, 4e3, 5e3],
            [0.0, -1.0, 3e3, 4e3, 5e3],
            [1e3, 2e3, 3e3, 4e3, 5e3],
        ]
    )
    s = np.array([[1e3, 2e3, 3e3, 4e3, 5e3]] * 4) * np.array([[1.0], [1.5], [2.0], [2.5]])
    return SesameTable(rho=rho, T=T, u=u, P=P, c=c, s=s, version_date=0)


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_compiled_look_ups_follow_every_rule_on_a_hand_made_table(monkeypatch, precision):
    eos = Sesame(_hand_made(), precision=precision)
    prep = eos.prepared
    assert prep.P_tiny == 0
    assert (prep.P <= 0).any()
    assert (prep.c <= 0).any()
    assert np.isnan(prep.log_u).any()
    rng = np.random.default_rng(5)
    grid_rho = np.concatenate([prep.rho.astype(float), [5.0, 50.0, 500.0, 5000.0]])
    grid_u = np.concatenate([prep.u[np.isfinite(prep.u)].astype(float), [10.0, 1.5e3, 5e3, 1e5]])
    rho = np.concatenate([np.exp(rng.uniform(-1, 8, 20_000)), np.repeat(grid_rho, grid_u.size)])
    u = np.concatenate([np.exp(rng.uniform(5, 12, 20_000)), np.tile(grid_u, grid_rho.size)])
    for look_up in LOOK_UPS:
        expected, got = _both(eos, look_up, rho, u, monkeypatch)
        _assert_same_bits(expected, got, f"hand-made {precision} {look_up}")
        assert np.isfinite(expected).mean() > 0.5  # mostly real numbers, not a comparison of NaNs


def test_compiled_results_are_the_same_on_any_number_of_threads(real_table, monkeypatch):
    eos = Sesame(_read(real_table("swift/ANEOS_iron_S20.txt.gz")), precision="float32")
    rng = np.random.default_rng(9)
    n = parallel.PARALLEL_MIN * 2 + 12345
    rho, u = np.exp(rng.uniform(0, 11, n)), np.exp(rng.uniform(5, 20, n))
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    for look_up in ("pressure", "temperature"):
        monkeypatch.setenv(parallel.THREADS_ENV, "1")
        one = getattr(eos, look_up)(rho, u)
        monkeypatch.setenv(parallel.THREADS_ENV, "2")
        _assert_same_bits(one, getattr(eos, look_up)(rho, u), f"{look_up} on 1 and 2 threads")


def test_compiled_look_ups_keep_shapes_and_scalars(real_table, monkeypatch):
    eos = Sesame(_read(real_table("swift/SESAME_iron_2140.txt")))
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    rho, u = np.full((3, 4), 7800.0), np.linspace(1e5, 1e7, 4)
    P = eos.pressure(rho, u)
    assert P.shape == (3, 4)
    assert P.dtype == np.float64
    assert isinstance(eos.temperature(7800.0, 1e6), float)
    monkeypatch.setenv(KERNELS_ENV, "numpy")
    np.testing.assert_array_equal(P, eos.pressure(rho, u))


def test_evaluate_uses_the_compiled_look_ups_with_the_same_numbers(real_table, monkeypatch):
    eos = Sesame(_read(real_table("swift/CD21_HHe.txt")), precision="float32")
    rho, u = _states(eos, 5000)
    monkeypatch.setenv(KERNELS_ENV, "numpy")
    expected = eos.evaluate(rho, u)
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    got = eos.evaluate(rho, u)
    assert set(got) == {"P", "c", "T", "s"}
    for name, values in expected.items():
        _assert_same_bits(values, got[name], f"evaluate {name}")


def test_one_compilation_per_precision_whatever_the_arrays_flags(real_table, monkeypatch):
    """Read-only inputs and tables (the cache's) reach the kernels as the same array types as
    writable ones: numba compiles (and caches) each kernel once per precision, not once per set of
    flags (each compilation costs seconds)."""
    from eostool.eos.kernels import sesame as kernels

    table = _read(real_table("swift/SESAME_water_7154.txt"))
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    rho, u = np.linspace(100.0, 5000.0, 50), np.linspace(1e5, 1e7, 50)
    frozen_rho, frozen_u = rho.copy(), u.copy()
    frozen_rho.flags.writeable = frozen_u.flags.writeable = False
    for precision in ("float64", "float32"):
        eos = Sesame(table, precision=precision)
        expected = eos.pressure(rho, u)
        np.testing.assert_array_equal(eos.pressure(frozen_rho, frozen_u), expected)
        np.testing.assert_array_equal(eos.pressure(np.broadcast_to(rho[:1], (50,)), u)[:1], expected[:1])
    assert len(kernels.pressure.signatures) == 2


def test_a_pickled_copy_evaluates_with_the_same_kernels(real_table, monkeypatch):
    """A Dask worker's (unpickled) copy gets read-only tables again: the same numbers, no new
    compilation."""
    import pickle

    from eostool.eos.kernels import sesame as kernels

    eos = Sesame(_read(real_table("swift/SESAME_water_7154.txt")), precision="float32")
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    rho, u = np.linspace(100.0, 5000.0, 50), np.linspace(1e5, 1e7, 50)
    expected = eos.temperature(rho, u)
    copy = pickle.loads(pickle.dumps(eos))
    signatures = len(kernels.temperature.signatures)
    np.testing.assert_array_equal(copy.temperature(rho, u), expected)
    assert len(kernels.temperature.signatures) == signatures
