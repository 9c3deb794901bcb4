"""rho(P, u): SWIFT's gas_density_from_pressure_and_internal_energy for every model that has it."""

from __future__ import annotations

import numpy as np
import pytest

import eostool
from eostool.eos.base import Flag
from eostool.eos.sesame import Sesame
from eostool.errors import UnsupportedError
from eostool.model import SesameTable

NO_ROOT = -1.0  # the rho_sph passed below, so that "no root" shows


# --- ideal gas: rho = P / ((gamma - 1) u), ideal_gas.h ------------------------------------------
def test_ideal_gas_density_is_the_exact_inverse_of_its_pressure():
    gas = eostool.material("idg_def")
    P, u = np.array([1e5, 3e7, 2.5]), np.array([1e6, 2e5, 7.0])
    rho = gas.density_from_pressure_internal_energy(P, u, 1.0, NO_ROOT)
    np.testing.assert_allclose(rho, P / ((5.0 / 3.0 - 1.0) * u), rtol=1e-15)
    np.testing.assert_allclose(gas.pressure(rho, u), P, rtol=1e-15)
    assert not gas.density_flags_from_pressure_internal_energy(P, u, 1.0).any()


# --- Tillotson: tillotson.h Til_density_from_pressure_and_internal_energy -----------------------
# (material, P, u, rho_ref, rho): rho from SWIFT v2026.04's own tillotson.h compiled with stub headers
SWIFT_TIL = [
    ("Til_granite", 1e9, 1e6, 2700.0, 2188.53442),  # cold curve, eta < 1 (no cut-off for granite)
    ("Til_iron", 1e10, 1e6, 7000.0, 7552.18115),  # cold
    ("Til_iron", 5e10, 5e6, 7500.0, 7498.88672),  # hybrid
    ("Til_iron", 1e11, 3e7, 6000.0, 5656.7417),  # hot
    ("Til_water", 1e8, 2e5, 900.0, 961.073914),  # cold_min first (eta_ref < eta_min), then cold
    ("Til_water", 1e9, 5e6, 700.0, 285.714294),  # hot
    ("Til_ice", 1e9, 5e5, 1300.0, 1360.14343),
    ("Til_ice", 1e8, 1.5e6, 1150.0, 1155.74304),  # hybrid_min / hybrid
    ("Til_basalt", 2e10, 1e7, 2600.0, 1656.10815),
]


@pytest.mark.parametrize(("name", "P", "u", "rho_ref", "rho"), SWIFT_TIL)
def test_tillotson_density_matches_swift_and_inverts_the_pressure(name, P, u, rho_ref, rho):
    m = eostool.material(name)
    found = m.density_from_pressure_internal_energy(P, u, rho_ref, NO_ROOT)
    assert found == pytest.approx(rho, rel=1e-7)
    # SWIFT stops when |P(rho) - P| / P < 1e-5 one Newton step before the rho it returns
    assert m.pressure(found, u) == pytest.approx(P, rel=1e-4)
    assert m.density_flags_from_pressure_internal_energy(P, u, rho_ref) == 0


def test_tillotson_edge_rules_return_rho_sph_and_are_flagged():
    water = eostool.material("Til_water")  # P_min = 0.01
    P = np.array([0.01, 1e9, 5e6, 1e10])
    u = np.array([1e6, 0.0, 1e6, 1e6])
    rho_ref = np.array([900.0, 900.0, 880.0, 0.5])
    rho = water.density_from_pressure_internal_energy(P, u, rho_ref, 1234.0)
    flags = water.density_flags_from_pressure_internal_energy(P, u, rho_ref)
    np.testing.assert_array_equal(rho[:3], 1234.0)
    assert flags[0] == flags[1] == Flag.INPUT_EDGE  # P <= P_min, u == 0: no search
    assert flags[2] == Flag.NO_ROOT  # SWIFT finds none from 880 kg/m^3 (its C code returns rho_sph)
    assert Flag.describe(int(flags[2])) == "no_root"


def test_hm80_has_no_density_search_as_in_swift(real_table):
    hm80 = eostool.material("HM80_ice", table=real_table("swift/HM80_ice.txt"))
    with pytest.raises(UnsupportedError, match="rho\\(P, u\\)"):
        hm80.density_from_pressure_internal_energy(1e9, 1e6, 1000.0)


# --- SESAME-style tables: sesame.h SESAME_density_from_pressure_and_internal_energy --------------
def power_law_table() -> SesameTable:
    """P = (2/3) rho u, u = 1000 T on geometric grids: ln P is linear in ln rho and ln u, so SWIFT's
    interpolations are exact and the root is rho = 1.5 P / u."""
    rho = np.geomspace(10.0, 1e5, 41)
    T = np.geomspace(10.0, 1e5, 31)
    u = np.broadcast_to(1000.0 * T, (rho.size, T.size)).copy()
    P = (2.0 / 3.0) * rho[:, None] * u
    ones = np.ones_like(P)
    return SesameTable(rho, T, u, P, ones, ones, version_date=20250101)


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_sesame_density_is_exact_on_a_power_law_table(precision):
    table = Sesame(power_law_table(), precision=precision)
    u = np.array([2e4, 5e5, 3e6, 7e7])
    rho = np.array([100.0, 555.0, 2e3, 9e3])  # 0.2 rho and 9 rho inside the table
    P = (2.0 / 3.0) * rho * u
    # from above and below, within a decade (SWIFT's search range)
    for factor in (0.2, 1.0, 3.0, 9.0):
        found = table.density_from_pressure_internal_energy(P, u, factor * rho, NO_ROOT)
        np.testing.assert_allclose(found, rho, rtol=1e-12 if precision == "float64" else 2e-6)


def test_sesame_density_searches_one_decade_from_rho_ref():
    table = Sesame(power_law_table())
    P, u = (2.0 / 3.0) * 200.0 * 1e6, 1e6  # root at 200 kg/m^3
    assert table.density_from_pressure_internal_energy(P, u, 30.0 * 200.0, NO_ROOT) == NO_ROOT
    assert table.density_flags_from_pressure_internal_energy(P, u, 30.0 * 200.0) == Flag.NO_ROOT
    assert table.density_from_pressure_internal_energy(P, u, 200.0 / 30.0 * 10, NO_ROOT) == pytest.approx(
        200.0
    )
    P = (2.0 / 3.0) * 5000.0 * 1e6  # root at 5000 kg/m^3, 30 times rho_ref
    assert table.density_from_pressure_internal_energy(P, u, 5000.0 / 30.0, NO_ROOT) == NO_ROOT


def test_sesame_density_edge_rules_are_flagged():
    table = Sesame(power_law_table())
    P = np.array([0.0, 1e9, 1e9])
    u = np.array([1e6, 0.0, 1e6])
    flags = table.density_flags_from_pressure_internal_energy(P, u, np.array([100.0, 100.0, 2e5]))
    assert flags[0] == flags[1] == Flag.INPUT_EDGE
    # rho_ref above the last density: SWIFT's loop would read past the table
    assert flags[2] & Flag.BEYOND_TABLE
    assert flags[2] & Flag.NO_ROOT


# (P, u, rho_ref, rho): SWIFT v2026.04's own sesame.h compiled with stub headers, SESAME_iron_2140
SWIFT_SESAME_IRON = [
    (1e10, 1e6, 8000.0, 7616.18018),
    (1e9, 3e6, 5000.0, 6069.36914),
    (1e11, 1e7, 10000.0, 7549.37598),
    (1e12, 1e5, 9000.0, 18850.2637),
    (1e6, 1e6, 100.0, NO_ROOT),
]


@pytest.mark.parametrize(("P", "u", "rho_ref", "rho"), SWIFT_SESAME_IRON)
def test_sesame_iron_density_matches_swift(real_table, P, u, rho_ref, rho):
    iron = eostool.material("SESAME_iron", table=real_table("swift/SESAME_iron_2140.txt"))
    found = iron.density_from_pressure_internal_energy(P, u, rho_ref, NO_ROOT)
    assert found == pytest.approx(rho, rel=1e-7)
    if rho != NO_ROOT:  # the root is where the table's P, interpolated in ln rho, is P
        assert iron.pressure(found, u) == pytest.approx(P, rel=0.05)
