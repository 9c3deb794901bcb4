"""Isentropes through the liquid-vapour dome: constant entropy on the lever rule down to P_min, a
vapour_fraction on every row, and a flagged last row where a path cannot reach P_min."""

from __future__ import annotations

import numpy as np
import pytest

import eostool
from eostool.eos.base import Flag
from eostool.eos.sesame import Sesame
from eostool.shock import isentrope
from tests.vdw_fluid import VdW, vdw_grid, vdw_table

FLUID = VdW()


def assert_ends_at_P_min_or_flagged(curve, P_min, rel=2e-3):
    """Every isentrope here: its last row is at P_min, or carries PATH_END (and lies above P_min)."""
    if curve.flags[-1] & Flag.PATH_END:
        assert curve.P[-1] > P_min
    else:
        assert curve.P[-1] == pytest.approx(P_min, rel=rel)
    fraction = curve.columns["vapour_fraction"]
    assert np.all((fraction >= 0) & (fraction <= 1))


@pytest.fixture(scope="module")
def vdw_eos():
    return Sesame(vdw_table(FLUID, *vdw_grid(FLUID, 200, 120)))


@pytest.fixture(scope="module")
def forsterite():
    from tests.conftest import real_table_path

    return eostool.material("ANEOS_forsterite", real_table_path("swift/ANEOS_forsterite_S19.txt.gz"))


def saturation_temperature(P):
    """T (K) of the exact vdW binodal at P_sat = P, by bisection."""
    lo, hi = 0.3 * FLUID.T_c, 0.999999 * FLUID.T_c
    for _ in range(45):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if FLUID.binodal(mid)[0] < P else (lo, mid)
    return 0.5 * (lo + hi)


def test_vdw_isentrope_through_the_dome_ends_on_the_entropy_lever_rule(vdw_eos):
    T0 = 1.3 * FLUID.T_c
    rho0 = 2.0 * FLUID.rho_c  # x = 0.52 at P_min, by the exact binodal
    P_min = FLUID.binodal(0.7 * FLUID.T_c)[0]
    curve = isentrope(vdw_eos, rho=rho0, T=T0, P_min=P_min, n=40)
    assert_ends_at_P_min_or_flagged(curve, P_min)
    assert not curve.flags[-1] & Flag.PATH_END
    s0 = FLUID.entropy(rho0, T0)
    T_sat = saturation_temperature(P_min)
    _, rho_l, rho_v = FLUID.binodal(T_sat)
    x_exact = (s0 - FLUID.entropy(rho_l, T_sat)) / (FLUID.entropy(rho_v, T_sat) - FLUID.entropy(rho_l, T_sat))
    assert 0.05 < x_exact < 0.95  # the path does cross into the dome
    assert curve.columns["vapour_fraction"][-1] == pytest.approx(x_exact, abs=0.01)
    assert curve.T[-1] == pytest.approx(T_sat, rel=0.005)
    inside = curve.columns["vapour_fraction"] > 0
    assert inside.sum() > 3  # rows in the dome, each at its own saturation temperature
    step = max(1, int(inside.sum()) // 3)
    for T, P in zip(curve.T[inside][::step], curve.P[inside][::step], strict=True):
        assert T == pytest.approx(saturation_temperature(P), rel=0.005)


def test_readme_release_of_forsterite_reaches_one_bar_condensed(forsterite):
    eos = forsterite
    curve = isentrope(eos, rho=5160, T=2341, P_min=1e5)
    assert_ends_at_P_min_or_flagged(curve, 1e5)
    # only the last rows, at ~1 bar on the condensed edge of the dome, are flagged: their cells
    # reach across the edge (at 1 bar a condensed state is within 1e-6 of its bulk modulus of P = 0)
    flagged = np.nonzero(curve.flagged)[0]
    assert all(curve.flags[k] == Flag.PHASE_EDGE for k in flagged)
    assert (curve.P[flagged] < 1e8).all()
    assert np.all(curve.columns["vapour_fraction"] == 0)  # s0 < s_liquid at 1 bar: all condensed
    assert curve.rho[-1] > 3000


def test_hot_forsterite_release_vapour_fraction_is_the_entropy_lever_rule(forsterite):
    eos = forsterite
    curve = isentrope(eos, rho=5160, T=15000, P_min=1e5, n=30)
    assert_ends_at_P_min_or_flagged(curve, 1e5)
    lever = eos.phase_structure().release_vapour_fraction(curve.initial["s"], 1e5)
    assert curve.columns["vapour_fraction"][-1] == pytest.approx(lever, abs=0.01)
    assert 0.2 < lever < 0.6


def test_a_path_that_cannot_reach_P_min_ends_flagged_not_in_error(forsterite):
    eos = forsterite
    curve = isentrope(eos, rho=5160, T=2341, P_min=1e-30, n=20)  # below the table's floor
    assert_ends_at_P_min_or_flagged(curve, 1e-30)
    assert curve.flags[-1] & Flag.PATH_END
    assert not (curve.flags[:-1] & Flag.PATH_END).any()
    assert "path_end" in curve.flag_names()[-1]


def test_plot_hugoniot_release_through_the_dome_is_drawn_to_one_bar(forsterite):
    from eostool.plot.hugoniot import Material, hugoniot_plot

    eos = forsterite
    fig = hugoniot_plot([Material(eos, 3220.0, T0=298.0)], P_max=4.5e11, n=4, release=[4e11])
    ax_T = fig.axes[2]
    releases = [line for line in ax_T.lines if line.get_linestyle() == "--" and len(line.get_xdata()) > 2]
    (drawn,) = releases
    P = np.asarray(drawn.get_xdata(), dtype=float)
    # one unbroken dashed line from the shocked state down to the release pressure, 1 bar
    assert np.all(np.isfinite(P))
    assert P[-1] == pytest.approx(1e5, rel=2e-3)
    assert np.all(np.diff(P) < 0)
