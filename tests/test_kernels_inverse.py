"""The compiled inverse look-ups of SESAME-style tables (eostool.eos.kernels.sesame_inverse) against
the numpy path, and the compiled u(rho, s) and (rho, T) look-ups they call, bit for bit.

The inverse kernels repeat the numpy path's solve step for step; only the float64 log and exp are
libm's rather than numpy's, so the states solved, the MULTIPLE_ROOTS flags and the answers must agree
at all but a few points in 1e5, and every compiled answer must meet its target as the numpy path's
acceptance guarantees. The states are drawn as benchmarks/bench_quantities.py draws them: log-uniform
in the table's (rho, T) range where P > 1 Pa, with their forward u, P and s. The real tables are
solved in SWIFT's float32, the bundled one in both precisions.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("numba", reason="the compiled kernels need numba (the fast extra)")

import test_inverse_grid as grid_tests
from test_inverse_grid import loop_table, power_law_table

from eostool.eos import compiled, inverse_grid, parallel
from eostool.eos.base import Flag
from eostool.eos.compiled import KERNELS_ENV
from eostool.eos.inverse import state
from eostool.eos.inverse_grid import NodeGrid
from eostool.eos.kernels import sesame_inverse
from eostool.eos.sesame import Sesame
from eostool.formats import swift
from eostool.model import SesameTable

BUNDLED = Path(__file__).resolve().parent.parent / "tables" / "Til_iron_custom.txt"
REAL = ["swift/ANEOS_iron_S20.txt.gz", "swift/ANEOS_forsterite_S19.txt.gz", "swift/SESAME_iron_2140.txt"]
PAIRS = [("rho", "P"), ("P", "u"), ("P", "T"), ("P", "s")]
#: Shares of the states that must agree (solved or not, all flags, the answer to the bit): the
#: compiled solve takes the numpy path's steps, so all of them have agreed (at most a few points in
#: 1e5 are allowed, where numba's libm log or exp could round a last bit otherwise).
AGREE = 0.99995
_READ: dict[str, SesameTable] = {}


def _table(name: str, real_table) -> SesameTable:
    if name not in _READ:
        _READ[name] = swift.read(BUNDLED if name == "bundled" else real_table(name))
    return _READ[name]


def _states(eos: Sesame, n: int, seed: int = 0) -> dict[str, np.ndarray]:
    """n states log-uniform in the table's (rho, T) range where P > 1 Pa (bench_quantities._states)."""
    prep = eos.prepared
    rng = np.random.default_rng(seed)
    rho = np.exp(rng.uniform(prep.log_rho[1], prep.log_rho[-2], 4 * n))
    T = np.exp(rng.uniform(prep.log_T[1], prep.log_T[-2], 4 * n))
    u = eos.internal_energy_from_temperature(rho, T)
    P = eos.pressure(rho, u)
    keep = np.flatnonzero(P > 1.0)[:n]
    s = eos.entropy(rho[keep], u[keep]) if eos.has_entropy else np.full(keep.size, np.nan)
    return {"rho": rho[keep], "T": T[keep], "u": u[keep], "P": P[keep], "s": s}


def _forward(eos: Sesame, pair: tuple[str, str], rho: np.ndarray, u: np.ndarray, x) -> np.ndarray:
    """The look-up the pair inverts, at the answer."""
    if pair == ("P", "T"):
        return eos.pressure_from_temperature(rho, x["T"])
    return eos.pressure(rho, u)


def _both(eos: Sesame, inputs: dict, monkeypatch) -> tuple[tuple, tuple]:
    monkeypatch.setenv(KERNELS_ENV, "numpy")
    expected = state(eos, inputs)
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    return expected, state(eos, inputs)


def _same_bits(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Equal to the bit, or both NaN (whatever their sign or payload)."""
    return (a.view(np.int64) == b.view(np.int64)) | (np.isnan(a) & np.isnan(b))


def _assert_same_bits(expected: np.ndarray, got: np.ndarray, what: str) -> None:
    differ = expected.view(np.int64) != got.view(np.int64)
    assert not differ.any(), f"{what}: {differ.sum()} of {differ.size} differ"


@pytest.mark.parametrize(
    ("name", "precision"),
    [("bundled", "float64"), ("bundled", "float32")]
    + [(name, "float32") for name in REAL]
    + [("swift/ANEOS_iron_S20.txt.gz", "float64")],
)
def test_compiled_inverse_agrees_with_the_numpy_path(real_table, monkeypatch, name, precision):
    eos = Sesame(_table(name, real_table), precision=precision)
    x = _states(eos, 100_000)
    for pair in PAIRS if eos.has_entropy else PAIRS[:3]:
        inputs = {k: x[k] for k in pair}
        (rho_n, u_n, flags_n), (rho_c, u_c, flags_c) = _both(eos, inputs, monkeypatch)
        what = f"{name} {precision} {pair}"
        solved_n, solved_c = np.isfinite(rho_n) & np.isfinite(u_n), np.isfinite(rho_c) & np.isfinite(u_c)
        assert solved_n.mean() > 0.9, what  # mostly real answers, not a comparison of NaNs
        assert (solved_n == solved_c).mean() >= AGREE, what
        multiple_n, multiple_c = (flags_n & Flag.MULTIPLE_ROOTS) != 0, (flags_c & Flag.MULTIPLE_ROOTS) != 0
        assert multiple_n.any() or pair == ("P", "s") or name == "bundled", what  # flags are compared
        assert (multiple_n == multiple_c).mean() >= AGREE, what
        assert (flags_n == flags_c).mean() >= AGREE, what
        both = solved_n & solved_c
        same = _same_bits(rho_c, rho_n) & _same_bits(u_c, u_n)
        assert same[both].mean() >= AGREE, what
        # the round trip: the look-up at each compiled answer meets the target within the polish's
        # ACCEPT (of ln P), or as closely as the numpy answer there (the scan accepts a steep,
        # continuous look-up beyond it)
        with np.errstate(divide="ignore", invalid="ignore"):
            miss_c = np.abs(np.log(_forward(eos, pair, rho_c, u_c, x) / x["P"]))
            miss_n = np.abs(np.log(_forward(eos, pair, rho_n, u_n, x) / x["P"]))
        allowed = np.maximum(inverse_grid.ACCEPT, np.where(solved_n, 2 * miss_n, 0.0))
        bad = solved_c & ~(miss_c <= allowed)
        assert not bad.any(), f"{what}: {bad.sum()} compiled answers miss P, e.g. {miss_c[bad][:3]}"


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_compiled_inverse_gives_the_closed_forms_and_the_documented_roots(monkeypatch, precision):
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    gas = Sesame(power_law_table(), precision=precision)
    rng = np.random.default_rng(1)
    rho = np.exp(rng.uniform(np.log(1.1), np.log(15.0), 500))
    temp = np.exp(rng.uniform(np.log(150.0), np.log(750.0), 500))
    cv = 1000.0
    u, P, s = cv * temp, rho * temp, temp / np.sqrt(rho)
    rtol = 1e-12 if precision == "float64" else 4e-6
    given = {"rho": rho, "u": u, "P": P, "T": temp, "s": s}
    for pair, want_rho, want_u in [
        (("rho", "P"), rho, cv * P / rho),
        (("P", "u"), cv * P / u, u),
        (("P", "T"), P / temp, cv * temp),
        (("P", "s"), (P / s) ** (2 / 3), cv * s * np.sqrt((P / s) ** (2 / 3))),
    ]:
        got_rho, got_u, flags = state(gas, {k: given[k] for k in pair})
        np.testing.assert_allclose(got_rho, want_rho, rtol=rtol, err_msg=str(pair))
        np.testing.assert_allclose(got_u, want_u, rtol=rtol, err_msg=str(pair))
        assert not (flags & (Flag.MULTIPLE_ROOTS | Flag.NO_ROOT)).any(), pair
    # several roots: the highest density for (P, T), the lowest u for (rho, P), flagged
    loops = Sesame(loop_table(), precision=precision)
    rho, _, flags = state(loops, {"P": [300.0], "T": [100.0]})
    np.testing.assert_allclose(rho, 4.0 * 2.0 ** (np.log(300 / 200) / np.log(800 / 200)), rtol=rtol)
    assert flags[0] & Flag.MULTIPLE_ROOTS
    _, u, flags = state(loops, {"rho": [1.0], "P": [200.0]})
    np.testing.assert_allclose(u, 1e5 * 2.0 ** (np.log(200 / 100) / np.log(300 / 100)), rtol=rtol)
    assert flags[0] & Flag.MULTIPLE_ROOTS
    rho, u, flags = state(loops, {"P": [1e9], "T": [200.0]})  # beyond the table: the scan's NO_ROOT
    assert np.isnan(rho[0])
    assert flags[0] & Flag.NO_ROOT


def _compiled_roots(grid: NodeGrid, line, w, y, plateau):
    """sesame_inverse._roots at every point, as settle calls it: (root, slope, node, count)."""
    g = sesame_inverse.grid_arrays(grid)
    stride = grid.values.shape[1]
    top = 1
    while 2 * top <= stride - 1:
        top *= 2
    n = line.size
    use = np.arange(n)
    root, slope = np.empty(n), np.empty(n)
    last, side, node, count = (np.empty(n, np.int64) for _ in range(4))
    clear = np.empty(n, np.uint8)
    work = (np.empty(n), np.empty(n), np.empty(n, np.int64), np.empty(n, np.int64))
    line = line.astype(np.int64)
    sesame_inverse._roots(
        g, top, use, n, line, w, y, plateau, last, side, root, slope, node, count, clear, work
    )
    return root, slope, node, count


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_the_compiled_grid_search_finds_the_numpy_grids_roots(dtype):
    # rough lines (random walks with flat runs and turns) of awkward lengths: below, at and past
    # the spans the compiled search counts in (8 and 64 nodes), targets at node values exactly,
    # beyond every line, and weights of 0 and 1
    rng = np.random.default_rng(5)
    for stride in (2, 3, 7, 8, 9, 63, 64, 65, 129, 200, 513):
        lines = 6
        steps = rng.normal(0.0, 1.0, (lines, stride))
        steps[rng.random(steps.shape) < 0.25] = 0.0
        values = np.cumsum(steps, axis=1)
        grid = NodeGrid.build(values, np.cumsum(rng.uniform(0.5, 1.5, stride)), from_high=True, dtype=dtype)
        n = 4000
        line = rng.integers(0, lines - 1, n)
        w = rng.uniform(0.0, 1.0, n)
        w[:300], w[300:600] = 0.0, 1.0
        y = rng.uniform(values.min() - 1.0, values.max() + 1.0, n)
        y[600:1200] = grid.values[line[600:1200], rng.integers(0, stride, 600)]
        y[1200:1300] = values.max() + 5.0
        plateau = inverse_grid.PLATEAU_ULPS * 2.0**-23
        expected = grid.roots(line, w, y, plateau)
        for want, got, what in zip(
            expected,
            _compiled_roots(grid, line, w, y, plateau),
            ("root", "slope", "node", "count"),
            strict=True,
        ):
            if what in ("node", "count"):
                np.testing.assert_array_equal(got, want, err_msg=f"{stride} {what}")
            else:
                assert _same_bits(np.asarray(want, float), got).all(), f"{stride} {what}"
        assert (expected[3] == 0).any(), stride  # targets no line meets,
        assert stride < 8 or (expected[3] > 1).any(), stride  # and lines with several roots


def test_compiled_inverse_is_the_same_on_any_number_of_threads(real_table, monkeypatch):
    eos = Sesame(_table("swift/ANEOS_forsterite_S19.txt.gz", real_table), precision="float32")
    x = _states(eos, parallel.PARALLEL_MIN + 12345, seed=3)
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    for pair in (("rho", "P"), ("P", "s")):
        inputs = {k: x[k] for k in pair}
        monkeypatch.setenv(parallel.THREADS_ENV, "1")
        one = state(eos, inputs)
        monkeypatch.setenv(parallel.THREADS_ENV, "2")
        for a, b, what in zip(one, state(eos, inputs), ("rho", "u", "flags"), strict=True):
            _assert_same_bits(a.astype(np.float64), b.astype(np.float64), f"{pair} {what}")


def _u_of_s_states(eos: Sesame, n: int = 100_000) -> tuple[np.ndarray, np.ndarray]:
    """rho over the grid and beyond, s over each row's range and beyond, then the edge cases."""
    prep = eos.prepared
    log_rho, log_s = prep.log_rho.astype(float), prep.log_s.astype(float)
    rng = np.random.default_rng(8)
    rho = np.exp(rng.uniform(log_rho[0] - 1, log_rho[-1] + 1, n))
    row = np.clip(np.searchsorted(log_rho, np.log(rho)) - 1, 0, log_rho.size - 1)
    s = np.exp(rng.uniform(log_s[row].min(axis=1) - 1, log_s[row].max(axis=1) + 1))
    i, j = rng.integers(0, prep.rho.size, 2000), rng.integers(0, prep.T.size, 2000)
    special = np.array([0.0, -1.0, np.nan, np.inf, 1e-300, 1e300])
    edge_rho, edge_s = (a.ravel() for a in np.meshgrid([*special, 7e3], [*special, 1e3]))
    rho = np.concatenate([rho, prep.rho[i].astype(float), edge_rho])
    s = np.concatenate([s, prep.s[i, j].astype(float), edge_s])
    return rho, s


@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("name", REAL)
def test_compiled_u_of_s_and_rho_T_look_ups_equal_the_numpy_path(real_table, monkeypatch, name, precision):
    eos = Sesame(_table(name, real_table), precision=precision)
    rho, s = _u_of_s_states(eos)
    T = np.exp(np.random.default_rng(9).uniform(-1, np.log(2 * eos.prepared.T[-1]), rho.size))
    T[:50] = [0.0, -1.0, np.nan, np.inf, 1e-300] * 10
    look_ups = [("pressure_from_temperature", T), ("internal_energy_from_temperature", T)]
    if eos.has_entropy:
        look_ups += [("internal_energy_from_entropy", s), ("entropy_from_temperature", T)]
    for look_up, y in look_ups:
        monkeypatch.setenv(KERNELS_ENV, "numpy")
        expected = getattr(eos, look_up)(rho, y)
        monkeypatch.setenv(KERNELS_ENV, "compiled")
        _assert_same_bits(expected, getattr(eos, look_up)(rho, y), f"{name} {precision} {look_up}")
        assert np.isfinite(expected).mean() > 0.9
    assert "_kernel_tables" in eos.__dict__  # the compiled path did run


def test_the_inverse_kernels_load_from_a_million_points(monkeypatch):
    """auto mode: the inverse family loads once 2^20 of its points are asked for (in one call or
    several: its solves save 0.2-1.8 us per point), and brings the forward look-ups it calls with it."""
    monkeypatch.setenv(KERNELS_ENV, "auto")
    monkeypatch.setattr(compiled, "_LOADED", {})
    monkeypatch.setattr(compiled, "_ASKED", {})
    half = compiled.FIRST_LOAD_MIN["sesame_inverse"] // 2
    assert compiled.kernels("sesame_inverse", half) is None
    assert compiled.kernels("sesame", compiled.LOADED_MIN) is None
    assert compiled.kernels("sesame_inverse", half) is not None
    assert compiled.kernels("sesame", compiled.LOADED_MIN) is not None
    assert compiled.kernels("sesame_inverse", compiled.LOADED_MIN - 1) is None
    monkeypatch.setenv(KERNELS_ENV, "numpy")
    assert compiled.kernels("sesame_inverse", 1 << 30) is None


def test_the_kernels_flag_bits_are_the_flags():
    from eostool.eos.kernels import sesame_scan

    assert sesame_scan.MULTIPLE_ROOTS == Flag.MULTIPLE_ROOTS
    assert sesame_scan.NO_ROOT == Flag.NO_ROOT


@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("pair", [("P", "T"), ("P", "u")])
def test_compiled_solve_flags_the_hand_made_plateaus_and_touches(monkeypatch, precision, pair):
    # tests/test_inverse_grid.py's hand-made returns, flat tops and touches, on the compiled solve
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    grid_tests.test_a_line_that_comes_back_to_the_target_without_crossing_it_has_two_roots(
        "compiled", precision, pair
    )
    grid_tests.test_a_flat_top_narrower_than_the_scans_spacing_is_several_roots("compiled", precision, pair)
    if pair == ("P", "T"):
        grid_tests.test_a_target_met_before_the_crossing_is_the_root_returned("compiled", precision)
