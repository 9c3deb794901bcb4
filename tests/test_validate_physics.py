"""Physics checks: quiet on an ideal gas, firing with hand-derived residuals when one identity is broken."""

from __future__ import annotations

import numpy as np
import pytest
from test_validate_tables import (
    C_V,
    GAMMA,
    R_GAS,
    copy_table,
    hm80_text,
    ideal_gas,
    ideal_gas_hm80,
    write_sesame,
)

from eostool.model import HM80Table
from eostool.validate import validate_file

PHYSICS = ["energy-consistency", "maxwell", "sound-speed", "cv-positive", "s-monotonic-T"]


def physics(tmp_path, table, **options):
    report = validate_file(write_sesame(tmp_path / "t.txt", table), select=["physics"], **options)
    return {f.check: f for f in report.findings}


def grid_points(table, keep):
    """(i_rho, i_T) of the non-placeholder points where keep(rho, T) holds."""
    return {
        (i, j)
        for i in range(1, table.num_rho)
        for j in range(1, table.num_T)
        if keep(table.rho[i], table.T[j])
    }


def test_ideal_gas_passes_every_physics_check(tmp_path):
    found = physics(tmp_path, ideal_gas())
    assert set(found) == set(PHYSICS)
    assert {f.severity for f in found.values()} == {"info"}
    points = 47 * 39
    for name, finding in found.items():
        assert finding.stats["points"] == points, name
        assert finding.stats["beyond"] == 0, name
        assert finding.indices.shape == (0, 2)
    # P and u are linear in rho and T, so their differences are exact; ln rho is not.
    assert found["energy-consistency"].stats["max"] < 1e-6
    assert found["sound-speed"].stats["max"] < 1e-6
    assert found["maxwell"].stats["max"] < 0.06
    assert "median" not in found["cv-positive"].stats  # no violations to describe


def test_energy_consistency_fires_with_the_residual_derived_by_hand(tmp_path):
    table = ideal_gas()
    rho0 = 10.0
    # u = c_v T (1 + rho/rho0): rho^2 (du/drho)_T = rho^2 c_v T / rho0 while T (dP/dT)_rho = P, so the
    # residual is -rho^2 c_v T/rho0 / max(P, rho^2 c_v T/rho0) and |r| = min(1.5 rho/rho0, 1).
    u = C_V * table.T[None, :] * (1 + table.rho[:, None] / rho0)
    finding = physics(tmp_path, copy_table(table, u=u))["energy-consistency"]
    assert finding.severity == "warning"
    assert set(map(tuple, finding.indices.tolist())) == grid_points(table, lambda r, T: 1.5 * r / rho0 > 0.1)
    expected = np.minimum(1.5 * table.rho[1:] / rho0, 1.0)
    assert np.isclose(finding.stats["median"], np.median(np.repeat(expected, 39)), rtol=1e-6)
    assert np.isclose(finding.stats["max"], 1.0)


def test_maxwell_fires_when_the_density_term_of_s_is_wrong(tmp_path):
    table = ideal_gas()
    # s = c_v ln T - 2 R ln rho: (ds/drho)_T = -2R/rho against -(1/rho^2)(dP/dT)_rho = -R/rho: r = -1/2.
    s = table.s.copy()
    s[1:, 1:] = C_V * np.log(table.T[None, 1:]) - 2 * R_GAS * np.log(table.rho[1:, None])
    found = physics(tmp_path, copy_table(table, s=s))
    assert found["maxwell"].severity == "warning"
    assert found["maxwell"].stats["fraction_beyond"] == 1.0
    assert np.isclose(found["maxwell"].stats["median"], 0.5, atol=0.01)
    assert found["s-monotonic-T"].severity == "info"  # s still rises with T
    assert found["energy-consistency"].severity == "info"


def test_sound_speed_fires_on_a_scaled_c_and_the_threshold_is_settable(tmp_path):
    table = ideal_gas()
    scaled = copy_table(table, c=table.c * 1.2)
    finding = physics(tmp_path, scaled)["sound-speed"]
    assert finding.severity == "warning"
    assert np.isclose(finding.stats["median"], 0.2, rtol=1e-6)
    assert finding.indices.shape == (47 * 39, 2)
    relaxed = physics(tmp_path, scaled, sound_speed=0.25)["sound-speed"]
    assert relaxed.severity == "info"
    assert relaxed.stats["threshold"] == 0.25


def test_max_fraction_decides_when_a_few_bad_points_warn(tmp_path):
    table = ideal_gas()
    c = table.c.copy()
    c[10:12, 5:10] *= 2.0  # 10 of 1833 points, 0.55%
    broken = copy_table(table, c=c)
    finding = physics(tmp_path, broken)["sound-speed"]
    assert finding.severity == "info"
    assert finding.stats["beyond"] == 10
    assert sorted(map(tuple, finding.indices.tolist())) == [(i, j) for i in (10, 11) for j in range(5, 10)]
    assert physics(tmp_path, broken, max_fraction=0.001)["sound-speed"].severity == "warning"


def test_negative_heat_capacity_fires_cv_positive(tmp_path):
    table = ideal_gas()
    u = C_V * (2e4 - table.T[None, :]) * np.ones((table.num_rho, 1))  # du/dT = -c_v
    finding = physics(tmp_path, copy_table(table, u=u))["cv-positive"]
    assert finding.severity == "warning"
    assert finding.stats["fraction_beyond"] == 1.0
    # relative size -(du/dT) T / |u| = T / (2e4 - T), largest at the highest T
    T_max = table.T[-1]
    assert np.isclose(finding.stats["max"], T_max / (2e4 - T_max))


def test_entropy_falling_with_T_fires_s_monotonic_only(tmp_path):
    table = ideal_gas()
    s = table.s.copy()
    s[1:, 1:] = 1e6 - C_V * np.log(table.T[None, 1:]) - R_GAS * np.log(table.rho[1:, None])
    found = physics(tmp_path, copy_table(table, s=s))
    assert found["s-monotonic-T"].severity == "warning"
    assert found["s-monotonic-T"].stats["beyond"] == 47 * 39
    assert found["maxwell"].severity == "info"  # (ds/drho)_T is unchanged


def test_two_phase_points_are_counted_apart(tmp_path):
    table = ideal_gas()
    P = table.P.copy()
    P[21:30, :] = P[20:21, :]  # flat isotherms from rho index 20 to 29: a Maxwell construction
    found = physics(tmp_path, copy_table(table, P=P))
    flat = {(i, j) for i in range(21, 29) for j in range(1, table.num_T)}  # zero central differences
    for name in ("energy-consistency", "sound-speed", "cv-positive"):
        stats = found[name].stats
        assert stats["two_phase"] == len(flat), name
        assert not flat & set(map(tuple, found[name].indices.tolist())), name
    assert found["energy-consistency"].stats["points"] == 47 * 39 - len(flat)


def test_physics_needs_three_nodes_per_axis(tmp_path):
    small = ideal_gas(num_rho=3, num_T=12)
    report = validate_file(write_sesame(tmp_path / "t.txt", small), select=["physics"])
    assert all(report.checks[name].startswith("not run") for name in PHYSICS)
    assert {f.severity for f in report.findings} == {"info"}


# --- HM80 -------------------------------------------------------------------------------------------


def hm80_physics(tmp_path, table: HM80Table):
    path = tmp_path / "t_hm80.txt"
    path.write_text(hm80_text(table))
    report = validate_file(path, material="HM80_HHe", select=["physics"])
    return {f.check: f for f in report.findings}


def test_hm80_ideal_gas_is_consistent(tmp_path):
    found = hm80_physics(tmp_path, ideal_gas_hm80())
    assert set(found) == {"energy-consistency", "cv-positive"}
    assert {f.severity for f in found.values()} == {"info"}
    assert found["energy-consistency"].stats["max"] < 1e-4  # %.6e in the file, exact differences


@pytest.mark.parametrize("rho0", [1.0, 3.0])
def test_hm80_energy_consistency_fires_with_the_residual_derived_by_hand(tmp_path, rho0):
    table = ideal_gas_hm80()
    rho = np.exp(table.log_rho)[:, None]
    u = np.exp(table.log_u)[None, :]
    # T = u (1 + rho/rho0) / c_v: P (dT/du) = T (dP/du) and rho^2 (dT/drho) = rho^2 u / (c_v rho0), so
    # r = x / max((gamma - 1)(1 + x), x) with x = rho/rho0.
    T = u * (1 + rho / rho0) / C_V
    broken = HM80Table(
        table.log_rho_min,
        table.log_rho_max,
        table.log_u_min,
        table.log_u_max,
        P=table.P,
        T=T,
        version_date=20230710,
        header=table.header,
    )
    finding = hm80_physics(tmp_path, broken)["energy-consistency"]
    x = np.exp(table.log_rho) / rho0
    expected = x / np.maximum((GAMMA - 1) * (1 + x), x)
    assert finding.severity == "warning"
    assert np.isclose(finding.stats["max"], expected.max(), rtol=1e-4)
    assert np.isclose(finding.stats["median"], np.median(np.repeat(expected, table.num_u)), rtol=1e-3)


def test_hm80_temperature_falling_with_u_fires_cv_positive(tmp_path):
    table = ideal_gas_hm80()
    broken = HM80Table(
        table.log_rho_min,
        table.log_rho_max,
        table.log_u_min,
        table.log_u_max,
        P=table.P,
        T=table.T[:, ::-1].copy(),
        version_date=20230710,
        header=table.header,
    )
    finding = hm80_physics(tmp_path, broken)["cv-positive"]
    assert finding.severity == "warning"
    assert finding.stats["fraction_beyond"] == 1.0


def _plateau(table, rows, relative_step):
    """u constant in T over the upper half of the given rows, but for alternating steps of
    ``relative_step`` of u: flat to round-off when the step is ~1e-12, truly falling when large."""
    u = table.u.copy()
    half = table.num_T // 2
    for i in rows:
        level = u[i, half]
        wiggle = np.where(np.arange(table.num_T - half) % 2 == 0, 1.0, 1.0 - relative_step)
        u[i, half:] = level * wiggle
    return copy_table(table, u=u)


def test_values_equal_to_round_off_of_their_neighbours_are_no_violation(tmp_path):
    table = ideal_gas()
    rows = range(1, table.num_rho)
    flat = physics(tmp_path, _plateau(table, rows, 1e-12), sound_speed=1e9)
    assert flat["cv-positive"].stats["beyond"] == 0
    assert "holds at all" in flat["cv-positive"].message
    # the file holds the plateau exactly flat (9 digits); only the derivative's rounding remains,
    # which without a tolerance counts as violations of relative size ~1e-16
    strict = physics(tmp_path, _plateau(table, rows, 1e-12), sound_speed=1e9, round_off=0)["cv-positive"]
    assert strict.stats["beyond"] > 0
    assert strict.stats["max"] < 1e-12
    falling = physics(tmp_path, _plateau(table, rows, 1e-6), sound_speed=1e9)
    steps = len(rows) * ((table.num_T - table.num_T // 2) // 2)
    assert falling["cv-positive"].stats["beyond"] >= steps  # each step down is counted
    assert falling["cv-positive"].severity == "warning"
    # a larger round-off tolerance absorbs the 1e-6 steps as well
    assert physics(tmp_path, _plateau(table, rows, 1e-6), round_off=1e-4)["cv-positive"].stats["beyond"] == 0


def test_u_monotonic_counts_only_what_swift_s_float32_sees(tmp_path):
    from test_validate_values import check

    table = ideal_gas()
    u = table.u.copy()
    u[5, 10] = u[5, 11] * (1 + 1e-12)  # above its successor only in float64
    _, found = check(tmp_path, copy_table(table, u=u), "u-monotonic-T")
    assert found == []
    u[5, 10] = u[5, 11] * (1 + 1e-3)
    _, found = check(tmp_path, copy_table(table, u=u), "u-monotonic-T")
    (finding,) = found
    assert finding.indices.tolist() == [[5, 10]]
