"""The HM80 evaluation core against SWIFT's reference numbers and hand-derived small tables."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eostool.eos.base import Flag
from eostool.eos.hm80 import BLOCK, HM80, HYDRO_GAMMA
from eostool.errors import FormatError, InputError, MaterialError
from eostool.formats import hm80 as hm80_format
from eostool.model import HM80Table


def make_table(P, T=None, log_rho=(0.0, 2.0), log_u=(0.0, 1.0)) -> HM80Table:
    """A small table with the given P block (rows: ln rho nodes, columns: ln u nodes)."""
    P = np.asarray(P, dtype=np.float64)
    T = np.ones_like(P) if T is None else np.asarray(T, dtype=np.float64)
    return HM80Table(
        log_rho_min=log_rho[0],
        log_rho_max=log_rho[1],
        log_u_min=log_u[0],
        log_u_max=log_u[1],
        P=P,
        T=T,
        version_date=20230710,
    )


# --- SWIFT's reference number -------------------------------------------------------------------


def test_ice_reproduces_swift_reference(real_table):
    table = hm80_format.read(real_table("swift/HM80_ice.txt"))
    ice = HM80(table, "HM80_ice")
    rho, u = 719.692017, 523424.969
    assert ice.pressure(rho, u) == pytest.approx(1.922672e9, rel=2e-5)
    assert ice.sound_speed(rho, u) == pytest.approx(1667.02319, rel=2e-5)


@pytest.mark.parametrize("name", ["HM80_HHe", "HM80_ice", "HM80_rock"])
def test_real_table_pressure_at_nodes_is_the_tabulated_value(real_table, name):
    table = hm80_format.read(real_table(f"swift/{name}.txt"))
    eos = HM80(table, name)
    i = np.arange(1, table.num_rho - 1, 7)
    j = np.arange(1, table.num_u - 1, 5)
    rho = np.exp(table.log_rho[i])[:, None]
    u = np.exp(table.log_u[j])[None, :]
    np.testing.assert_allclose(eos.pressure(rho, u), table.P[np.ix_(i, j)], rtol=1e-9)


# --- P(rho, u): the interpolation, clamping and extrapolation rules -------------------------------


def test_power_law_pressure_is_reproduced_inside_and_outside_the_grid():
    # ln P = ln 1e5 + 2 ln rho + 0.5 ln u is linear in (ln rho, ln u), so SWIFT's bilinear
    # interpolation and its edge-cell extrapolation reproduce P = 1e5 rho^2 u^0.5 everywhere.
    log_rho = np.linspace(1.0, 5.0, 5)
    log_u = np.linspace(8.0, 12.0, 9)
    P = 1e5 * np.exp(2 * log_rho)[:, None] * np.exp(0.5 * log_u)[None, :]
    eos = HM80(make_table(P, log_rho=(1.0, 5.0), log_u=(8.0, 12.0)), "HM80_rock")
    rho = np.array([3.3, np.e, 40.0, 148.4, 0.5, 500.0, 20.0, 20.0])
    u = np.array([4e3, 5e4, 1.5e5, 1e5, 1e4, 1e4, 1e2, 1e7])
    np.testing.assert_allclose(eos.pressure(rho, u), 1e5 * rho**2 * u**0.5, rtol=1e-12)


def test_cross_term_is_interpolated_bilinearly_in_logs():
    # ln P at the nodes of the 2 x 2 grid (ln rho, ln u in {0, 1}): 0, 1, 2, 5. At the cell centre
    # the bilinear value is the mean, 2; at (a, b) = (0.25, 0.75) it is
    # 0.75 * (0.25 * 0 + 0.75 * 1) + 0.25 * (0.25 * 2 + 0.75 * 5) = 1.625.
    P = np.exp([[0.0, 1.0], [2.0, 5.0]])
    eos = HM80(make_table(P, log_rho=(0.0, 1.0), log_u=(0.0, 1.0)), "HM80_ice")
    assert eos.pressure(math.exp(0.5), math.exp(0.5)) == pytest.approx(math.exp(2.0), rel=1e-13)
    assert eos.pressure(math.exp(0.25), math.exp(0.75)) == pytest.approx(math.exp(1.625), rel=1e-13)


def test_outside_the_grid_extrapolates_from_the_edge_cell_not_the_whole_grid():
    # ln P = 0, 1, 3 at ln rho = 0, 1, 2 (a kink at the middle node), independent of u.
    P = np.exp(np.array([[0.0, 0.0], [1.0, 1.0], [3.0, 3.0]]))
    eos = HM80(make_table(P, log_rho=(0.0, 2.0), log_u=(0.0, 1.0)), "HM80_ice")
    u = math.exp(0.5)
    # above: edge cell [1, 2] has slope 2, so ln P(3) = 3 + 2 = 5; below: slope 1, ln P(-1) = -1
    assert eos.pressure(math.exp(3.0), u) == pytest.approx(math.exp(5.0), rel=1e-12)
    assert eos.pressure(math.exp(-1.0), u) == pytest.approx(math.exp(-1.0), rel=1e-12)
    assert eos.pressure(math.exp(1.5), u) == pytest.approx(math.exp(2.0), rel=1e-12)
    # the top node itself sits at the far end of the clamped last cell
    assert eos.pressure(math.exp(2.0), u) == pytest.approx(math.exp(3.0), rel=1e-12)


def test_u_outside_the_grid_extrapolates_from_the_edge_cell():
    # ln P = 0, 2, 3 at ln u = 0, 1, 2 (independent of rho)
    P = np.exp(np.array([[0.0, 2.0, 3.0], [0.0, 2.0, 3.0]]))
    eos = HM80(make_table(P, log_rho=(0.0, 1.0), log_u=(0.0, 2.0)), "HM80_ice")
    rho = math.exp(0.5)
    assert eos.pressure(rho, math.exp(4.0)) == pytest.approx(math.exp(5.0), rel=1e-12)
    assert eos.pressure(rho, math.exp(-0.5)) == pytest.approx(math.exp(-1.0), rel=1e-12)


@pytest.mark.parametrize("u", [0.0, -1.0, -1e9])
def test_pressure_is_zero_for_non_positive_u(u):
    eos = HM80(make_table(np.full((3, 2), 1e9)), "HM80_ice")
    assert eos.pressure([1.0, 5.0, 1e6], u).tolist() == [0.0, 0.0, 0.0]


def test_zero_table_pressure_follows_ieee_log_arithmetic_as_swift():
    # ln 0 = -inf. Inside a cell touching the zero with positive weight, ln P = -inf and P = 0;
    # at a node where the zero corner has weight exactly 0, 0 * -inf = NaN, as in SWIFT's C code.
    P = np.array([[1e5, 1e5], [1e5, 0.0]])
    eos = HM80(make_table(P, log_rho=(0.0, 1.0), log_u=(0.0, 1.0)), "HM80_ice")
    assert eos.pressure(math.exp(0.5), math.exp(0.5)) == 0.0
    assert math.isnan(eos.pressure(1.0, 1.0))


def test_negative_table_pressure_gives_nan_in_the_cells_that_touch_it():
    P = np.array([[1e5, 1e5, 1e5], [1e5, 1e5, 1e5], [1e5, 1e5, -1.0]])
    eos = HM80(make_table(P, log_rho=(0.0, 2.0), log_u=(0.0, 2.0)), "HM80_ice")
    assert math.isnan(eos.pressure(math.exp(1.5), math.exp(1.5)))
    assert eos.pressure(math.exp(0.5), math.exp(0.5)) == pytest.approx(1e5, rel=1e-12)


def test_non_positive_density_gives_nan():
    eos = HM80(make_table(np.full((3, 2), 1e9)), "HM80_ice")
    assert np.isnan(eos.pressure([0.0, -1.0], 1e3)).all()


# --- sound speed --------------------------------------------------------------------------------


@pytest.mark.parametrize(("name", "bulk_modulus"), [("HM80_ice", 2.0e9), ("HM80_rock", 3.49e10)])
def test_ice_and_rock_sound_speed_is_sqrt_bulk_modulus_over_rho_for_any_u(name, bulk_modulus):
    eos = HM80(make_table(np.full((3, 2), 1e9)), name)
    rho = np.array([1.0, 1000.0, 5000.0, 1e6])
    for u in (-5.0, 0.0, 1.0, 1e12):
        np.testing.assert_allclose(eos.sound_speed(rho, u), np.sqrt(bulk_modulus / rho), rtol=1e-15)


def test_hhe_sound_speed_is_ideal_gas_with_the_table_pressure():
    eos = HM80(make_table(np.full((3, 2), 4.0e5)), "HM80_HHe")
    rho = np.array([1.0, 3.0, 7.0])
    expected = np.sqrt(5.0 / 3.0 * 4.0e5 / rho)
    np.testing.assert_allclose(eos.sound_speed(rho, 2.0), expected, rtol=1e-13)
    assert HYDRO_GAMMA == 5.0 / 3.0


def test_hhe_sound_speed_uses_gamma_given():
    eos = HM80(make_table(np.full((3, 2), 4.0e5)), "HM80_HHe", gamma=1.4)
    assert eos.sound_speed(2.0, 2.0) == pytest.approx(math.sqrt(1.4 * 4.0e5 / 2.0), rel=1e-13)


def test_hhe_sound_speed_floor_applies_only_when_pressure_is_zero():
    # SWIFT replaces c only where sqrt(gamma P / rho) <= 0, i.e. P = 0; 10 Pa < 1e3 Pa is kept.
    low = HM80(make_table(np.full((3, 2), 10.0)), "HM80_HHe")
    assert low.sound_speed(2.0, 2.0) == pytest.approx(math.sqrt(5 / 3 * 10.0 / 2.0), rel=1e-13)
    floor = math.sqrt(5 / 3 * 1e3 / 2.0)
    assert low.sound_speed(2.0, 0.0) == pytest.approx(floor, rel=1e-15)
    assert low.sound_speed(2.0, -3.0) == pytest.approx(floor, rel=1e-15)
    zero = HM80(make_table(np.zeros((3, 2))), "HM80_HHe")
    assert zero.sound_speed(2.0, 2.0) == pytest.approx(floor, rel=1e-15)


# --- temperature (eostool's rule: bilinear in T on SWIFT's cells) ---------------------------------


def test_temperature_is_bilinear_in_T_on_the_log_grid():
    # T = 100 + 10 i + j at node (i, j): linear in the node indices, so linear in (ln rho, ln u).
    i, j = np.meshgrid(np.arange(3), np.arange(4), indexing="ij")
    T = 100.0 + 10.0 * i + j
    eos = HM80(make_table(np.ones((3, 4)), T, log_rho=(0.0, 2.0), log_u=(0.0, 3.0)), "HM80_ice")
    assert eos.temperature(math.exp(0.5), math.exp(2.25)) == pytest.approx(107.25, rel=1e-13)
    # extrapolated from the edge cells: ln rho = 3, ln u = 4
    assert eos.temperature(math.exp(3.0), math.exp(4.0)) == pytest.approx(134.0, rel=1e-13)


def test_temperature_handles_zero_entries_and_is_floored_at_zero():
    T = np.array([[0.0, 100.0], [0.0, 100.0]])
    eos = HM80(make_table(np.ones((2, 2)), T, log_rho=(0.0, 1.0), log_u=(0.0, 1.0)), "HM80_ice")
    assert eos.temperature(math.exp(0.5), math.exp(0.25)) == pytest.approx(25.0, rel=1e-13)
    assert eos.temperature(math.exp(0.5), math.exp(-1.0)) == 0.0  # -100 before the floor
    assert eos.temperature(math.exp(0.5), 0.0) == 0.0


# --- flags --------------------------------------------------------------------------------------


def test_flags_name_the_rule_that_fixed_each_point():
    eos = HM80(make_table(np.full((3, 2), 1e9), log_rho=(0.0, 2.0), log_u=(0.0, 1.0)), "HM80_ice")
    e = math.e
    rho = np.array([e, e**-1, e**3, e, e, e**3, e])
    u = np.array([e**0.5, e**0.5, e**0.5, e**-1, e**2, e**2, 0.0])
    expected = [
        0,
        Flag.RHO_BELOW,
        Flag.RHO_ABOVE,
        Flag.Y_BELOW,
        Flag.Y_ABOVE,
        Flag.RHO_ABOVE | Flag.Y_ABOVE,
        Flag.FLOOR,
    ]
    assert eos.flags(rho, u).tolist() == [int(f) for f in expected]
    assert eos.flags(e, e**0.5) == 0
    assert isinstance(eos.flags(e, 0.0), int)


def test_hhe_flags_the_sound_speed_floor():
    P = np.array([[1e5, 1e5], [1e5, 0.0]])
    eos = HM80(make_table(P, log_rho=(0.0, 1.0), log_u=(0.0, 1.0)), "HM80_HHe")
    assert eos.flags(math.exp(0.75), math.exp(0.75)) == Flag.FLOOR
    assert eos.flags(math.exp(0.1), math.exp(0.1)) == Flag.FLOOR  # still touches the zero corner
    full = HM80(make_table(np.full((2, 2), 1e5), log_rho=(0.0, 1.0), log_u=(0.0, 1.0)), "HM80_HHe")
    assert full.flags(math.exp(0.5), math.exp(0.5)) == 0


# --- the array interface ------------------------------------------------------------------------


def test_scalars_give_floats_and_arrays_broadcast():
    P = 1e5 * np.exp(np.linspace(0, 2, 3))[:, None] * np.ones((1, 2))
    eos = HM80(make_table(P), "HM80_HHe")
    assert isinstance(eos.pressure(2.0, 1.5), float)
    assert isinstance(eos.sound_speed(2.0, 1.5), float)
    assert isinstance(eos.temperature(2.0, 1.5), float)
    rho = np.array([[1.0], [2.0], [3.0]])
    u = np.array([1.1, 1.2, 1.3, 1.4])
    for method in (eos.pressure, eos.sound_speed, eos.temperature, eos.flags):
        assert method(rho, u).shape == (3, 4)
    np.testing.assert_allclose(eos.pressure(rho, u)[:, 0], 1e5 * rho[:, 0], rtol=1e-12)


def test_large_inputs_evaluated_in_blocks_match_pointwise_values():
    rng = np.random.default_rng(7)
    P = np.exp(rng.uniform(10, 20, (6, 5)))
    T = rng.uniform(0, 1e4, (6, 5))
    eos = HM80(make_table(P, T, log_rho=(0.0, 5.0), log_u=(1.0, 9.0)), "HM80_HHe")
    n = 2 * BLOCK + 123
    rho = np.exp(rng.uniform(-1, 6, n))
    u = np.exp(rng.uniform(0, 10, n))
    u[::97] = -1.0
    sample = np.arange(0, n, 1009)
    for method in (eos.pressure, eos.sound_speed, eos.temperature):
        whole = method(rho, u)
        pointwise = [method(rho[k], u[k]) for k in sample]
        np.testing.assert_array_equal(whole[sample], pointwise)


def test_unknown_material_is_a_material_error():
    with pytest.raises(MaterialError, match="HM80_HHe"):
        HM80(make_table(np.ones((2, 2))), "HM80_water")


def test_degenerate_grid_is_a_format_error():
    with pytest.raises(FormatError, match="2 x 2"):
        HM80(make_table(np.ones((1, 2))), "HM80_ice")
    with pytest.raises(FormatError, match="log_rho_max"):
        HM80(make_table(np.ones((2, 2)), log_rho=(1.0, 1.0)), "HM80_ice")


def test_material_api_binds_the_hm80_core_to_the_table(real_table):
    pytest.importorskip("eostool.formats.swift", reason="format detection needs every format module")
    import eostool

    ice = eostool.material("HM80_ice", table=real_table("swift/HM80_ice.txt"))
    assert isinstance(ice, HM80)
    assert ice.info.id == 201
    assert ice.pressure(719.692017, 523424.969) == pytest.approx(1.922672e9, rel=2e-5)
    rock = eostool.material(real_table("swift/HM80_rock.txt"))
    assert rock.info.name == "HM80_rock"
    # material() computes in SWIFT's float32 by default
    assert rock.sound_speed(3000.0, 1e6) == pytest.approx(math.sqrt(3.49e10 / 3000.0), rel=1e-7)


# --- precision="float32": SWIFT's own arithmetic ----------------------------------------------------


def test_unknown_precision_is_an_input_error():
    with pytest.raises(InputError, match="unknown precision 'double'"):
        HM80(make_table(np.ones((2, 2))), "HM80_ice", precision="double")


def test_float32_mode_reproduces_swift_reference_to_float32_precision(real_table):
    table = hm80_format.read(real_table("swift/HM80_ice.txt"))
    ice = HM80(table, "HM80_ice", precision="float32")
    rho, u = 719.692017, 523424.969
    assert ice.pressure(rho, u) == pytest.approx(1.922672e9, rel=1e-6)
    assert ice.sound_speed(rho, u) == pytest.approx(1667.02319, rel=1e-6)
    assert "float32" in repr(ice)


@pytest.mark.parametrize("name", ["HM80_HHe", "HM80_ice", "HM80_rock"])
def test_float32_mode_gives_the_tabulated_pressure_at_nodes(real_table, name):
    table = hm80_format.read(real_table(f"swift/{name}.txt"))
    eos = HM80(table, name, precision="float32")
    i = np.arange(1, table.num_rho - 1, 7)
    j = np.arange(1, table.num_u - 1, 5)
    rho = np.exp(table.log_rho[i])[:, None]
    u = np.exp(table.log_u[j])[None, :]
    np.testing.assert_allclose(eos.pressure(rho, u), table.P[np.ix_(i, j)], rtol=2e-5)


def test_float32_mode_agrees_with_float64_on_a_power_law_and_underflows_below_float32():
    log_rho = np.linspace(1.0, 5.0, 5)
    log_u = np.linspace(8.0, 12.0, 9)
    P = 1e5 * np.exp(2 * log_rho)[:, None] * np.exp(0.5 * log_u)[None, :]
    table = make_table(P, log_rho=(1.0, 5.0), log_u=(8.0, 12.0))
    eos = HM80(table, "HM80_rock", precision="float32")
    rho = np.array([3.3, np.e, 40.0, 148.4, 0.5, 500.0, 20.0, 20.0])
    u = np.array([4e3, 5e4, 1.5e5, 1e5, 1e4, 1e4, 1e2, 1e7])
    np.testing.assert_allclose(eos.pressure(rho, u), 1e5 * rho**2 * u**0.5, rtol=1e-5)
    # ln P = ln 1e5 - 120 + 4 = -104.5: P = 4e-46 in float64, below float32's smallest subnormal
    rho_low, u_low = math.exp(-60.0), math.exp(8.0)
    assert HM80(table, "HM80_rock").pressure(rho_low, u_low) == pytest.approx(1e5 * rho_low**2 * u_low**0.5)
    assert eos.pressure(rho_low, u_low) == 0.0
    assert eos.flags(rho_low, u_low) == Flag.RHO_BELOW


def test_float32_mode_rounds_inputs_and_returns_float64():
    P = 1e5 * np.exp(np.linspace(0, 2, 3))[:, None] * np.exp([0.0, 0.3])[None, :]
    eos = HM80(make_table(P), "HM80_HHe", precision="float32")
    u = 1.3
    near_u = float(np.float32(u)) * (1 + 1e-12)  # the same float32 as u
    for method in (eos.pressure, eos.sound_speed, eos.temperature):
        assert method(2.0, near_u) == method(2.0, u)
        assert isinstance(method(2.0, u), float)
    eos_64 = HM80(make_table(P), "HM80_HHe")
    assert eos_64.pressure(2.0, near_u) != eos_64.pressure(2.0, u)
    rho = np.array([[1.0], [2.0], [3.0]])
    assert eos.pressure(rho, [1.1, 1.2]).dtype == np.float64
    assert eos.pressure(rho, [1.1, 1.2]).shape == (3, 2)


def test_float32_mode_hhe_sound_speed_floor_and_bulk_modulus():
    low = HM80(make_table(np.full((3, 2), 10.0)), "HM80_HHe", precision="float32")
    assert low.sound_speed(2.0, 0.0) == pytest.approx(math.sqrt(5 / 3 * 1e3 / 2.0), rel=1e-6)
    assert low.sound_speed(2.0, 2.0) == pytest.approx(math.sqrt(5 / 3 * 10.0 / 2.0), rel=1e-6)
    assert low.flags(2.0, 0.0) == Flag.FLOOR
    rock = HM80(make_table(np.full((3, 2), 1e9)), "HM80_rock", precision="float32")
    assert rock.sound_speed(1000.0, 1.0) == pytest.approx(math.sqrt(3.49e10 / 1000.0), rel=1e-6)


def test_float32_mode_flags_match_float64_away_from_the_edges():
    eos_64 = HM80(make_table(np.full((3, 2), 1e9)), "HM80_ice")
    eos_32 = HM80(make_table(np.full((3, 2), 1e9)), "HM80_ice", precision="float32")
    e = math.e
    rho = np.array([e, e**-1, e**3, e, e, e**3, e])
    u = np.array([e**0.5, e**0.5, e**0.5, e**-1, e**2, e**2, 0.0])
    np.testing.assert_array_equal(eos_32.flags(rho, u), eos_64.flags(rho, u))
