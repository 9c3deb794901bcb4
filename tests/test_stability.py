"""Hugoniot rows no single steady shock reaches (U_s < c_0, or below an earlier row's U_s): the rule on
hand-made numbers, closed-form models, constructed cases, and the real iron tables."""

from __future__ import annotations

import numpy as np
import pytest

import eostool
from eostool.eos.base import Flag
from eostool.eos.ideal_gas import IdealGas
from eostool.eos.sesame import Sesame
from eostool.eos.tillotson import PARAMS
from eostool.model import SesameTable
from eostool.shock import hugoniot
from eostool.shock.curve import render_curve
from eostool.shock.stability import RELATIVE_TOLERANCE, ShockFlag, describe, not_single_shock
from tests.conftest import real_table_path

NSS = int(ShockFlag.NOT_SINGLE_SHOCK)


# --- the rule on numbers ---------------------------------------------------------------------------------
def test_rows_below_c0_or_below_an_earlier_shock_speed_fail():
    rho = np.arange(1.0, 9.0)
    U_s = np.array([90.0, 99.0, 101.0, 120.0, 110.0, 117.0, 118.0, 125.0])
    flags = np.zeros(8, np.int64)
    # c0 = 100: row 0 (10 % below) fails, row 1 (1 % below) is within the tolerance; rows 4 and 5 are
    # more than 2 % below row 3's 120 (bar 117.6), row 6 (118) is within it
    expected = [True, False, False, False, True, True, False, False]
    np.testing.assert_array_equal(not_single_shock(rho, U_s, 100.0, flags), expected)
    order = np.array([3, 0, 7, 5, 1, 6, 2, 4])  # rows in any order: the rule follows density
    shuffled = not_single_shock(rho[order], U_s[order], 100.0, flags)
    np.testing.assert_array_equal(shuffled, np.array(expected)[order])


def test_rows_not_of_the_model_neither_pass_nor_set_the_bar():
    rho = np.arange(1.0, 5.0)
    U_s = np.array([500.0, np.nan, 100.0, 101.0])
    flags = np.array([int(Flag.FLOOR), int(Flag.NO_ROOT), 0, 0])
    # the floor row's 500 m/s does not make the later rows fail; without a c0 only U_s order counts
    np.testing.assert_array_equal(not_single_shock(rho, U_s, np.nan, flags), [False, False, False, False])
    # a floor row is still judged against c0: the floors of no-tension tables are slower than sound
    np.testing.assert_array_equal(not_single_shock(rho, U_s, 200.0, flags), [False, False, True, True])


def test_the_flag_is_named_in_plain_words_beside_the_lookup_flags():
    assert describe(NSS | int(Flag.FLOOR), "T") == "floor|not_single_shock"
    assert describe(int(Flag.Y_ABOVE), "T") == "T_above"
    assert NSS > max(int(f) for f in Flag)  # clear of every look-up flag


# --- closed forms: nothing flagged, and the weak-shock limit U_s -> c0 itself passes ---------------------
@pytest.mark.parametrize("gamma", [1.1, 1.4, 5.0 / 3.0])
def test_ideal_gas_rows_all_pass_down_to_the_weak_shock_limit(gamma):
    gas = IdealGas(gamma)
    curve = hugoniot(gas, rho0=1.2, u0=2e5, rho_max=1.001 * 1.2, n=20)
    c0 = np.sqrt(gamma * (gamma - 1) * 2e5)  # closed form
    assert curve.initial["c"] == pytest.approx(c0, rel=1e-12)
    assert curve.U_s[0] == pytest.approx(c0, rel=1e-3)  # the weak-shock limit
    assert curve.single_shock.all()
    assert not curve.flagged.any()


@pytest.mark.parametrize("name", sorted(PARAMS))
def test_tillotson_rows_all_pass_from_the_sound_speed_on(name):
    p = PARAMS[name]
    curve = hugoniot(eostool.material(name), rho0=p.rho_0, u0=0.0, rho_max=3 * p.rho_0, n=200)
    assert curve.initial["c"] == pytest.approx(np.sqrt(p.A / p.rho_0), rel=1e-6)  # c^2 = A / rho_0 at u = 0
    assert curve.initial["c"] <= curve.U_s[0] < 1.05 * curve.initial["c"]  # the first row, 0.5 % above rho_0
    assert curve.single_shock.all()


# --- constructed cases -------------------------------------------------------------------------------------
class LoudGas(IdealGas):
    """An ideal gas whose sound speed is 1.5 times its own: a start state faster than its weak shocks."""

    def sound_speed(self, rho, u):
        return 1.5 * np.asarray(super().sound_speed(rho, u))


def ideal_shock_speed(gamma: float, P0: float, rho0: float, x: np.ndarray) -> np.ndarray:
    """U_s (m/s) of the ideal gas at compression x = rho/rho0: P from the closed-form Hugoniot
    P/P0 = ((g+1) x - (g-1)) / ((g+1) - (g-1) x), U_s^2 = (P - P0) / (rho0 (1 - 1/x))."""
    P = P0 * ((gamma + 1) * x - (gamma - 1)) / ((gamma + 1) - (gamma - 1) * x)
    return np.sqrt((P - P0) / (rho0 * (1 - 1 / x)))


def test_a_start_state_faster_than_the_shock_flags_the_weak_rows_only():
    gamma, rho0, u0 = 1.4, 1.0, 1e5
    gas = LoudGas(gamma)
    curve = hugoniot(gas, rho0=rho0, u0=u0, rho_max=4.0, n=200)
    P0 = (gamma - 1) * rho0 * u0
    bar = (1 - RELATIVE_TOLERANCE) * 1.5 * np.sqrt(gamma * (gamma - 1) * u0)
    U_s = ideal_shock_speed(gamma, P0, rho0, curve.rho / rho0)
    np.testing.assert_allclose(curve.U_s, U_s, rtol=1e-9)
    expected = U_s < bar  # monotonic U_s: only c0 can make rows fail
    assert 20 < expected.sum() < 180
    np.testing.assert_array_equal(~curve.single_shock, expected)
    assert (curve.flags[expected] == NSS).all()
    assert "not_single_shock" in render_curve(curve, "csv").splitlines()[1]


def kinked_table(rho0: float, K: float, x1: float, Ks: float, x2: float, K3: float) -> tuple[Sesame, object]:
    """A (rho, T) table with P(rho) = K (x - 1) up to x1 = rho/rho0, then the soft slope Ks (a mixed
    phase) up to x2, then the stiff K3; P independent of T, u = 1000 T, c^2 = dP/drho."""

    def pressure(x):
        return np.where(
            x <= x1,
            K * (x - 1),
            np.where(x <= x2, K * (x1 - 1) + Ks * (x - x1), K * (x1 - 1) + Ks * (x2 - x1) + K3 * (x - x2)),
        )

    rho = rho0 * np.linspace(0.9, 2.0, 2201)
    T = np.geomspace(1.0, 1e8, 400)
    P = np.repeat(np.maximum(pressure(rho / rho0), 1.0)[:, None], T.size, axis=1)
    slope = np.where(rho / rho0 <= x1, K, np.where(rho / rho0 <= x2, Ks, K3)) / rho0
    c = np.repeat(np.sqrt(slope)[:, None], T.size, axis=1)
    u = np.repeat(1000.0 * T[None, :], rho.size, axis=0)
    s = np.repeat(1000.0 * np.log(T)[None, :], rho.size, axis=0)
    table = SesameTable(rho, T, u=u, P=P, c=c, s=s, version_date=20240101, material="kinked")
    return Sesame(table), pressure


def test_a_phase_transition_splits_the_wave_from_the_kink_until_the_shock_overtakes_it():
    rho0, K, x1, Ks, x2, K3 = 1000.0, 1e11, 1.1, 1e9, 1.3, 1e12
    eos, pressure = kinked_table(rho0, K, x1, Ks, x2, K3)
    curve = hugoniot(eos, rho0=rho0, T0=300.0, rho_max=1.9 * rho0, n=400)
    x = curve.rho / rho0
    near = x < 1.01  # log interpolation from the 1 Pa nodes below rho0 (P <= 0 there) is off at first
    np.testing.assert_allclose(curve.P[~near], pressure(x[~near]), rtol=1e-3)
    # closed form: U_s^2 = P x / (rho0 (x - 1)); the first wave's U_s at x1, and where the stiff
    # branch's U_s climbs back to (1 - tolerance) of it, found on a fine grid of the closed form
    U_1 = np.sqrt(K * x1 / rho0)
    fine = np.linspace(x2, 1.9, 200_001)
    U_fine = np.sqrt(pressure(fine) * fine / (rho0 * (fine - 1)))
    x_star = fine[np.argmax(U_fine >= (1 - RELATIVE_TOLERANCE) * U_1)]
    assert 1.3 < x_star < 1.5
    split = ~curve.single_shock
    margin = 0.005
    assert not split[x < x1].any()  # the first wave itself: U_s rises from c0 = sqrt(K / rho0)
    assert split[(x > x1 + 0.01) & (x < x_star - margin)].all()  # the Rayleigh line cuts the kink
    assert not split[x > x_star + margin].any()  # overdriven: one shock again
    assert curve.U_s[0] == pytest.approx(np.sqrt(K / rho0), rel=RELATIVE_TOLERANCE)


# --- the real iron tables --------------------------------------------------------------------------------
def test_aneos_iron_from_7850_flags_the_crush_up_slower_than_sound_and_nothing_after():
    path = real_table_path("swift/ANEOS_iron_S20.txt.gz")
    iron = eostool.material("ANEOS_iron", table=path, precision="float64")
    curve = hugoniot(iron, rho0=7850, T0=298, P_max=5e11, n=300)
    c0 = curve.initial["c"]
    # the start state is in the table's no-tension region: P at its 1e-21 Pa placeholder, and the
    # model's own sound speed there (its c column), about 4.2 km/s
    assert curve.initial["P"] < 1e-10
    assert 4000 < c0 < 4400
    split = ~curve.single_shock
    last = int(np.flatnonzero(split).max())
    assert split[: last + 1].all()  # the first rows, and only those
    assert (curve.U_s[split] < (1 - RELATIVE_TOLERANCE) * c0).all()
    assert 5e9 < curve.P[last] < 1.2e10  # U_s reaches c0 near 10 GPa
    after = curve.U_s[last + 1 :]
    assert (after >= (1 - RELATIVE_TOLERANCE) * c0).all()
    # this ANEOS model has no alpha-epsilon transition: U_s rises all the way to 500 GPa
    assert (np.diff(after) > 0).all()


def test_sesame_iron_splits_at_the_alpha_epsilon_transition_near_13_gpa():
    path = real_table_path("swift/SESAME_iron_2140.txt")
    iron = eostool.material("SESAME_iron", table=path, precision="float64")
    curve = hugoniot(iron, rho0=7850, T0=298, P_max=1e11, n=400)
    split = ~curve.single_shock
    peak = int(np.argmax(np.where(curve.rho < 8600, curve.U_s, 0)))  # the first wave: U_s's maximum
    assert 12e9 < curve.P[peak] < 15e9  # Barker & Hollenbach (1974): the transition at 13 GPa
    two_wave = np.flatnonzero((np.arange(len(curve)) > peak) & split)
    first, end = int(two_wave.min()), int(two_wave.max())
    assert curve.P[first] < 14.5e9  # just past the peak, within the tolerance of its U_s
    assert split[first : end + 1].all()  # one run of split rows
    assert 25e9 < curve.P[end] < 35e9  # the second shock overtakes the first near 30 GPa
    assert curve.single_shock[end + 1 :].all()
