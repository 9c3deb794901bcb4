"""The Tillotson core against SWIFT's own numbers and against cases derived by hand."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from eostool.eos.base import Flag
from eostool.eos.tillotson import (
    N_COLD,
    PARAMS,
    Tillotson,
    TillotsonParams,
    build_cold_curve,
    cold_curve,
    tillotson_pressure,
    tillotson_sound_speed,
    tillotson_temperature,
)
from eostool.errors import FormatError, OutputExistsError
from eostool.formats.tillotson_params import read_tillotson_params, write_tillotson_params

RTOL = 2e-5
MATERIALS = sorted(PARAMS)


@pytest.fixture(scope="module", params=MATERIALS)
def eos(request) -> Tillotson:
    return Tillotson(PARAMS[request.param])


def material(name: str) -> Tillotson:
    return Tillotson(PARAMS[name])


# --- SWIFT's numbers ------------------------------------------------------------------------------
# From issue 2: computed by SWIFT's C code (float32).
SWIFT_RHO_U = [
    ("Til_iron", 7800, 1e6, 1.44857149e10, 4662.06348, 2227.16821),
    ("Til_iron", 10000, 1e7, 1.85895584e11, 8058.81396, 20861.6211),
    ("Til_granite", 3000, 1e6, 7.6205993e9, 3800.29932, None),
    ("Til_water", 998, 1e6, 8.29587456e8, 1930.22546, None),
    ("Til_basalt", 2700, 1e6, 5.39170099e9, 3984.16113, None),
    ("Til_ice", 1293, 3e6, 1.46208486e9, 3149.40308, 1433.33154),
]
# More points, in every state, from SWIFT v2026.04's own tillotson.h compiled with stub headers
# (gcc -O2 -ffp-contract=off), which reproduces each number above bit for bit.
TRANSCRIPTION_RHO_U = [
    ("Til_iron", 20000, 5e7, 1.79016879e12, 15760.2041, 73504.2344),  # compressed, hot
    ("Til_iron", 5000, 3e7, 7.98180557e10, 5810.08105, 66815.1484),  # expanded
    ("Til_iron", 7000, 5e6, 3.85009418e10, 5206.71094, 11135.8574),  # hybrid
    ("Til_iron", 150000, 1e9, 2.8737898e14, 73427.7812, 0.0),  # above the cold-curve table
    ("Til_granite", 2000, 1e7, 1.77500201e10, 5443.20117, 12658.2275),
    ("Til_granite", 1000, 3e7, 1.50000026e10, 4743.42676, 37974.6836),
    ("Til_water", 500, 3e6, 1.05000371e9, 1889.52771, 716.674622),
    ("Til_water", 950, 1e6, 7.1177248e8, 1571.36536, 238.891541),
    ("Til_basalt", 5000, 1e5, 4.31192924e10, 6647.01416, 0.0),  # below the cold curve: T = 0
    ("Til_basalt", 2000, 3e7, 7.32038595e10, 13583.3994, 37974.6836),
    ("Til_ice", 1100, 2e6, 1.61525328e8, 2876.68701, 955.566162),  # c floor
    ("Til_ice", 3000, 1e7, 1.38943873e11, 12739.8799, 0.0),
]


@pytest.mark.parametrize(("name", "rho", "u", "P", "c", "T"), SWIFT_RHO_U + TRANSCRIPTION_RHO_U)
def test_pressure_sound_speed_temperature_match_swift(name, rho, u, P, c, T):
    m = material(name)
    assert m.pressure(rho, u) == pytest.approx(P, rel=RTOL)
    assert m.sound_speed(rho, u) == pytest.approx(c, rel=RTOL)
    if T is not None:
        assert m.temperature(rho, u) == pytest.approx(T, rel=RTOL, abs=1e-9)


def test_iron_far_below_rho_0_gives_the_P_min_floor():
    assert material("Til_iron").pressure(500.0, 1e6) == 0.01
    assert material("Til_iron").flags(500.0, 1e6) & Flag.FLOOR


@pytest.mark.parametrize(
    ("name", "P", "T", "rho"),
    [
        ("Til_iron", 1e10, 1000.0, 7979.56982),  # issue 2 (SWIFT)
        ("Til_water", 1e10, 1000.0, 1491.2439),  # issue 2 (SWIFT)
        ("Til_iron", 1e11, 500.0, 10950.1719),  # transcription
        ("Til_granite", 1e9, 300.0, 2661.51855),
        ("Til_basalt", 5e10, 2000.0, 4220.04639),
        ("Til_ice", 1e9, 200.0, 1362.75989),
    ],
)
def test_density_from_pressure_temperature_matches_swift(name, P, T, rho):
    assert material(name).density_from_pressure_temperature(P, T) == pytest.approx(rho, rel=RTOL)


# --- the states, by hand ----------------------------------------------------------------------------
def p_cold(p: TillotsonParams, rho: float, u: float) -> float:
    eta = rho / p.rho_0
    mu = eta - 1.0
    w = u / (p.u_0 * eta**2) + 1.0
    return (p.a + p.b / w) * rho * u + p.A * mu + p.B * mu**2


def p_hot(p: TillotsonParams, rho: float, u: float) -> float:
    eta = rho / p.rho_0
    nu = 1.0 / eta - 1.0
    w = u / (p.u_0 * eta**2) + 1.0
    return p.a * rho * u + (p.b * rho * u / w + p.A * (eta - 1.0) * math.exp(-p.beta * nu)) * math.exp(
        -p.alpha * nu**2
    )


HAND = 2e-6  # eta is rounded to float32 as in SWIFT, which moves mu = eta - 1 by ~1e-7


def test_compressed_state_is_the_cold_expression_whatever_u():
    p = PARAMS["Til_iron"]
    for u in (1e5, 5e6, 5e7):  # below u_iv, between, above u_cv: eta > 1 decides
        assert tillotson_pressure(9000.0, u, p) == pytest.approx(p_cold(p, 9000.0, u), rel=HAND)


def test_expanded_hot_state_is_the_hot_expression():
    p = PARAMS["Til_granite"]
    rho, u = 2000.0, 3e7  # eta < 1 and u > u_cv
    assert tillotson_pressure(rho, u, p) == pytest.approx(p_hot(p, rho, u), rel=HAND)


def test_expanded_cold_state_is_the_cold_expression():
    p = PARAMS["Til_water"]
    rho, u = 990.0, 4.0e5  # eta_min < eta < 1 and u < u_iv
    assert tillotson_pressure(rho, u, p) == pytest.approx(p_cold(p, rho, u), rel=HAND)


def test_hybrid_state_blends_linearly_in_u():
    p = PARAMS["Til_granite"]
    rho, u = 2600.0, 1.0e7  # eta_min < eta < 1, u_iv < u < u_cv
    weight = (u - p.u_iv) / (p.u_cv - p.u_iv)
    expected = weight * p_hot(p, rho, u) + (1 - weight) * p_cold(p, rho, u)
    assert tillotson_pressure(rho, u, p) == pytest.approx(expected, rel=HAND)


def test_cold_part_is_scaled_between_eta_zero_and_eta_min():
    p = PARAMS["Til_water"]
    rho, u = 0.9 * p.rho_0, 3.0e5  # eta = 0.9: halfway from eta_zero to eta_min; cold state
    raw = p_cold(p, rho, u)
    assert raw > 0
    assert tillotson_pressure(rho, u, p) == pytest.approx(0.5 * raw, rel=1e-5)


def test_cold_part_is_zero_below_eta_zero():
    ice = PARAMS["Til_ice"]  # P_min = 0
    assert tillotson_pressure(0.8 * ice.rho_0, 1e5, ice) == 0.0
    water = PARAMS["Til_water"]  # P_min = 0.01: the zero is floored
    assert tillotson_pressure(0.8 * water.rho_0, 1e5, water) == 0.01
    # in the hybrid state only the hot part is left, weighted by (u - u_iv) / (u_cv - u_iv)
    rho, u = 0.8 * water.rho_0, 1.5e6
    expected = (u - water.u_iv) / (water.u_cv - water.u_iv) * p_hot(water, rho, u)
    assert tillotson_pressure(rho, u, water) == pytest.approx(expected, rel=HAND)


def test_eta_exactly_one_in_the_hybrid_range_blends_equal_parts():
    p = PARAMS["Til_ice"]  # rho = rho_0, u_iv < u < u_cv: neither 1 < eta nor eta < 1
    u = 2e6
    expected = (p.a + p.b / (u / p.u_0 + 1.0)) * p.rho_0 * u
    assert tillotson_pressure(p.rho_0, u, p) == pytest.approx(expected, rel=1e-12)


def test_sound_speed_is_floored_at_sqrt_A_over_rho_0():
    p = PARAMS["Til_iron"]
    floor = math.sqrt(p.A / p.rho_0)
    assert tillotson_sound_speed(5000.0, 1e5, p) == pytest.approx(floor, rel=1e-12)
    assert Tillotson(p).flags(5000.0, 1e5) & Flag.FLOOR
    assert tillotson_sound_speed(9000.0, 1e5, p) > floor
    assert not Tillotson(p).flags(9000.0, 1e5) & Flag.FLOOR


def test_sound_speed_at_rho_0_and_zero_energy_is_sqrt_A_over_rho_0():
    # at eta = 1 and u = 0: c^2 = A / rho_0 (the bulk modulus over density), from either branch
    p = PARAMS["Til_basalt"]
    assert tillotson_sound_speed(p.rho_0, 0.0, p) == pytest.approx(math.sqrt(p.A / p.rho_0), rel=1e-9)


@pytest.mark.parametrize("name", MATERIALS)
def test_pressure_is_continuous_across_state_boundaries(name):
    p = PARAMS[name]
    f = Tillotson(p).pressure
    eps = 1e-7

    def jump(rho_a, u_a, rho_b, u_b):
        a, b = f(rho_a, u_a), f(rho_b, u_b)
        return abs(a - b) / max(abs(a), abs(b), 1e6)

    u_mid = 0.5 * (p.u_iv + p.u_cv)
    rho_low = 0.96 * p.rho_0
    assert jump(p.rho_0 * (1 - eps), u_mid, p.rho_0 * (1 + eps), u_mid) < 1e-5  # eta = 1
    assert jump(rho_low, p.u_iv * (1 - eps), rho_low, p.u_iv * (1 + eps)) < 1e-5  # u = u_iv
    assert jump(rho_low, p.u_cv * (1 - eps), rho_low, p.u_cv * (1 + eps)) < 1e-5  # u = u_cv
    for eta in (p.eta_min, p.eta_zero):  # the cut-offs
        assert jump(eta * p.rho_0 * (1 - eps), u_mid, eta * p.rho_0 * (1 + eps), u_mid) < 1e-5


def test_shared_invariants_on_a_grid(eos):
    rho = np.geomspace(50.0, 2e5, 61)[:, None]
    u = np.geomspace(1e2, 1e9, 71)[None, :]
    P, c, T = eos.pressure(rho, u), eos.sound_speed(rho, u), eos.temperature(rho, u)
    assert P.shape == c.shape == T.shape == (61, 71)
    assert np.isfinite(P).all()
    assert np.isfinite(c).all()
    assert np.isfinite(T).all()
    assert (P >= eos.params.P_min).all()
    assert (c**2 >= eos.params.A / eos.params.rho_0 * (1 - 1e-12)).all()
    assert (T >= 0).all()


# --- the cold curve and temperatures ------------------------------------------------------------------
def cold_energy_rk4(p: TillotsonParams, rho: float, steps: int = 4000) -> float:
    """du/drho = P_c(rho, u) / rho^2 from u(rho_0) = 0, by classical Runge-Kutta (float64)."""

    def slope(x, u):
        return p_cold(p, x, u) / x**2

    h, x, u = (rho - p.rho_0) / steps, p.rho_0, 0.0
    for _ in range(steps):
        k1 = slope(x, u)
        k2 = slope(x + h / 2, u + h / 2 * k1)
        k3 = slope(x + h / 2, u + h / 2 * k2)
        k4 = slope(x + h, u + h * k3)
        u, x = u + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), x + h
    return u


@pytest.mark.parametrize("rho", [2e4, 5e4, 9e4])
def test_cold_curve_follows_the_cold_compression_energy(rho):
    # SWIFT's Euler steps and float32 rounding keep it within ~1e-3 of the exact integral
    p = PARAMS["Til_iron"]
    assert Tillotson(p).cold_internal_energy(rho) == pytest.approx(cold_energy_rk4(p, rho), rel=2e-3)


def test_cold_curve_nodes_are_placed_as_swift_places_them(eos):
    curve = cold_curve(eos.params)
    assert curve.rho.shape == curve.u.shape == (N_COLD,)
    # SWIFT's `rho += drho` in float32, one addition at a time, drifts from the even grid
    rho, drho = np.float32(100.0), np.float32(np.float32(1e5 - 100.0) / np.float32(N_COLD - 1))
    for i in range(0, N_COLD, 1111):
        assert curve.rho[i] == rho
        for _ in range(1111):
            rho = np.float32(rho + drho)
    assert curve.rho[-1] == pytest.approx(100006.99, abs=0.01)  # 7 kg/m^3 past 1e5
    assert not curve.u.flags.writeable
    assert cold_curve(eos.params) is curve  # built once


def test_cold_curve_is_flat_below_rho_0_and_rises_above(eos):
    # below rho_0 only the P_min floor does work; above, the compression energy grows
    p = eos.params
    rising = eos.cold_internal_energy(1.5 * p.rho_0)
    assert rising > 1e5
    assert abs(eos.cold_internal_energy(p.rho_0)) < 1e-4 * rising
    assert abs(eos.cold_internal_energy(0.5 * p.rho_0)) < 1e-3
    rho_up = np.linspace(1.01 * p.rho_0, 1e5, 50)
    assert (np.diff(eos.cold_internal_energy(rho_up)) > 0).all()


def test_cold_curve_is_extrapolated_linearly_above_the_table():
    m = material("Til_iron")
    table = cold_curve(m.params).u
    slope = (table[-1] - table[-2]) / np.float32((1e5 - 100.0) / 9999)
    expected = table[-1] + slope * (1.5e5 - 1e5)
    assert m.cold_internal_energy(1.5e5) == pytest.approx(expected, rel=1e-6)
    steps = np.diff(m.cold_internal_energy([1.1e5, 1.2e5, 1.3e5]))
    assert steps[0] == pytest.approx(steps[1], rel=1e-6)
    assert m.flags(1.5e5, 1e10) & Flag.RHO_ABOVE


def test_cold_curve_below_the_table_is_the_first_node_after_one_cell():
    m = material("Til_granite")
    table = cold_curve(m.params).u
    drho = float(np.float32((1e5 - 100.0) / 9999))
    assert m.cold_internal_energy(50.0) == table[0]
    assert m.flags(50.0, 1e6) & Flag.RHO_BELOW
    # C's (int) truncates towards zero, so within one cell below 100 the first cell extends
    rho = 100.0 - 0.5 * drho
    expected = table[0] - 0.5 * (table[1] - table[0])
    assert m.cold_internal_energy(rho) == pytest.approx(expected, rel=1e-5)
    assert not m.flags(rho, 1e6) & Flag.RHO_BELOW


def test_temperature_is_clamped_at_zero_below_the_cold_curve():
    m = material("Til_basalt")
    u_cold = m.cold_internal_energy(6000.0)
    assert m.temperature(6000.0, 0.5 * u_cold) == 0.0
    assert m.flags(6000.0, 0.5 * u_cold) & Flag.Y_BELOW
    assert m.temperature(6000.0, u_cold + 790.0 * 100) == pytest.approx(100.0, rel=1e-6)


def test_temperature_and_internal_energy_round_trip(eos):
    rho = np.array([[500.0], [eos.params.rho_0], [3 * eos.params.rho_0], [2e5]])
    T = np.array([10.0, 300.0, 5000.0, 1e5])
    u = eos.internal_energy_from_temperature(rho, T)
    assert u.shape == (4, 4)
    np.testing.assert_allclose(eos.temperature(rho, u), np.broadcast_to(T, (4, 4)), rtol=1e-9)
    np.testing.assert_allclose(eos.pressure_from_temperature(rho, T), eos.pressure(rho, u), rtol=1e-12)


def test_density_from_pressure_temperature_inverts_pressure_from_temperature():
    m = material("Til_iron")
    rho = np.array([8000.0, 12000.0, 20000.0, 40000.0])
    P = m.pressure_from_temperature(rho, 1000.0)
    # SWIFT's bisection stops at a 0.001 kg/m^3 bracket (or float32 spacing above 16384 kg/m^3)
    np.testing.assert_allclose(m.density_from_pressure_temperature(P, 1000.0), rho, atol=0.01)


def test_density_from_pressure_temperature_edge_rules():
    m = material("Til_iron")
    # a target at or below P_min is raised to P(rho_min, T): the bisection ends at rho_min
    assert m.density_from_pressure_temperature(0.0, 300.0) == pytest.approx(1.0, abs=1e-3)
    # beyond P(rho_max, T) SWIFT aborts; eostool answers NaN
    assert math.isnan(m.density_from_pressure_temperature(1e20, 300.0))


# --- the float32 cold-curve builder: fast paths against the full per-step pressure ---------------
CUSTOM = [
    replace(PARAMS["Til_iron"], P_min=-1e9, name="negative P_min"),  # no floor: general path
    replace(PARAMS["Til_granite"], rho_0=2700.35, name="rho_0 between nodes"),
]


@pytest.mark.parametrize("params", [PARAMS[n] for n in MATERIALS] + CUSTOM, ids=lambda p: p.name)
def test_cold_curve_fast_paths_equal_the_general_path(params):
    n = 300  # SWIFT uses 10000 nodes and steps; the arithmetic is the same at any n
    fast = build_cold_curve(params, n)
    general = build_cold_curve(params, n, general=True)
    np.testing.assert_array_equal(fast.u, general.u)
    np.testing.assert_array_equal(fast.rho, general.rho)


# --- array behaviour ---------------------------------------------------------------------------------
def test_scalars_give_floats_and_arrays_broadcast():
    m = material("Til_iron")
    assert isinstance(m.pressure(7800, 1e6), float)
    assert isinstance(tillotson_temperature(7800, 1e6, m.params), float)
    assert isinstance(m.density_from_pressure_temperature(1e10, 1000), float)
    rho = np.array([7000.0, 8000.0, 9000.0])
    assert m.pressure(rho[:, None], np.array([1e5, 1e6])).shape == (3, 2)
    assert m.sound_speed(rho, 1e6).shape == (3,)
    assert m.flags(rho, 1e6).dtype == np.int64
    assert m.pressure(np.empty(0), np.empty(0)).shape == (0,)
    big = np.linspace(100.0, 3e4, 100_001)  # several blocks
    np.testing.assert_array_equal(m.pressure(big, 1e6)[::1000], m.pressure(big[::1000], 1e6))


def test_evaluate_gives_the_declared_quantities():
    m = material("Til_water")
    assert set(m.evaluate(1000.0, 1e6)) == {"P", "c", "T"}
    assert set(m.evaluate(1000.0, T=300.0)) == {"P", "u"}


def test_params_are_swift_values_and_hash_by_value():
    iron = PARAMS["Til_iron"]
    swift = (7800.0, 1.28e11, 2.4e6, 0.0, 0.0)  # tillotson.h set_Til_iron (v2026.04)
    assert (iron.rho_0, iron.A, iron.u_iv, iron.eta_min, iron.eta_zero) == swift
    assert (PARAMS["Til_water"].eta_min, PARAMS["Til_water"].eta_zero) == (0.925, 0.875)
    assert PARAMS["Til_ice"].P_min == 0.0
    assert replace(iron, name="other") == iron
    assert hash(replace(iron, name="other")) == hash(iron)


# --- SWIFT's custom-Tillotson parameter file ------------------------------------------------------

IRON_FILE = """\
# Tillotson iron, as SWIFT's built-in Til_iron
# (five header lines, whatever they say)
# rho_0 a b A B / u_0 u_iv u_cv alpha beta
# eta_min eta_zero P_min C_V
# rho_cold_min rho_cold_max rho_min rho_max
7800 0.5 1.5 1.28e11 1.05e11
9.5e6 2.4e6 8.67e6 5 5
0 0 0.01 449
100 1e5 1 1e5
"""


def write(tmp_path, text: str, name: str = "custom.txt"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_params_file_reads_swift_layout(tmp_path):
    params = read_tillotson_params(write(tmp_path, IRON_FILE, "my_iron.txt"))
    assert params == PARAMS["Til_iron"]
    assert params.name == "my_iron"
    m = Tillotson(params)
    assert m.pressure(7800, 1e6) == pytest.approx(1.44857149e10, rel=RTOL)
    assert m.temperature(10000, 1e7) == pytest.approx(20861.6211, rel=RTOL)


def test_params_file_numbers_may_wrap_like_fscanf_reads_them(tmp_path):
    header, numbers = IRON_FILE.splitlines()[:5], " ".join(IRON_FILE.splitlines()[5:]).split()
    text = "\n".join(header) + "\n" + "\n".join(numbers) + "\n  trailing words SWIFT ignores\n"
    assert read_tillotson_params(write(tmp_path, text)) == PARAMS["Til_iron"]


@pytest.mark.parametrize("name", MATERIALS)
def test_params_file_round_trips(tmp_path, name):
    path = write_tillotson_params(PARAMS[name], tmp_path / f"{name}.txt")
    again = read_tillotson_params(path)
    assert again == PARAMS[name]
    assert len(path.read_text().splitlines()) == 9
    odd = replace(PARAMS[name], rho_0=1234.56789012345, P_min=-3.3e-7, rho_cold_max=2.5e5)
    assert read_tillotson_params(write_tillotson_params(odd, tmp_path / "odd.txt")) == odd


def test_params_file_values_are_read_as_fscanf_takes_them(tmp_path):
    # %f takes hexadecimal floats, inf and nan, and the longest number at the start of a word
    text = IRON_FILE.replace("7800 0.5 1.5", "0x1.e78p12 0.5 1.5").replace("1.05e11", "inf")
    text = text.replace("\n100 1e5 1 1e5", "\n100 1e5 1 1e5-7")
    params = read_tillotson_params(write(tmp_path, text))
    assert params.rho_0 == 7800.0
    assert params.B == float("inf")
    assert params.rho_max == 1e5  # SWIFT stops after the 18th number: "-7" is never read


def test_params_writer_refuses_to_overwrite_without_force(tmp_path):
    path = write_tillotson_params(PARAMS["Til_ice"], tmp_path / "ice.txt")
    with pytest.raises(OutputExistsError):
        write_tillotson_params(PARAMS["Til_water"], path)
    write_tillotson_params(PARAMS["Til_water"], path, force=True)
    assert read_tillotson_params(path) == PARAMS["Til_water"]


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ("# one\n# two\n# three\n", 3, "the file ends inside the header before rho_0"),
        ("", None, "empty file"),
        (IRON_FILE.replace("9.5e6 2.4e6", "9.5e6 2,4e6"), 7, "%f cannot read ',4e6' as u_cv (J/kg)"),
        (IRON_FILE.replace("\n0 0 0.01", "\n0 x 0.01"), 8, "cannot read 'x' as eta_zero"),
        (IRON_FILE.replace("100 1e5 1 1e5\n", "100 1e5 1\n"), 9, "found 17"),
    ],
)
def test_params_file_errors_name_the_file_line_and_value(tmp_path, text, line, words):
    # where SWIFT's fscanf stops; what the values mean is eostool validate's (test_validate_tillotson)
    path = write(tmp_path, text)
    with pytest.raises(FormatError) as caught:
        read_tillotson_params(path)
    assert caught.value.line == line
    assert caught.value.path == path
    assert words in str(caught.value)
    assert str(path) in str(caught.value)


def test_custom_tillotson_material_reads_its_parameter_file(tmp_path):
    import eostool

    path = write_tillotson_params(PARAMS["Til_basalt"], tmp_path / "basalt_params.txt")
    m = eostool.material("Til_custom_3", table=path)
    assert m.info.id == 193
    assert m.pressure(2700, 1e6) == pytest.approx(5.39170099e9, rel=RTOL)
