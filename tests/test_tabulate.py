"""Grids and tabulation: parse_grid, tabulate_rho_T, tabulate_hm80 and resampling, checked by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

import eostool
from eostool import materials
from eostool.convert.tabulate import (
    GridError,
    check_grid,
    default_hm80_grid,
    parse_grid,
    resample_to_hm80,
    tabulate_hm80,
    tabulate_rho_T,
    uniform_log_grid,
)
from eostool.eos.base import EoS, vectorised
from eostool.errors import EosToolError, UnsupportedError
from eostool.model import SesameTable


# --- grids ----------------------------------------------------------------------------------------
def test_log_grid_is_geometric_with_exact_ends():
    grid = parse_grid("1:1e4:5", "log")
    np.testing.assert_allclose(grid, [1.0, 10.0, 100.0, 1000.0, 1e4], rtol=1e-14)
    assert grid[0] == 1.0
    assert grid[-1] == 1e4


def test_lin_grid_is_evenly_spaced_and_may_start_at_zero():
    np.testing.assert_array_equal(parse_grid("0:10:6", "lin"), [0.0, 2.0, 4.0, 6.0, 8.0, 10.0])


@pytest.mark.parametrize(
    ("text", "spacing", "match"),
    [
        ("1:10", "log", "expected MIN:MAX:N"),
        ("1:10:5:2", "log", "expected MIN:MAX:N"),
        ("a:10:5", "log", "must be numbers"),
        ("1:10:2.5", "log", "whole number"),
        ("1:10:1", "log", "at least 2"),
        ("10:1:5", "log", "strictly increasing"),
        ("5:5:5", "lin", "strictly increasing"),
        ("0:10:5", "log", "log spacing needs MIN > 0"),
        ("-1:10:5", "log", "log spacing needs MIN > 0"),
        ("1:inf:5", "log", "finite"),
        ("1:10:5", "cubic", "unknown spacing"),
    ],
)
def test_bad_grid_strings_are_clear_errors(text, spacing, match):
    with pytest.raises(GridError, match=match) as info:
        parse_grid(text, spacing, name="--rho-grid")
    assert str(info.value).startswith("--rho-grid: ")
    assert isinstance(info.value, EosToolError)


def test_check_grid_rejects_repeated_nodes():
    with pytest.raises(GridError, match=r"not strictly increasing \(node 2 = 2 <= 2\)"):
        check_grid([1.0, 2.0, 2.0, 3.0])


def test_uniform_log_grid_rounds_its_ends_to_seven_digits():
    grid = uniform_log_grid(100.0, 4000.0, 5)
    assert grid[0] == float(f"{math.log(100.0):.6e}")
    assert grid[-1] == float(f"{math.log(4000.0):.6e}")
    np.testing.assert_allclose(np.diff(grid), (grid[-1] - grid[0]) / 4, rtol=1e-12)


# --- a model whose every value is known by hand ----------------------------------------------------
class PowerLaw(EoS):
    """P = 2 rho u, T = u / 1000, c = 3 u^0.5; u(rho, T) = 1000 T, P(rho, T) = 2000 rho T; no entropy."""

    quantities_rho_u = ("P", "c", "T")
    quantities_rho_T = ("P", "u")

    @vectorised
    def pressure(self, rho, u):
        return 2.0 * rho * u

    @vectorised
    def temperature(self, rho, u):
        return u / 1000.0

    @vectorised
    def sound_speed(self, rho, u):
        return 3.0 * np.sqrt(u)

    @vectorised
    def internal_energy_from_temperature(self, rho, T):
        return 1000.0 * T

    @vectorised
    def pressure_from_temperature(self, rho, T):
        return 2000.0 * rho * T


def test_tabulate_rho_T_holds_the_model_values_at_every_node():
    rho, T = np.array([1.0, 10.0, 100.0]), np.array([10.0, 20.0])
    table = tabulate_rho_T(PowerLaw(), rho, T, "power", version_date=20240102, zero_nodes=False)
    assert table.u.shape == (3, 2)
    assert table.u[2, 1] == 20000.0
    assert table.P[2, 1] == 2000.0 * 100.0 * 20.0
    assert table.c[0, 0] == pytest.approx(3.0 * math.sqrt(10000.0))
    np.testing.assert_array_equal(table.s, 0.0)
    assert table.version_date == 20240102


def test_zero_nodes_hold_the_values_at_1e_minus_5_of_the_next_node():
    table = tabulate_rho_T(PowerLaw(), [2.0, 20.0], [10.0, 30.0])
    np.testing.assert_array_equal(table.rho, [0.0, 2.0, 20.0])
    np.testing.assert_array_equal(table.T, [0.0, 10.0, 30.0])
    # SWIFT v2026.04 reads rho[0] = 0 as 2e-5 and T[0] = 0 as 1e-4: u = 1000 T, P = 2000 rho T
    assert table.u[0, 0] == pytest.approx(1000.0 * 1e-4)
    assert table.u[1, 2] == pytest.approx(1000.0 * 30.0)
    assert table.P[0, 1] == pytest.approx(2000.0 * 2e-5 * 10.0)
    assert table.P[2, 0] == pytest.approx(2000.0 * 20.0 * 1e-4)
    # the header counts the nodes as a reader of the file does: the zero first node included
    assert table.header[10] == "# eostool: grid rho 0 and 2..20 kg/m^3 (3 nodes), T 0 and 10..30 K (3 nodes)"


def test_tabulated_header_is_twelve_short_lines_saying_s_is_zero():
    table = tabulate_rho_T(PowerLaw(), [1.0, 2.0], [1.0, 2.0], "power")
    assert len(table.header) == 12
    assert all(len(line) <= 98 and line.startswith("#") for line in table.header)
    assert table.header[0].startswith("# Material power")
    assert any("s = 0" in line for line in table.header)
    # the # Material line names no registry material, so the file reads back as a custom table
    assert materials.by_material_line(table.header[0]) is None
    assert "s = 0" in table.meta["derived"]


def test_tabulation_defaults_to_todays_version_date():
    import datetime

    table = tabulate_rho_T(PowerLaw(), [1.0, 2.0], [1.0, 2.0])
    assert table.version_date == int(datetime.date.today().strftime("%Y%m%d"))


def test_non_finite_values_are_an_error_naming_the_first_point():
    class Broken(PowerLaw):
        @vectorised
        def pressure_from_temperature(self, rho, T):
            return np.where(rho > 5, np.nan, rho * T)

    with pytest.raises(UnsupportedError, match=r"P is not finite at 2 of 4 .*rho = 10"):
        tabulate_rho_T(Broken(), [1.0, 10.0], [1.0, 2.0], zero_nodes=False)


def test_model_without_rho_T_functions_is_unsupported():
    with pytest.raises(UnsupportedError, match=r"u\(rho, T\)"):
        tabulate_rho_T(EoS(), [1.0, 2.0], [1.0, 2.0])


def test_tabulate_hm80_holds_P_and_T_at_the_uniform_log_nodes():
    log_rho, log_u = np.linspace(0.0, 2.0, 3), np.linspace(5.0, 7.0, 5)
    table = tabulate_hm80(PowerLaw(), log_rho, log_u, "HM80_rock")
    assert (table.num_rho, table.num_u) == (3, 5)
    assert (table.log_rho_min, table.log_rho_max, table.log_u_min, table.log_u_max) == (0, 2, 5, 7)
    np.testing.assert_allclose(table.P, 2.0 * np.exp(log_rho)[:, None] * np.exp(log_u)[None, :])
    np.testing.assert_allclose(table.T, np.exp(log_u)[None, :] / 1000.0 * np.ones((3, 1)))
    assert table.material == "HM80_rock"
    assert table.header[0] == "# Material HM80_rock"
    assert len(table.header) == 11
    assert any("resampled from" in line for line in table.header)


def test_hm80_grid_must_be_uniform_in_log():
    with pytest.raises(GridError, match="uniform"):
        tabulate_hm80(PowerLaw(), [0.0, 1.0, 3.0], [1.0, 2.0])


def test_non_positive_P_is_replaced_by_a_tiny_value_and_said():
    class Negative(PowerLaw):
        @vectorised
        def pressure(self, rho, u):
            return np.where(rho < 2, -1.0, rho * u)

    table = tabulate_hm80(Negative(), np.log([1.0, 4.0]), np.log([10.0, 100.0]))
    assert table.P[0, 0] == table.P[0, 1] == pytest.approx(1e-3 * 40.0)
    assert table.P[1, 1] == pytest.approx(400.0)
    assert "P <= 0 at 2 nodes" in table.meta["derived"]
    assert table.material is None
    assert materials.by_material_line(table.header[0]) is None


# --- resampling through SWIFT's SESAME look-ups ---------------------------------------------------
def _power_law_table() -> SesameTable:
    """u = 500 T and P = 3 rho T on a log grid: ln P is linear in ln rho and ln u, so SWIFT's log-log
    bilinear look-up is exact inside the table, P(rho, u) = 3 rho u / 500 and T(rho, u) = u / 500."""
    rho, T = np.geomspace(10.0, 1e4, 7), np.geomspace(100.0, 1e5, 9)
    u = np.broadcast_to(500.0 * T, (7, 9)).copy()
    P = 3.0 * rho[:, None] * T[None, :]
    return SesameTable(rho, T, u, P, np.full_like(u, 1e3), np.zeros_like(u), 20220714, material=None)


def test_resampling_a_power_law_table_is_exact_inside_it():
    table = _power_law_table()
    log_rho = np.linspace(math.log(20.0), math.log(5e3), 6)
    log_u = np.linspace(math.log(500.0 * 200.0), math.log(500.0 * 5e4), 8)
    hm80 = resample_to_hm80(table, log_rho, log_u, material="HM80_ice")
    rho, u = np.exp(log_rho)[:, None], np.exp(log_u)[None, :]
    np.testing.assert_allclose(hm80.P, 3.0 * rho * u / 500.0, rtol=1e-9)
    np.testing.assert_allclose(hm80.T, np.broadcast_to(u / 500.0, hm80.T.shape), rtol=1e-9)
    assert hm80.version_date == materials.lookup("HM80_ice").version_date


def test_default_hm80_grid_spans_the_positive_part_of_the_table():
    table = _power_law_table()
    table.rho[0] = 0.0  # SWIFT tables often start at rho = 0
    log_rho, log_u = default_hm80_grid(table)
    assert log_rho.size == log_u.size == 100
    assert log_rho[0] == pytest.approx(math.log(table.rho[1]), rel=1e-6)
    assert log_rho[-1] == pytest.approx(math.log(1e4), rel=1e-6)
    assert log_u[0] == pytest.approx(math.log(500.0 * 100.0), rel=1e-6)
    assert log_u[-1] == pytest.approx(math.log(500.0 * 1e5), rel=1e-6)


def test_tillotson_tabulation_matches_the_model_at_the_nodes():
    iron = eostool.material("Til_iron")
    rho, T = parse_grid("1000:20000:5"), parse_grid("100:1e4:4")
    table = tabulate_rho_T(iron, rho, T, zero_nodes=False)
    R, TT = np.meshgrid(rho, T, indexing="ij")
    np.testing.assert_array_equal(table.P, iron.pressure_from_temperature(R, TT))
    np.testing.assert_array_equal(table.c, iron.sound_speed(R, table.u))
    # Tillotson has no entropy: s = 0 and the header says so
    np.testing.assert_array_equal(table.s, 0.0)
    assert any("s = 0: Tillotson gives no entropy" in line for line in table.header)


def test_ideal_gas_without_a_heat_capacity_on_rho_T_suggests_one():
    from eostool.eos.ideal_gas import IdealGas

    with pytest.raises(UnsupportedError, match=r"heat capacity c_v=J/K/kg") as info:
        tabulate_rho_T(IdealGas(1.4), [1.0, 10.0], [100.0, 1000.0])
    assert "u_grid=MIN:MAX:N" in str(info.value)
    rendered = info.value.render({"c_v": "--cv", "u_grid": "--u-grid", "to": "--to"})
    assert "--cv J/K/kg" in rendered
    assert "--to hm80, --u-grid MIN:MAX:N" in rendered
    table = tabulate_rho_T(IdealGas(1.4, c_v=700.0), [1.0, 10.0], [100.0, 1000.0], zero_nodes=False)
    np.testing.assert_allclose(table.P, 0.4 * np.outer([1.0, 10.0], [700.0 * 100.0, 700.0 * 1000.0]))
