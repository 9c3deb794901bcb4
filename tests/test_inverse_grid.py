"""The inverse look-ups of SESAME-style tables on the table's own structure (eostool.eos.inverse_grid):
hand-made tables whose look-ups are exactly log-linear, so that every root is known in closed form,
one with several roots, the grid's root count against a brute-force count, and the grid against the
scan it replaces on a real table."""

from __future__ import annotations

import numpy as np
import pytest

from eostool.eos import inverse, inverse_grid
from eostool.eos.base import Flag
from eostool.eos.inverse import state
from eostool.eos.inverse_grid import NodeGrid
from eostool.eos.sesame import Sesame
from eostool.model import SesameTable

RHO = np.array([1.0, 2.0, 4.0, 8.0, 16.0])  # kg/m^3
T = np.array([100.0, 200.0, 400.0, 800.0])  # K
CV = 1000.0  # J/K/kg


def power_law_table() -> SesameTable:
    """u = CV T, P = rho T, s = T / sqrt(rho): ln u, ln P and ln s are linear in (ln rho, ln T), so
    every look-up is exact: P(rho, u) = rho u / CV, u(rho, s) = CV s sqrt(rho)."""
    rho, temp = np.meshgrid(RHO, T, indexing="ij")
    return SesameTable(RHO, T, CV * temp, rho * temp, np.ones_like(rho), temp / np.sqrt(rho), 20250101)


def loop_table() -> SesameTable:
    """P at each T node rises, falls and rises again along rho (factor 1, 4, 2, 8, 16), and along T
    (factor 1, 3, 1.5, 6) at each rho node: several roots, each a log-linear interpolation."""
    rho_shape = np.array([1.0, 4.0, 2.0, 8.0, 16.0])
    T_shape = np.array([1.0, 3.0, 1.5, 6.0])
    temp = np.broadcast_to(T, (RHO.size, T.size))
    P = 100.0 * rho_shape[:, None] * T_shape[None, :]
    return SesameTable(RHO, T, CV * temp, P, np.ones_like(P), np.ones_like(P), 20250101)


@pytest.fixture(params=["float64", "float32"])
def gas(request):
    return Sesame(power_law_table(), precision=request.param)


def test_every_pair_of_an_exact_table_gives_the_closed_form(gas):
    rng = np.random.default_rng(1)
    rho = np.exp(rng.uniform(np.log(1.1), np.log(15.0), 500))
    # T >= 150 K: s stays inside the rows of its density cell, where SWIFT's fall-back is off
    temp = np.exp(rng.uniform(np.log(150.0), np.log(750.0), 500))
    u, P, s = CV * temp, rho * temp, temp / np.sqrt(rho)
    rtol = 1e-12 if gas.precision == "float64" else 4e-6  # float32: the look-ups round to ~1e-6
    for pair, want_rho, want_u in [
        (("rho", "P"), rho, CV * P / rho),
        (("P", "u"), CV * P / u, u),
        (("P", "T"), P / temp, CV * temp),
        (("P", "s"), (P / s) ** (2 / 3), CV * s * np.sqrt((P / s) ** (2 / 3))),
    ]:
        given = {"rho": rho, "u": u, "P": P, "T": temp, "s": s}
        got_rho, got_u, flags = state(gas, {k: given[k] for k in pair})
        np.testing.assert_allclose(got_rho, want_rho, rtol=rtol, err_msg=str(pair))
        np.testing.assert_allclose(got_u, want_u, rtol=rtol, err_msg=str(pair))
        assert not (flags & (Flag.MULTIPLE_ROOTS | Flag.NO_ROOT)).any(), pair


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_several_roots_are_flagged_and_the_documented_one_returned(precision):
    eos = Sesame(loop_table(), precision=precision)
    rtol = 1e-12 if precision == "float64" else 2e-6
    # (P, T) at T = 100 K, P = 300 Pa: P along rho is 100, 400, 200, 800, 1600; roots in the cells
    # 1-2, 2-4 and 4-8; the highest density is returned
    rho, u, flags = state(eos, {"P": [300.0], "T": [100.0]})
    want = 4.0 * 2.0 ** (np.log(300 / 200) / np.log(800 / 200))
    np.testing.assert_allclose(rho, want, rtol=rtol)
    np.testing.assert_allclose(u, CV * 100.0, rtol=rtol)
    assert flags[0] & Flag.MULTIPLE_ROOTS
    # (rho, P) in the first density cell (where SWIFT's lowest-T fall-back is off): P along u at
    # rho = 1 is 100, 300, 150, 600; P = 200 Pa has roots in the u cells 1-2, 2-4 and 4-8 (1e5 J/kg);
    # the lowest u is returned
    rho, u, flags = state(eos, {"rho": [1.0], "P": [200.0]})
    want_u = CV * 100.0 * 2.0 ** (np.log(200 / 100) / np.log(300 / 100))
    np.testing.assert_allclose(u, want_u, rtol=rtol)
    assert flags[0] & Flag.MULTIPLE_ROOTS
    # one root: P = 1000 Pa at T = 100 K only in the cell 8-16
    rho, _, flags = state(eos, {"P": [1000.0], "T": [100.0]})
    np.testing.assert_allclose(rho, 8.0 * 2.0 ** (np.log(1000 / 800) / np.log(1600 / 800)), rtol=rtol)
    assert not flags[0] & Flag.MULTIPLE_ROOTS


def test_a_target_beyond_the_table_has_no_root():
    eos = Sesame(power_law_table())
    rho, u, flags = state(eos, {"P": [1e9], "T": [200.0]})
    assert np.isnan(rho[0])
    assert np.isnan(u[0])
    assert flags[0] & Flag.NO_ROOT


def test_the_grid_counts_the_crossings_a_brute_force_count_finds():
    rng = np.random.default_rng(4)
    values = np.cumsum(rng.normal(0.2, 1.0, (6, 40)), axis=1)  # wandering lines: many crossings
    x = np.linspace(0.0, 1.0, 40)
    for from_high in (False, True):
        grid = NodeGrid.build(values, x, from_high=from_high)
        line = rng.integers(0, 5, 3000)
        w = rng.uniform(0, 1, 3000)
        v = (1 - w)[:, None] * values[line] + w[:, None] * values[line + 1]
        y = rng.uniform(v.min(axis=1), v.max(axis=1))
        root, _, _, count = grid.roots(line, w, y)
        side = v > y[:, None]
        crossings = (side[:, 1:] != side[:, :-1]).sum(axis=1)
        np.testing.assert_array_equal(np.minimum(count, 2), np.minimum(crossings, 2))
        # the root returned is the first crossing from the search's end, and lies on the line
        k = np.argmax(side[:, 1:] != side[:, :-1], axis=1)
        if from_high:
            k = 38 - np.argmax((side[:, 1:] != side[:, :-1])[:, ::-1], axis=1)
        has = crossings > 0
        assert ((root[has] >= x[k[has]] - 1e-12) & (root[has] <= x[k[has] + 1] + 1e-12)).all()


def test_the_grid_and_the_scan_agree_where_the_root_is_unique(real_table, monkeypatch):
    import eostool

    eos = eostool.material(real_table("swift/ANEOS_iron_S20.txt.gz"))
    rng = np.random.default_rng(7)
    rho = np.exp(rng.uniform(np.log(1e3), np.log(2e4), 3000))
    temp = np.exp(rng.uniform(np.log(300.0), np.log(3e4), 3000))
    u = eos.internal_energy_from_temperature(rho, temp)
    P = eos.pressure(rho, u)
    results = {}
    for use_grid in (True, False):
        if not use_grid:
            monkeypatch.setattr(inverse_grid, "applies", lambda *_: False)
        for pair in (("rho", "P"), ("P", "u"), ("P", "T")):
            given = {"rho": rho, "u": u, "P": P, "T": temp}
            results[use_grid, pair] = state(eos, {k: given[k] for k in pair})
    for pair in (("rho", "P"), ("P", "u"), ("P", "T")):
        grid, scan = results[True, pair], results[False, pair]
        unique = (grid[2] == 0) & (scan[2] == 0)
        assert unique.mean() > 0.5, pair
        # where P is flat to its float32 round-off over a range of the unknown (two-phase plateaus at
        # low P), any point of the range is a root: only well-posed states are compared
        r, e = np.where(unique, scan[0], 1.0), np.where(unique, scan[1], 1.0)
        if "T" in pair:
            sides = [eos.pressure_from_temperature(r * (1 + d), temp) for d in (-1e-3, 1e-3)]
        elif pair == ("rho", "P"):
            sides = [eos.pressure(r, e * (1 + d)) for d in (-1e-3, 1e-3)]
        else:
            sides = [eos.pressure(r * (1 + d), e) for d in (-1e-3, 1e-3)]
        unique &= np.abs(sides[1] - sides[0]) > 1e-4 * P
        assert unique.mean() > 0.5, pair
        # the same root (where P barely depends on the unknown, the round-off of P allows a wider u)
        same = np.isclose(grid[0], scan[0], rtol=1e-3) & np.isclose(grid[1], scan[1], rtol=1e-3)
        assert same[unique].mean() > 0.995, pair
        # met as closely as the scan meets it
        r, e = grid[0][unique], grid[1][unique]
        back = eos.pressure_from_temperature(r, temp[unique]) if "T" in pair else eos.pressure(r, e)
        miss = np.abs(back / P[unique] - 1)
        r, e = scan[0][unique], scan[1][unique]
        back = eos.pressure_from_temperature(r, temp[unique]) if "T" in pair else eos.pressure(r, e)
        miss_scan = np.abs(back / P[unique] - 1)
        assert np.quantile(miss, 0.99) <= max(2 * np.quantile(miss_scan, 0.99), 1e-5), pair
    assert inverse.MULTIPLE_ROOTS == inverse_grid.MULTIPLE_ROOTS == Flag.MULTIPLE_ROOTS


def test_the_isentrope_slope_of_an_exact_table_is_its_closed_form(gas):
    # P = s rho^1.5 along an isentrope of the power-law table: d ln P / d ln rho = 1.5, and P is the
    # two look-ups' own
    rng = np.random.default_rng(4)
    rho = np.exp(rng.uniform(np.log(1.1), np.log(15.0), 400))
    s = np.exp(rng.uniform(np.log(150.0), np.log(750.0), 400)) / np.sqrt(rho)
    P, slope = gas._pressure_along_entropy(rho, s)
    np.testing.assert_array_equal(P, gas.pressure(rho, gas.internal_energy_from_entropy(rho, s)))
    np.testing.assert_allclose(slope, 1.5, rtol=1e-10 if gas.precision == "float64" else 2e-5)


def test_the_isentrope_slope_is_the_derivative_of_the_look_ups(real_table):
    # ANEOS iron in float64: the slope against a centred difference of P(rho, u(rho, s)) a hair
    # either side (inside the point's cells almost everywhere: the interpolant has kinks at nodes)
    import eostool

    eos = eostool.material(real_table("swift/ANEOS_iron_S20.txt.gz"), precision="float64")
    prep = eos.prepared
    rng = np.random.default_rng(6)
    rho = np.exp(rng.uniform(prep.log_rho[1], prep.log_rho[-2], 5000))
    temp = np.exp(rng.uniform(prep.log_T[1], prep.log_T[-2], 5000))
    s = eos.entropy(rho, eos.internal_energy_from_temperature(rho, temp))
    P, slope = eos._pressure_along_entropy(rho, s)
    np.testing.assert_array_equal(P, eos.pressure(rho, eos.internal_energy_from_entropy(rho, s)))
    h = 1e-7
    side = [eos._pressure_along_entropy(rho * np.exp(d), s)[0] for d in (-h, h)]
    with np.errstate(divide="ignore", invalid="ignore"):
        centred = (np.log(side[1]) - np.log(side[0])) / (2 * h)
    usable = np.isfinite(centred) & (P > 1.0)  # beyond the P_tiny floor
    assert usable.sum() > 1500
    close = np.isclose(slope[usable], centred[usable], rtol=1e-4, atol=1e-6)
    assert close.mean() > 0.99, close.mean()


def test_the_polish_of_P_s_mostly_settles_at_its_second_look_up(real_table, monkeypatch):
    # the first step is Newton's on the look-up's own slope: most states need the grid's guess and
    # one more look-up (a secant on the grid's slope needed 2.85 on average)
    import eostool

    eos = eostool.material(real_table("swift/ANEOS_iron_S20.txt.gz"))
    prep = eos.prepared
    rng = np.random.default_rng(2)
    rho = np.exp(rng.uniform(prep.log_rho[1], prep.log_rho[-2], 20_000))
    temp = np.exp(rng.uniform(prep.log_T[1], prep.log_T[-2], 20_000))
    u = eos.internal_energy_from_temperature(rho, temp)
    P, s = eos.pressure(rho, u), eos.entropy(rho, u)
    keep = P > 1.0
    counts = []
    polish = inverse_grid.polish

    def counting(f, index, *args, first=None, **kwargs):
        seen = np.zeros(index.size, int)
        where = {k: i for i, k in enumerate(index)}

        def note(i):
            np.add.at(seen, [where[k] for k in i], 1)

        def f_counted(i, x):
            note(i)
            return f(i, x)

        def first_counted(i, x):
            note(i)
            return first(i, x)

        result = polish(f_counted, index, *args, first=first and first_counted, **kwargs)
        counts.append(seen[result[1]])
        return result

    monkeypatch.setenv("EOSTOOL_KERNELS", "numpy")
    monkeypatch.setattr(inverse_grid, "polish", counting)
    state(eos, {"P": P[keep], "s": s[keep]})
    settled = np.concatenate(counts)
    assert settled.size > 0.95 * keep.sum()
    assert (settled <= 2).mean() > 0.75, (settled <= 2).mean()
    assert settled.mean() < 2.5, settled.mean()


def test_the_noise_scale_is_the_largest_ln_P_of_the_table(gas):
    log_P = np.asarray(gas.prepared.log_P, float)
    assert inverse_grid.noise_scale(gas) == max(1.0, np.abs(log_P[np.isfinite(log_P)]).max())
    # P = rho T of the power-law table peaks at 16 kg/m^3 and 800 K
    np.testing.assert_allclose(inverse_grid.noise_scale(gas), np.log(16.0 * 800.0), rtol=1e-6)


def shaped_table(rho: np.ndarray, rho_shape: np.ndarray) -> SesameTable:
    """P = 100 Pa x rho_shape[i] x (T / 100 K) at density node i: every isotherm (and, as u = CV T is
    the same at every density, every line of constant u) has the shape ``rho_shape`` along rho."""
    temp = np.broadcast_to(T, (rho.size, T.size))
    P = 100.0 * rho_shape[:, None] * (temp / 100.0)
    return SesameTable(rho, T, CV * temp, P, np.ones_like(P), np.ones_like(P), 20250101)


@pytest.fixture
def kernels(monkeypatch):
    """The numpy path (tests/test_kernels_inverse.py runs the same cases compiled, late in the suite,
    once tests/kernel_warmup.py has compiled the kernels on the other core)."""
    monkeypatch.setenv("EOSTOOL_KERNELS", "numpy")
    return "numpy"


@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("pair", [("P", "T"), ("P", "u")])
def test_a_line_that_comes_back_to_the_target_without_crossing_it_has_two_roots(kernels, precision, pair):
    # P along rho = 1, 2, 4, 8, 16 kg/m^3 is 350, 100, 200, 800, 1600 Pa x T / 100 K; at 150 K (between
    # nodes) P = 525 Pa is met where P rises from 300 to 1200 (the highest-density root, returned) and
    # again at rho = 1, where the line touches 525 Pa without crossing it (past the root's segment:
    # not the plateau next to it)
    eos = Sesame(shaped_table(RHO, np.array([3.5, 1.0, 2.0, 8.0, 16.0])), precision=precision)
    rho, u, flags = state(eos, {"P": [525.0], pair[1]: [150.0 if pair[1] == "T" else CV * 150.0]})
    rtol = 1e-12 if precision == "float64" else 2e-6
    np.testing.assert_allclose(rho, 4.0 * 2.0 ** (np.log(350 / 200) / np.log(800 / 200)), rtol=rtol)
    np.testing.assert_allclose(u, CV * 150.0, rtol=rtol)
    assert flags[0] & Flag.MULTIPLE_ROOTS
    assert eos.pressure(np.array([1.0]), u)[0] == pytest.approx(525.0, rel=1e-6)  # the second root


@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("pair", [("P", "T"), ("P", "u")])
def test_a_flat_top_narrower_than_the_scans_spacing_is_several_roots(kernels, precision, pair):
    # 64 densities over 1..1e6 kg/m^3 (0.22 apart in ln rho; the scan samples 0.6 apart); P rises as
    # rho^0.5 to node 60 and stays there to the last node: the look-up's own P on that flat top is
    # met at every density of it, whether or not the grid's line (rounded apart from the look-up's)
    # crosses it
    rho_nodes = np.geomspace(1.0, 1e6, 64)
    shape = np.sqrt(rho_nodes)
    shape[60:] = shape[60]
    eos = Sesame(shaped_table(rho_nodes, shape), precision=precision)
    known = 150.0 if pair[1] == "T" else CV * 150.0  # between the T nodes
    inside = np.geomspace(rho_nodes[60] * 1.01, rho_nodes[-1] * 0.99, 7)
    P = eos.pressure(inside, np.full(inside.size, CV * 150.0))
    rho, u, flags = state(eos, {"P": P, pair[1]: np.full(P.size, known)})
    assert (flags & Flag.MULTIPLE_ROOTS).all(), flags
    assert ((rho >= rho_nodes[60] * (1 - 1e-5)) & (rho <= rho_nodes[-1] * (1 + 1e-5))).all(), rho
    np.testing.assert_allclose(eos.pressure(rho, u), P, rtol=1e-6)


@pytest.mark.parametrize("pair", [("P", "u"), ("P", "s")])
def test_the_grid_error_bounds_the_look_up_between_its_lines(real_table, pair):
    # at a density node the look-up between two of the grid's lines of u (or s) strays from the
    # grid's straight line by at most the error the grid keeps there (plus the look-up's round-off)
    import eostool

    eos = eostool.material(real_table("swift/ANEOS_iron_S20.txt.gz"))
    grid = inverse_grid.grid_of(eos, pair)
    rng = np.random.default_rng(8)
    cell = rng.integers(0, grid.values.shape[0] - 1, 20_000)
    node = rng.integers(0, grid.values.shape[1], 20_000)
    t = rng.uniform(0.0, 1.0, 20_000)
    samples = inverse_grid._s_samples(eos) if pair == ("P", "s") else inverse_grid._u_samples(eos)
    known = np.exp(samples[cell] + t * (samples[cell + 1] - samples[cell]))
    rho = grid.unknown[node]
    u = eos.internal_energy_from_entropy(rho, known) if pair == ("P", "s") else known
    with np.errstate(divide="ignore"):
        got = np.log(eos.pressure(rho, u))
    low, high = grid.values[cell, node].astype(float), grid.values[cell + 1, node].astype(float)
    line = low + t * (high - low)
    real = (np.abs(low) < inverse_grid.STAND_IN) & (np.abs(high) < inverse_grid.STAND_IN) & np.isfinite(got)
    # inside the row's T nodes (beyond its last one the look-up extrapolates, which is not bounded)
    rows = np.asarray(eos.prepared.log_s if pair == ("P", "s") else eos.prepared.log_u, float)
    row = eos.prepared.rho.size - 1 - node  # the grid's nodes run from the highest density
    with np.errstate(invalid="ignore"):
        real &= np.log(known) <= np.nanmax(rows[row], axis=1)
    assert real.mean() > 0.9
    allowed = grid.error[cell, node] + 64 * 2.0**-23 * np.maximum(inverse_grid.noise_scale(eos), np.abs(got))
    inside = np.abs(got - line) <= allowed
    assert inside[real].mean() > 0.999, inside[real].mean()
    assert (grid.error > 0).mean() < 0.25  # most cells hold no T node of their row: exact there
    assert np.quantile(np.abs(got - line)[real], 0.999) > 1e-4  # where it is not, it matters


@pytest.mark.parametrize("pair", [("P", "u"), ("P", "s")])
def test_a_look_up_that_comes_back_to_the_target_past_the_answer_is_flagged(real_table, pair):
    # brute force on ANEOS iron: the look-up at every density node past the answer's segment; where
    # it comes back across the target or to within the plateau's ulps of it, the answer is not the
    # only root, and the solve must say so (it looks at the nodes the grid's error cannot rule out)
    import eostool

    eos = eostool.material(real_table("swift/ANEOS_iron_S20.txt.gz"))
    prep = eos.prepared
    rng = np.random.default_rng(9)
    rho = np.exp(rng.uniform(prep.log_rho[1], prep.log_rho[-2], 6000))
    temp = np.exp(rng.uniform(np.log(1500.0), np.log(4000.0), 6000))  # about the dome
    u = eos.internal_energy_from_temperature(rho, temp)
    P = eos.pressure(rho, u)
    keep = P > 1.0
    rho, u, P = rho[keep], u[keep], P[keep]
    known = eos.entropy(rho, u) if pair == ("P", "s") else u
    got_rho, _, flags = state(eos, {"P": P, pair[1]: known})
    nodes = np.asarray(prep.rho, float)
    y = np.log(P)
    tol = inverse_grid.PLATEAU_ULPS * 2.0**-23 * np.maximum(1.0, np.abs(y))
    back = np.zeros(P.size, bool)
    solved = np.isfinite(got_rho)
    for k in np.flatnonzero(solved):
        below = nodes[nodes < got_rho[k]]  # the answer's segment ends at the last of them
        if below.size < 2:
            continue
        given = np.full(below.size, known[k])
        u_k = eos.internal_energy_from_entropy(below, given) if pair == ("P", "s") else given
        with np.errstate(divide="ignore", invalid="ignore"):
            gap = np.log(eos.pressure(below, u_k)) - y[k]
        far = np.sign(gap[-1]) if abs(gap[-1]) > tol[k] else 0.0  # the side just past the answer
        back[k] = far != 0.0 and (far * gap[:-1] <= tol[k]).any()
    multiple = (flags & Flag.MULTIPLE_ROOTS) != 0
    assert back.sum() > 20, back.sum()  # the dome gives plenty
    assert multiple[back].mean() > 0.9, (back.sum(), multiple[back].mean())


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_a_target_met_before_the_crossing_is_the_root_returned(kernels, precision):
    # P along T (every density) is 500, 100, 300, 900 Pa x rho: at rho = 1 kg/m^3, P = 500 Pa is met
    # at the lowest u, 1e5 J/kg (the first T node), then P falls away and crosses 500 Pa again
    # between 2e5 and 4e5 J/kg; the lowest-u root is the touch at the table's edge, and there are two
    temp = np.broadcast_to(T, (RHO.size, T.size))
    P = RHO[:, None] * np.array([500.0, 100.0, 300.0, 900.0])[None, :]
    table = SesameTable(RHO, T, CV * temp, P, np.ones_like(P), np.ones_like(P), 20250101)
    eos = Sesame(table, precision=precision)
    _, u, flags = state(eos, {"rho": [1.0], "P": [500.0]})
    np.testing.assert_allclose(u, CV * 100.0, rtol=1e-12 if precision == "float64" else 2e-6)
    assert flags[0] & Flag.MULTIPLE_ROOTS
