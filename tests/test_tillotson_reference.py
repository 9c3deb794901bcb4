"""Tillotson P and c at states where SWIFT's cut-offs decide, derived by hand from SWIFT's formulas.

The parameters are typed in here from SWIFT v2026.04 ``src/equation_of_state/planetary/tillotson.h``
(``set_Til_iron`` ... ``set_Til_ice``), and P and c are written out below in plain Python floats from
``Til_pressure_from_internal_energy`` and ``Til_soundspeed_from_internal_energy``: nothing here comes
from eostool. Each state is chosen so that one rule decides it (the eta_zero / eta_min cut-off of the
compressed part, the cold / hybrid / expanded branch, the P_min floor, the c^2 >= A / rho_0 floor),
and the test checks that the rule did decide (the value without it would differ).
"""

from __future__ import annotations

import math

import pytest

import eostool

#: name: (rho_0, a, b, A, B, u_0, u_iv, u_cv, alpha, beta, eta_min, eta_zero, P_min), from tillotson.h
SWIFT = {
    "Til_iron": (7800.0, 0.5, 1.5, 1.28e11, 1.05e11, 9.5e6, 2.4e6, 8.67e6, 5.0, 5.0, 0.0, 0.0, 0.01),
    "Til_granite": (2680.0, 0.5, 1.3, 1.8e10, 1.8e10, 1.6e7, 3.5e6, 1.8e7, 5.0, 5.0, 0.0, 0.0, 0.01),
    "Til_water": (998.0, 0.7, 0.15, 2.18e9, 1.325e10, 7.0e6, 4.19e5, 2.69e6, 10.0, 5.0, 0.925, 0.875, 0.01),
    "Til_basalt": (2700.0, 0.5, 1.5, 2.67e10, 2.67e10, 4.87e8, 4.72e6, 1.82e7, 5.0, 5.0, 0.0, 0.0, 0.01),
    "Til_ice": (1293.0, 0.3, 0.1, 1.07e10, 6.5e10, 1.0e7, 7.73e5, 3.04e6, 10.0, 5.0, 0.925, 0.875, 0.0),
}
#: eostool rounds eta = rho / rho_0 to float32 as SWIFT does; away from cancellation that is ~1e-7
RTOL = 1e-5


def swift_state(name: str, rho: float, u: float, *, cut: bool = True) -> dict[str, float]:
    """P, c and the branch at (rho, u), written out from tillotson.h; ``cut=False`` drops the
    eta_zero / eta_min cut-off of P_c, to show that it decided the value."""
    rho_0, a, b, A, B, u_0, u_iv, u_cv, alpha, beta, eta_min, eta_zero, P_min = SWIFT[name]
    eta = rho / rho_0
    mu, nu = eta - 1.0, 1.0 / eta - 1.0
    w = u / (u_0 * eta * eta) + 1.0
    P_c = (a + b / w) * rho * u + A * mu + B * mu * mu
    if cut and eta < eta_zero:
        P_c = 0.0
    elif cut and eta < eta_min:
        P_c *= (eta - eta_zero) / (eta_min - eta_zero)
    c2_c = (
        P_c / rho * (1 + a + b / w) + b * (w - 1) / w**2 * (2 * u - P_c / rho) + (A + B * (eta**2 - 1)) / rho
    )
    e_b, e_a = math.exp(-beta * nu), math.exp(-alpha * nu * nu)
    P_e = a * rho * u + (b * rho * u / w + A * mu * e_b) * e_a
    c2_e = (
        P_e / rho * (1 + a + b / w * e_a)
        + (
            b * rho * u / w**2 / eta**2 * ((2 * u - P_e / rho) / (rho * u_0) + 2 * alpha * nu * w / rho_0)
            + A / rho_0 * (1 + mu / eta**2 * (beta + 2 * alpha * nu - eta)) * e_b
        )
        * e_a
    )
    if eta > 1 or u < u_iv:
        branch, P, c2 = "cold", P_c, c2_c
    elif eta < 1 and u > u_cv:
        branch, P, c2 = "expanded", P_e, c2_e
    else:
        branch = "hybrid"
        P = ((u - u_iv) * P_e + (u_cv - u) * P_c) / (u_cv - u_iv)
        c2 = ((u - u_iv) * c2_e + (u_cv - u) * c2_c) / (u_cv - u_iv)
    return {
        "P": max(P, P_min),
        "c": math.sqrt(max(c2, A / rho_0)),
        "branch": branch,
        "P_floored": P < P_min,
        "c_floored": c2 < A / rho_0,
    }


# (name, rho, u, branch, what decides it)
STATES = [
    # iron, granite, basalt: eta_min = eta_zero = 0, so P_c is never cut, far below rho_0 too
    ("Til_iron", 3745.39, 5.97282e6, "hybrid", "P_min"),  # the issue's point: SWIFT gives P_min
    ("Til_iron", 6000.0, 1.0e6, "cold", "no cut"),  # eta = 0.77 < 0.925, P_c uncut
    ("Til_iron", 6500.0, 4.0e6, "hybrid", "no cut"),
    ("Til_iron", 4000.0, 5.0e7, "expanded", "branch"),
    ("Til_iron", 1.0, 1.0e6, "cold", "c floor"),  # c = sqrt(A / rho_0) = 4051 m/s
    ("Til_granite", 2400.0, 1.0e6, "cold", "no cut"),  # the issue's point: 2.41e9 Pa, 2970 m/s
    ("Til_granite", 2300.0, 1.0e7, "hybrid", "no cut"),
    ("Til_granite", 1500.0, 3.0e7, "expanded", "branch"),
    ("Til_granite", 1000.0, 1.0e6, "cold", "P_min"),
    ("Til_granite", 10.0, 1.0e5, "cold", "c floor"),
    ("Til_basalt", 2450.0, 1.0e6, "cold", "no cut"),
    ("Til_basalt", 2400.0, 1.0e7, "hybrid", "no cut"),
    ("Til_basalt", 1500.0, 3.0e7, "expanded", "branch"),
    ("Til_basalt", 100.0, 1.0e6, "cold", "c floor"),
    # water and ice: P_c = 0 below eta_zero = 0.875, scaled between eta_zero and eta_min = 0.925
    ("Til_water", 0.90 * 998.0, 3.0e5, "cold", "scaled"),
    ("Til_water", 0.85 * 998.0, 2.0e5, "cold", "zero"),
    ("Til_water", 0.90 * 998.0, 1.5e6, "hybrid", "scaled"),
    ("Til_water", 0.80 * 998.0, 1.5e6, "hybrid", "zero"),
    ("Til_water", 0.96 * 998.0, 1.0e6, "hybrid", "branch"),
    ("Til_water", 500.0, 5.0e6, "expanded", "branch"),
    ("Til_water", 0.95 * 998.0, 1.0e5, "cold", "c floor"),
    ("Til_ice", 0.90 * 1293.0, 3.0e5, "cold", "c floor"),  # P_c < 0 cut or not: P = P_min = 0
    ("Til_ice", 0.85 * 1293.0, 5.0e5, "cold", "zero"),
    ("Til_ice", 0.90 * 1293.0, 2.0e6, "hybrid", "scaled"),
    ("Til_ice", 0.70 * 1293.0, 2.0e6, "hybrid", "zero"),
    ("Til_ice", 700.0, 5.0e6, "expanded", "branch"),
]


@pytest.mark.parametrize(("name", "rho", "u", "branch", "rule"), STATES, ids=lambda v: str(v))
def test_pressure_and_sound_speed_follow_swift_where_a_cut_off_decides(name, rho, u, branch, rule):
    expected = swift_state(name, rho, u)
    assert expected["branch"] == branch  # the state is where the table says it is
    m = eostool.material(name)
    assert m.pressure(rho, u) == pytest.approx(expected["P"], rel=RTOL)
    assert m.sound_speed(rho, u) == pytest.approx(expected["c"], rel=RTOL)
    uncut = swift_state(name, rho, u, cut=False)
    if rule in ("scaled", "zero"):  # the cut-off changed P or (where P is floored either way) c
        changed = [abs(uncut[q] - expected[q]) > 1e-3 * abs(uncut[q]) for q in ("P", "c")]
        assert any(changed)
    if rule == "zero" and branch == "cold":
        assert expected["P"] == SWIFT[name][12]  # P_c = 0, floored at P_min
    if rule == "P_min":
        assert expected["P_floored"]
        assert m.pressure(rho, u) == SWIFT[name][12]
    if rule == "c floor":
        A, rho_0 = SWIFT[name][3], SWIFT[name][0]
        assert expected["c_floored"]
        assert m.sound_speed(rho, u) == pytest.approx(math.sqrt(A / rho_0), rel=1e-7)


def test_issue_states_agree_with_swift_numbers():
    # SWIFT's own C code at the states quoted in issue 10 (float32 results)
    assert eostool.material("Til_iron").pressure(3745.39, 5.97282e6) == pytest.approx(0.01)
    granite = eostool.material("Til_granite")
    assert granite.pressure(2400.0, 1e6) == pytest.approx(2.41030989e9, rel=RTOL)
    assert granite.sound_speed(2400.0, 1e6) == pytest.approx(2969.70679, rel=RTOL)
    assert eostool.material("Til_iron").sound_speed(1.0, 1e6) == pytest.approx(4050.95752, rel=RTOL)


# The same states through SWIFT v2026.04's own tillotson.h, compiled with stub headers
# (gcc -O2 -ffp-contract=off; float32 inputs and results): (name, rho, u, P, c, T)
SWIFT_C = [
    ("Til_iron", 3745.39, 5.97282e06, 0.00999999978, 4050.95752, 13302.4941),
    ("Til_iron", 6000.0, 1e06, 0.00999999978, 4050.95752, 2227.17139),
    ("Til_iron", 6500.0, 4e06, 2.07993631e10, 4636.63184, 8908.68555),
    ("Til_iron", 4000.0, 5e07, 1.00150706e11, 6190.20459, 111358.578),
    ("Til_iron", 1.0, 1e06, 0.00999999978, 4050.95752, 2227.17139),
    ("Til_granite", 2400.0, 1e06, 2.41030989e09, 2969.70679, 1265.82275),
    ("Til_granite", 2300.0, 1e07, 2.51041014e10, 5892.42871, 12658.2275),
    ("Til_granite", 1500.0, 3e07, 2.28724285e10, 5175.21094, 37974.6836),
    ("Til_granite", 1000.0, 1e06, 0.00999999978, 2591.60522, 1265.82275),
    ("Til_granite", 10.0, 100000.0, 0.00999999978, 2591.60522, 126.582275),
    ("Til_basalt", 2450.0, 1e06, 2.64754534e09, 3494.92969, 1265.82275),
    ("Til_basalt", 2400.0, 1e07, 4.38758932e10, 8167.47363, 12658.2275),
    ("Til_basalt", 1500.0, 3e07, 2.47847997e10, 6920.25391, 37974.6836),
    ("Til_basalt", 100.0, 1e06, 0.00999999978, 3144.6604, 1265.82275),
    ("Til_water", 898.2, 300000.0, 70755024, 1477.96106, 71.6674652),
    ("Til_water", 848.3, 200000.0, 0.00999999978, 1477.96106, 47.7783089),
    ("Til_water", 898.2, 1.5e06, 730101696, 1477.96106, 358.337311),
    ("Til_water", 798.4, 1.5e06, 401503968, 1477.96106, 358.337311),
    ("Til_water", 958.08, 1e06, 727616576, 1636.19922, 238.891541),
    ("Til_water", 500.0, 5e06, 1.75000448e09, 2439.3396, 1194.45776),
    ("Til_water", 948.1, 100000.0, 4491888, 1477.96106, 23.8891544),
    ("Til_ice", 1163.7, 300000.0, 0, 2876.68701, 143.33493),
    ("Til_ice", 1099.05, 500000.0, 0, 2876.68701, 238.891541),
    ("Til_ice", 1163.7, 2e06, 280143008, 2876.68701, 955.566162),
    ("Til_ice", 905.1, 2e06, 272536544, 2876.68701, 955.566162),
    ("Til_ice", 700.0, 5e06, 1.05004467e09, 2876.68701, 2388.91553),
]


@pytest.mark.parametrize(("name", "rho", "u", "P", "c", "T"), SWIFT_C)
def test_cut_off_states_agree_with_swifts_c_code(name, rho, u, P, c, T):
    m = eostool.material(name)
    assert m.pressure(rho, u) == pytest.approx(P, rel=2e-5)
    assert m.sound_speed(rho, u) == pytest.approx(c, rel=2e-5)
    assert m.temperature(rho, u) == pytest.approx(T, rel=2e-5)
