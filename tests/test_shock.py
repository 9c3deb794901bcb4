"""Hugoniots and isentropes (eostool.shock) against exact solutions, their own equations and published
shock data."""

from __future__ import annotations

import numpy as np
import pytest

import eostool
from eostool.convert.tabulate import tabulate_rho_T
from eostool.eos.base import Flag
from eostool.eos.ideal_gas import IdealGas
from eostool.eos.sesame import Sesame
from eostool.eos.tillotson import PARAMS
from eostool.errors import InputError
from eostool.shock import hugoniot, isentrope
from eostool.shock.stability import ShockFlag
from tests.conftest import REPO, real_table_path

# --- reference data (facts carried over, with their sources) -----------------------------------------
#: The Hugoniot published with the forsterite ANEOS model from 3220 kg/m^3, 298 K: Stewart et al.
#: (2019), "The shock physics of giant impacts: key requirements for the equations of state", SCCM19
#: (arXiv:1910.04687), model Forsterite-ANEOS-SLVTv1.0G1, file NEW-SESAME-HUG.TXT of
#: github.com/ststewart/aneos-forsterite-2019. Columns: T (K), rho (g/cm^3), P (GPa), u_p, U_s (km/s).
FORSTERITE_HUGONIOT = [
    (411.0886, 3.840, 24.15497, 1.100536, 6.816223),
    (787.8105, 4.368, 53.09486, 2.081744, 7.920783),
    (1631.272, 4.896, 95.14391, 3.180376, 9.290646),
    (2341.299, 5.160, 123.0662, 3.790681, 10.08243),
    (3333.917, 5.424, 157.0262, 4.451474, 10.95499),
    (5636.606, 5.952, 250.1198, 5.971107, 13.00880),
    (11888.29, 6.480, 392.5502, 7.831426, 15.56676),
    (16587.60, 6.744, 493.0165, 8.944620, 17.11763),
]

#: Measured shock states of full-density iron (R0 = 7.873 g/cm^3): u_p and U_s in km/s, with the
#: reference, from the compilation of the Russian shock-wave database (Levashov et al.) published with
#: the 2020 iron ANEOS, github.com/ststewart/aneos-iron-2020, data/iron-Russian-shockwave-database.txt.
#: McQueen et al. (1970) in High Velocity Impact Phenomena; Brown, Fritz & Hixson (2000) J. Appl. Phys.
#: 88, 5496; Al'tshuler et al. (1958) Sov. Phys. JETP 7, 606; (1962) JETP 15, 65; Krupnikov et al.
#: (1963) Sov. Phys. Dokl. 8, 205; Al'tshuler et al. (1968) JETP 27, 420.
IRON_SHOCK_DATA = [
    (1.000, 5.460, "McQueen 1970"),
    (1.951, 7.042, "Brown 2000"),
    (2.280, 7.551, "Brown 2000"),
    (3.043, 8.781, "Brown 2000"),
    (4.084, 10.255, "Brown 2000"),
    (4.894, 11.508, "Brown 2000"),
    (5.170, 12.000, "Al'tshuler 1958"),
    (7.340, 15.100, "Al'tshuler 1962"),
    (7.710, 15.500, "Krupnikov 1963"),
    (15.470, 25.700, "Al'tshuler 1968"),
]


def energy_residual(curve) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The Rankine-Hugoniot energy residual f = u - u0 - (P + P0)(1/rho0 - 1/rho)/2 along a Hugoniot:
    |f| / |u - u0|, |f| / |u|, and the rows where u - u0 is above float64's resolution (1e-6 |u|)."""
    s = curve.initial
    du = curve.u - s["u"]
    f = np.abs(du - 0.5 * (curve.P + s["P"]) * (1 / s["rho"] - 1 / curve.rho))
    with np.errstate(divide="ignore", invalid="ignore"):  # u = u0 on the floors of no-tension tables
        return f / np.abs(du), f / np.abs(curve.u), np.abs(du) > 1e-6 * np.abs(curve.u)


def assert_energy_equation_holds(curve, solved=None) -> None:
    """Below 1e-8 of u - u0 where u - u0 is resolved; within float64 rounding of u elsewhere."""
    solved = np.ones(len(curve), dtype=bool) if solved is None else solved
    relative, absolute, heated = energy_residual(curve)
    assert (heated & solved).sum() >= 10
    assert relative[heated & solved].max() < 1e-8
    assert absolute[solved].max() < 1e-11


# --- ideal gas -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("gamma", [1.4, 5.0 / 3.0, 1.1])
def test_ideal_gas_hugoniot_is_the_exact_rankine_hugoniot_curve(gamma):
    gas = IdealGas(gamma)
    limit = (gamma + 1) / (gamma - 1)
    curve = hugoniot(gas, rho0=1.2, u0=2e5, rho_max=0.98 * limit * 1.2, n=60)
    P0 = curve.initial["P"]
    exact = ((gamma + 1) * curve.P + (gamma - 1) * P0) / ((gamma - 1) * curve.P + (gamma + 1) * P0)
    np.testing.assert_allclose(curve.rho / 1.2, exact, rtol=1e-9)
    assert not curve.flagged.any()


@pytest.mark.parametrize("gamma", [1.4, 5.0 / 3.0])
def test_ideal_gas_strong_shock_tends_to_the_compression_limit(gamma):
    gas = IdealGas(gamma)
    P0 = float(gas.pressure(1.0, 1e5))
    curve = hugoniot(gas, rho0=1.0, u0=1e5, P_max=1e9 * P0, n=5)
    limit = (gamma + 1) / (gamma - 1)
    # so close to the limit P is 1e9 times as sensitive to rho: float64 rounding of rho is 1e-7 in P
    assert curve.P[-1] == pytest.approx(1e9 * P0, rel=1e-6)
    assert curve.rho[-1] == pytest.approx(limit, rel=1e-8)
    assert curve.rho[-1] < limit


def test_ideal_gas_beyond_the_compression_limit_has_no_root():
    curve = hugoniot(IdealGas(5.0 / 3.0), rho0=1.0, u0=1e5, rho_max=5.0, n=10)
    beyond = curve.rho > 4.0
    assert (curve.flags[beyond] == Flag.NO_ROOT).all()
    assert np.isnan(curve.P[beyond]).all()
    assert not curve.flagged[~beyond].any()
    assert "no_root" in curve.flag_names()[-1]


# --- Tillotson -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(PARAMS))
def test_tillotson_shock_speed_tends_to_the_bulk_sound_speed(name):
    p = PARAMS[name]
    curve = hugoniot(eostool.material(name), rho0=p.rho_0, u0=0.0, rho_max=1.02 * p.rho_0, n=20)
    intercept = np.polyfit(curve.u_p, curve.U_s, 2)[-1]  # U_s at u_p -> 0
    assert intercept == pytest.approx(np.sqrt(p.A / p.rho_0), rel=1e-3)


def test_tabulated_tillotson_hugoniot_matches_the_analytic_one_to_interpolation_error():
    til = eostool.material("Til_granite")
    rho0 = til.params.rho_0
    table = tabulate_rho_T(til, np.geomspace(2000, 8000, 200), np.geomspace(10, 1e5, 200))
    tabulated = Sesame(table)
    analytic = hugoniot(til, rho0=rho0, T0=300, rho_max=2.2 * rho0, n=60)
    from_table = hugoniot(tabulated, rho0=rho0, T0=300, rho_max=2.2 * rho0, n=60)
    # the table's own interpolation error at the analytic Hugoniot states
    P_error = np.abs(tabulated.pressure_from_temperature(analytic.rho, analytic.T) / analytic.P - 1)
    u_error = np.abs(tabulated.internal_energy_from_temperature(analytic.rho, analytic.T) / analytic.u - 1)
    interpolation = max(P_error.max(), u_error.max())
    assert 1e-6 < interpolation < 1e-3
    assert np.abs(from_table.P / analytic.P - 1).max() < 3 * interpolation
    assert np.abs(from_table.T / analytic.T - 1).max() < 3 * interpolation
    assert np.abs(from_table.U_s / analytic.U_s - 1).max() < 3 * interpolation


# --- every model ---------------------------------------------------------------------------------------
SWIFT = "swift/"
MODELS = [
    ("idg_def", None, 1.0, {"u0": 1e5}),
    ("Til_iron", None, 7800.0, {"T0": 300.0}),
    ("Til_granite", None, 2680.0, {"u0": 0.0}),
    ("Til_water", None, 998.0, {"T0": 300.0}),
    ("Til_basalt", None, 2700.0, {"T0": 300.0}),
    ("Til_ice", None, 1293.0, {"T0": 200.0}),
    ("custom_0", "bundled:Til_iron_custom.txt", 7800.0, {"T0": 300.0}),
    ("HM80_ice", "bundled:Til_water_hm80.txt", 500.0, {"u0": 1e5}),
    ("HM80_rock", SWIFT + "HM80_rock.txt", 3000.0, {"T0": 300.0}),
    ("HM80_ice", SWIFT + "HM80_ice.txt", 1000.0, {"T0": 300.0}),
    ("HM80_HHe", SWIFT + "HM80_HHe.txt", 100.0, {"T0": 300.0}),
    ("SESAME_iron", SWIFT + "SESAME_iron_2140.txt", 7870.0, {"T0": 300.0}),
    ("SESAME_basalt", SWIFT + "SESAME_basalt_7530.txt", 2860.0, {"T0": 300.0}),
    ("SESAME_water", SWIFT + "SESAME_water_7154.txt", 998.0, {"T0": 300.0}),
    ("SS08_water", SWIFT + "SS08_water.txt", 998.0, {"T0": 300.0}),
    ("CMS19_H", SWIFT + "CMS19_H.txt", 100.0, {"T0": 1000.0}),
    ("CD21_HHe", SWIFT + "CD21_HHe.txt", 100.0, {"T0": 1000.0}),
]


def _model(name, table):
    if table is None:
        return eostool.material(name, precision="float64")
    if table.startswith("bundled:"):
        path = REPO / "tables" / table.removeprefix("bundled:")
    else:
        path = real_table_path(table)
    return eostool.material(name, table=path, precision="float64")


@pytest.mark.parametrize(("name", "table", "rho0", "start"), MODELS, ids=[f"{m[0]}:{m[1]}" for m in MODELS])
def test_energy_residual_is_tiny_along_every_hugoniot(name, table, rho0, start):
    eos = _model(name, table)
    curve = hugoniot(eos, rho0=rho0, n=80, **start)
    solved = ~(curve.flags & Flag.NO_ROOT).astype(bool)
    assert solved.sum() >= 40
    assert_energy_equation_holds(curve, solved)


def test_hugoniot_ends_at_P_max_and_starts_just_above_rho0():
    curve = hugoniot("Til_iron", rho0=7800, T0=300, P_max=2e11, n=30)
    # SWIFT's Tillotson rounds rho / rho_0 to float32, so P(rho) has steps of ~4e-7 relative
    assert curve.P[-1] == pytest.approx(2e11, rel=1e-6)
    assert len(curve) == 30
    assert 7800 < curve.rho[0] < curve.rho[1]
    assert curve.initial["rho"] == 7800
    assert curve.initial["T"] == pytest.approx(300)


def test_hm80_initial_temperature_is_found_from_its_T_of_rho_u():
    eos = _model("HM80_rock", SWIFT + "HM80_rock.txt")
    curve = hugoniot(eos, rho0=3000, T0=500, n=5)
    assert eos.temperature(3000, curve.initial["u"]) == pytest.approx(500, rel=1e-10)


def test_hugoniot_inputs_are_checked_by_argument_name():
    with pytest.raises(InputError, match="T0= and u0="):
        hugoniot("Til_iron", rho0=7800, T0=300, u0=1e5)
    with pytest.raises(InputError, match="rho_max=7000 is not above rho0=7800"):
        hugoniot("Til_iron", rho0=7800, T0=300, rho_max=7000)
    with pytest.raises(InputError, match="rho0=-1 is not a positive"):
        hugoniot("Til_iron", rho0=-1, T0=300)
    with pytest.raises(InputError, match="does not reach P_max"):
        hugoniot(IdealGas(5 / 3), rho0=1.0, u0=1.0, P_max=1e300)


def test_records_hold_the_columns_and_flags():
    curve = hugoniot(IdealGas(1.4), rho0=1.0, u0=1e5, rho_max=7.0, n=12)
    records = curve.to_records()
    assert records.dtype.names == ("rho", "P", "u", "u_p", "U_s", "eos_flags")
    np.testing.assert_array_equal(records.U_s, curve.U_s)
    assert records.eos_flags[-1] == Flag.NO_ROOT  # records.flags is numpy's own attribute
    assert curve.T is None
    assert curve.s is None
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pandas"):
            curve.to_dataframe()
    else:
        assert list(curve.to_dataframe().columns) == [*curve.columns, "eos_flags"]


# --- isentropes ----------------------------------------------------------------------------------------
def test_ideal_gas_isentrope_is_P_rho_to_the_gamma_with_the_riemann_release_velocity():
    gamma = 1.4
    curve = isentrope(IdealGas(gamma), rho=1.0, u=2.5e5, rho_min=0.05, n=50)
    P_s = curve.initial["P"]
    np.testing.assert_allclose(curve.P / curve.rho**gamma, P_s, rtol=1e-10)
    c_s = np.sqrt(gamma * P_s)
    riemann = 2 * c_s / (gamma - 1) * (1 - curve.rho ** ((gamma - 1) / 2))
    np.testing.assert_allclose(curve.u_p, riemann, rtol=1e-5)
    assert curve.rho[-1] == 0.05


def test_isentrope_to_P_min_ends_near_it():
    curve = isentrope(IdealGas(5 / 3), rho=1.0, u=1e6, P_min=1e3, n=20)
    assert curve.P[-1] == pytest.approx(1e3, rel=1e-3)


def test_isentrope_inputs_are_checked():
    with pytest.raises(InputError, match="rho_min=9000 is not below"):
        isentrope("Til_iron", rho=7800, T=300, rho_min=9000)
    with pytest.raises(InputError, match="no s"):
        isentrope("Til_iron", rho=7800, T=300, method="entropy")


@pytest.fixture(scope="module")
def forsterite():
    path = real_table_path("swift/ANEOS_forsterite_S19.txt.gz")
    return eostool.material("ANEOS_forsterite", table=path, precision="float64")


@pytest.mark.parametrize("P_shock", [5e10, 1.5e11, 3e11])
def test_release_isentropes_of_forsterite_keep_their_entropy(forsterite, P_shock):
    shocked = hugoniot(forsterite, rho0=3220, T0=298, P_max=P_shock, n=1)
    rho, T = shocked.rho[-1], shocked.T[-1]
    by_entropy = isentrope(forsterite, rho=rho, T=T, rho_min=0.6 * rho, n=40)
    assert by_entropy.method.startswith("s(rho, T)")
    np.testing.assert_allclose(by_entropy.s, by_entropy.initial["s"], rtol=1e-9)
    # through SWIFT's P(rho, u): s(rho, u) stays constant to the table's interpolation error, which
    # shows as the difference between its two interpolations of s, s(rho, u) and s(rho, T(rho, u)),
    # and its thermodynamic consistency (P, u and s are tabulated apart on 1-2 % steps of rho and T)
    by_pressure = isentrope(forsterite, rho=rho, T=T, rho_min=0.6 * rho, n=40, method="integrate")
    ok = ~by_pressure.flagged
    assert ok.sum() >= 10
    r = np.concatenate(([rho], by_pressure.rho[ok]))
    u = np.concatenate(([by_pressure.initial["u"]], by_pressure.u[ok]))
    s_u = forsterite.entropy(r, u)
    s_T = forsterite.entropy_from_temperature(r, forsterite.temperature(r, u))
    assert np.abs(s_u / s_T - 1).max() < 1e-3
    assert np.abs(s_u / s_u[0] - 1).max() < 2e-3
    np.testing.assert_allclose(by_pressure.P[ok], by_entropy.P[ok], rtol=1e-3)
    # expanded to P = 0, where the no-tension table floors P, the rows say so
    assert (by_pressure.flags[~ok] & Flag.FLOOR).all()


# --- real ANEOS tables against published Hugoniots -------------------------------------------------------
def test_forsterite_hugoniot_matches_the_one_published_with_its_aneos_model(forsterite):
    # the published densities are nodes of the table's grid, so this checks the temperature solve
    # and the table's T interpolation; to 500 GPa P, u_p, U_s agree to 1e-5 and T to 1e-4
    for T, rho, P, u_p, U_s in FORSTERITE_HUGONIOT:
        curve = hugoniot(forsterite, rho0=3220, T0=298, rho_max=rho * 1e3, n=1)
        assert not curve.flagged.any()
        assert curve.T[-1] == pytest.approx(T, rel=1e-4)
        assert curve.P[-1] == pytest.approx(P * 1e9, rel=1e-5)
        assert curve.u_p[-1] == pytest.approx(u_p * 1e3, rel=1e-5)
        assert curve.U_s[-1] == pytest.approx(U_s * 1e3, rel=1e-5)


def test_forsterite_shock_velocity_between_grid_nodes_follows_the_published_curve(forsterite):
    curve = hugoniot(forsterite, rho0=3220, T0=298, rho_max=6744, n=500)
    ref = np.array(FORSTERITE_HUGONIOT)
    inside = (curve.u_p >= ref[0, 3] * 1e3) & (curve.u_p <= ref[-1, 3] * 1e3)
    published = np.interp(curve.u_p[inside], ref[:, 3] * 1e3, ref[:, 4] * 1e3)
    # linear interpolation between the few published points is the larger error here
    assert np.abs(curve.U_s[inside] / published - 1).max() < 5e-3


def test_iron_hugoniot_matches_measured_iron_shock_data():
    path = real_table_path("swift/ANEOS_iron_S20.txt.gz")
    iron = eostool.material("ANEOS_iron", table=path, precision="float64")
    curve = hugoniot(iron, rho0=7850, T0=298, rho_max=21000, n=400)
    assert_energy_equation_holds(curve)
    # from 7850 kg/m^3 the no-tension table holds P at its 1e-21 Pa floor up to about 8000 kg/m^3:
    # those first rows, and only those, are floor rows; after them, only NOT_SINGLE_SHOCK is set (the
    # crush-up with U_s < c_0: see test_stability)
    floor = (curve.flags & Flag.FLOOR).astype(bool)
    first_free = int(np.argmin(floor))
    assert 0 < first_free < 40
    assert not floor[first_free:].any()
    assert (curve.P[floor] < 1e9).all()
    # past them, only rows no single shock reaches (U_s below c0, up to ~10 GPa) and the cells across
    # the melting plateau: the Hugoniot melts at 227-249 GPa and 5100-5300 K in this model (measured:
    # melting on iron's Hugoniot from ~225 GPa, Nguyen & Holmes, Nature 427, 339, 2004)
    rest = curve.flags[first_free:]
    assert not (rest & ~int(ShockFlag.NOT_SINGLE_SHOCK | Flag.PHASE_EDGE)).any()
    edge = (rest & Flag.PHASE_EDGE) != 0
    assert edge.any()
    assert (curve.P[first_free:][edge] > 2.0e11).all()
    assert (curve.P[first_free:][edge] < 2.7e11).all()
    for u_p, U_s, source in IRON_SHOCK_DATA:
        model = np.interp(u_p * 1e3, curve.u_p[first_free:], curve.U_s[first_free:])
        assert model == pytest.approx(U_s * 1e3, rel=0.03), source


def _floor_corner(eos, rho, T=None, u=None):
    """Whether each state's cell has a corner at or below the file's smallest positive P (the rule the
    shock module had of its own), re-derived from the file's P and the look-ups' cells."""
    prep, P_file = eos.prepared, np.asarray(eos.table.P, dtype=np.float64)
    floor = P_file[P_file > 0].min()
    if T is not None:
        i = np.clip(np.searchsorted(prep.rho, rho) - 1, 0, prep.rho.size - 2)
        j = np.clip(np.searchsorted(prep.T, T) - 1, 0, prep.T.size - 2)
        corners = [P_file[i + a, j + b] for a in (0, 1) for b in (0, 1)]
    else:
        cells = eos._locate(rho.astype(eos.dtype), u.astype(eos.dtype))
        i, j1, j2 = cells.i_rho, cells.i_u_1, cells.i_u_2
        corners = [P_file[i, j1], P_file[i, j1 + 1], P_file[i + 1, j2], P_file[i + 1, j2 + 1]]
    return np.logical_or.reduce([c <= floor for c in corners])


def test_floor_rows_are_the_shared_classifications_and_those_of_cells_with_a_floor_corner(forsterite):
    iron = eostool.material(
        "ANEOS_iron", table=real_table_path("swift/ANEOS_iron_S20.txt.gz"), precision="float64"
    )
    curves = [(iron, hugoniot(iron, rho0=7850, T0=298, P_max=5e11, n=300), "T")]
    for P_shock in (5e10, 3e11):
        shocked = hugoniot(forsterite, rho0=3220, T0=298, P_max=P_shock, n=1)
        start = {"rho": shocked.rho[-1], "T": shocked.T[-1], "rho_min": 0.6 * shocked.rho[-1], "n": 40}
        curves.append((forsterite, isentrope(forsterite, **start, method="integrate"), "u"))
    curves.append((iron, isentrope(iron, rho=9000, T=300, rho_min=2700, n=60, method="integrate"), "u"))
    floored = 0
    for eos, curve, on in curves:
        ok = (curve.flags & Flag.NO_ROOT) == 0
        r = curve.rho[ok]
        corner = _floor_corner(eos, r, T=curve.T[ok]) if on == "T" else _floor_corner(eos, r, u=curve.u[ok])
        np.testing.assert_array_equal((curve.flags[ok] & Flag.FLOOR) != 0, corner)
        assert not (curve.flags[ok] & Flag.TENSION).any()  # no-tension tables: no P < 0 corner
        floored += int(corner.sum())
    assert floored > 60  # the iron Hugoniot's first rows, the releases to P = 0
