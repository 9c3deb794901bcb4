"""Invariants every EoS model shares, checked on one fixture parametrised over all of them: values are
finite on the model's domain, c^2 > 0 there, and Tillotson's pressure is continuous across the borders
of its compressed, expanded and hybrid regions (SWIFT's tillotson.h blends the last between the other
two). Specific numbers are checked elsewhere; here a broken model of any kind fails the same test."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import eostool
from eostool.eos.tillotson import PARAMS

REPO = Path(__file__).resolve().parent.parent
TILLOTSON = sorted(PARAMS)


@dataclass(frozen=True)
class Case:
    """A model and where to sample it: rho (kg/m^3) and u (J/kg) ranges, log-spaced."""

    name: str
    table: str | None = None  # a bundled table (tables/...) or a real one (swift/...)
    rho: tuple[float, float] | None = None
    u: tuple[float, float] | None = None


CASES = [
    Case("idg_def", rho=(1e-3, 1e4), u=(1e3, 1e9)),
    *(Case(name, rho=(0.1 * PARAMS[name].rho_0, 3 * PARAMS[name].rho_0), u=(1e3, 1e8)) for name in TILLOTSON),
    *(Case(f"custom_0:{p.name}", f"tables/{p.name}") for p in sorted((REPO / "tables").glob("*_custom.txt"))),
    Case("HM80_ice:Til_water_hm80.txt", "tables/Til_water_hm80.txt"),
    *(
        Case(name, f"swift/{file}")
        for name, file in [
            ("SESAME_iron", "SESAME_iron_2140.txt"),
            ("SESAME_basalt", "SESAME_basalt_7530.txt"),
            ("SESAME_water", "SESAME_water_7154.txt"),
            ("ANEOS_iron", "ANEOS_iron_S20.txt.gz"),
            ("ANEOS_forsterite", "ANEOS_forsterite_S19.txt.gz"),
            ("HM80_HHe", "HM80_HHe.txt"),
            ("HM80_ice", "HM80_ice.txt"),
            ("HM80_rock", "HM80_rock.txt"),
        ]
    ),
]


def table_path(case: Case, real_table) -> Path:
    if case.table.startswith("tables/"):
        return REPO / case.table
    return real_table(case.table)


@pytest.fixture(params=CASES, ids=[case.name for case in CASES])
def model(request, real_table):
    """(eos, rho, u): the model and a grid of states inside its domain (a table's own range)."""
    case = request.param
    material = case.name.split(":")[0]
    eos = (
        eostool.material(material, table_path(case, real_table)) if case.table else eostool.material(material)
    )
    rho_range, u_range = case.rho, case.u
    if case.table:
        rho_range, u_range = domain_of(eostool.read_table(table_path(case, real_table)))
    rho = np.geomspace(*rho_range, 61)
    u = np.geomspace(*u_range, 59)
    R, U = np.meshgrid(rho, u, indexing="ij")
    return eos, R, U


def domain_of(table) -> tuple[tuple[float, float], tuple[float, float]]:
    """Inner ranges of a table: rho between its second and last nodes, u inside every sampled row."""
    if hasattr(table, "log_u_min"):
        rho = np.exp([table.log_rho_min, table.log_rho_max])
        u = np.exp([table.log_u_min, table.log_u_max])
        return (rho[0] * 1.01, rho[1] * 0.99), (u[0] * 1.01, u[1] * 0.99)
    rho = table.rho[table.rho > 0]
    inner = (table.rho >= rho[0]) & (table.rho <= rho[-1])
    u = table.u[inner][:, 1:]  # past the T = 0 placeholder column
    u_lo = float(np.max(np.min(u, axis=1)))
    u_hi = float(np.min(np.max(u, axis=1)))
    return (rho[0] * 1.01, rho[-1] * 0.99), (max(u_lo, 1.0) * 1.01, u_hi * 0.99)


def test_pressure_is_finite_on_the_domain(model):
    eos, rho, u = model
    P = np.asarray(eos.pressure(rho, u))
    assert np.isfinite(P).all(), f"{eos.name}: P not finite at {np.count_nonzero(~np.isfinite(P))} states"


def test_sound_speed_squared_is_positive_on_the_domain(model):
    eos, rho, u = model
    c = np.asarray(eos.sound_speed(rho, u))
    assert np.isfinite(c).all(), f"{eos.name}: c not finite at {np.count_nonzero(~np.isfinite(c))} states"
    assert (c**2 > 0).all(), f"{eos.name}: c^2 <= 0 at {np.count_nonzero(c**2 <= 0)} states"


def test_temperature_is_finite_where_the_model_has_one(model):
    eos, rho, u = model
    if "T" not in eos.quantities_rho_u:
        pytest.skip(f"{eos.name} has no T(rho, u)")
    T = np.asarray(eos.temperature(rho, u))
    assert np.isfinite(T).all(), f"{eos.name}: T not finite at {np.count_nonzero(~np.isfinite(T))} states"


def jump(eos, rho, u, axis: str, step: float = 1e-7) -> np.ndarray:
    """|P(x(1 + step)) - P(x(1 - step))| across a border in rho or u."""
    if axis == "u":
        return np.abs(eos.pressure(rho, u * (1 + step)) - eos.pressure(rho, u * (1 - step)))
    return np.abs(eos.pressure(rho * (1 + step), u) - eos.pressure(rho * (1 - step), u))


def continuous(eos, rho, u, axis: str) -> np.ndarray:
    """Whether P is continuous at (rho, u) along ``axis``: the jump over a step shrinks with the step
    (ten times smaller over a ten times smaller step, where a step function's would not), allowing
    float32 round-off of 1e-6 of |P|."""
    P = np.abs(np.asarray(eos.pressure(rho, u), dtype=np.float64))
    small, large = jump(eos, rho, u, axis, 1e-8), jump(eos, rho, u, axis, 1e-7)
    return small <= 0.5 * large + 1e-6 * P + 1e-3


@pytest.mark.parametrize("name", TILLOTSON)
def test_tillotson_pressure_is_continuous_across_its_region_borders(name):
    p = PARAMS[name]
    eos = eostool.material(name)
    rho_below = np.geomspace(0.3, 0.99, 25) * p.rho_0  # expanded states: u_iv and u_cv are borders there
    for border in (p.u_iv, p.u_cv):
        assert continuous(eos, rho_below, border, "u").all(), f"{name}: P jumps at u = {border:g}"
    for u in (0.5 * p.u_iv, 0.5 * (p.u_iv + p.u_cv), 2 * p.u_cv):  # rho = rho_0 in every region
        assert continuous(eos, p.rho_0, u, "rho"), f"{name}: P jumps at rho_0, u = {u:g}"


def test_continuity_check_sees_a_step_and_passes_a_kink():
    class Step:
        def pressure(self, rho, u):
            return np.where(np.asarray(u) > 1.0, 2.0, 1.0) * np.asarray(rho) * 1e5

    class Kink:
        def pressure(self, rho, u):
            return np.abs(np.asarray(u) - 1.0) * 1e9 + 1e5

    assert not continuous(Step(), 1.0, 1.0, "u")
    assert continuous(Kink(), 1.0, 1.0, "u")
