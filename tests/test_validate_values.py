"""Grid and value checks: each fires on a table broken for it, with the right points, and stays quiet
on the clean ideal gas."""

from __future__ import annotations

import numpy as np
import pytest
from test_validate_tables import copy_table, hm80_text, ideal_gas, ideal_gas_hm80, row_line, write_sesame

from eostool.errors import EosToolError
from eostool.model import HM80Table
from eostool.validate import validate_file

VALUE_CHECKS = [
    "grid-monotonic",
    "grid-first-entry",
    "finite",
    "float32-range",
    "u-monotonic-T",
    "P-nonpositive",
    "c-nonpositive",
    "s-zero",
    "outliers",
]


def check(tmp_path, table, name: str, **options):
    report = validate_file(write_sesame(tmp_path / "t.txt", table), select=[name], **options)
    return report, [f for f in report.findings if f.check == name]


@pytest.mark.parametrize("name", VALUE_CHECKS)
def test_value_checks_are_quiet_on_the_clean_table(tmp_path, name):
    report, found = check(tmp_path, ideal_gas(), name)
    assert found == []
    assert report.checks[name] == "run"


def test_finite_reports_each_quantity_with_points_and_lines(tmp_path):
    table = ideal_gas()
    P = table.P.copy()
    P[4, 6] = np.inf
    P[9, 2] = np.nan
    _, found = check(tmp_path, copy_table(table, P=P), "finite")
    (finding,) = found
    assert finding.severity == "error"
    assert sorted(map(tuple, finding.indices.tolist())) == [(4, 6), (9, 2)]
    assert finding.stats["nan"] == 1
    assert finding.stats["inf"] == 1
    assert finding.line == row_line(table, 9, 2)  # first in the file: T varies slowest
    assert "P:" in finding.message


def test_float32_overflow_is_an_error_swift_reads_as_inf_and_underflow_a_warning(tmp_path):
    table = ideal_gas()
    P = table.P.copy()
    P[3, 3] = 1e39
    s = table.s.copy()
    s[5, 7] = 1e-40
    report, found = check(tmp_path, copy_table(table, P=P, s=s), "float32-range")
    errors = [f for f in found if f.severity == "error"]
    warnings = [f for f in found if f.severity == "warning"]
    assert [f.indices.tolist() for f in errors] == [[[3, 3]]]
    # fscanf("%f") reads 1e39 as inf and goes on: SWIFT loads the table, holding inf there.
    assert "SWIFT reads them as inf" in errors[0].message
    assert not errors[0].swift_fails
    assert report.status == "error"
    assert report.swift_loads
    assert [f.indices.tolist() for f in warnings] == [[[5, 7]]]
    assert errors[0].line == row_line(table, 3, 3)


def test_an_inf_token_and_a_float32_overflow_are_judged_alike(tmp_path):
    table = ideal_gas()
    P = table.P.copy()
    P[3, 3] = np.inf  # written as the token "inf"
    P[4, 3] = 1e39  # finite in the file, inf once SWIFT reads it as float32
    path = write_sesame(tmp_path / "t.txt", copy_table(table, P=P))
    assert "inf " in path.read_text().split("\n")[row_line(table, 3, 3) - 1]
    report = validate_file(path, select=["finite", "float32-range"])
    by_check = {f.check: f for f in report.findings}
    assert by_check["finite"].indices.tolist() == [[3, 3]]
    assert by_check["float32-range"].indices.tolist() == [[4, 3]]
    assert {f.severity for f in by_check.values()} == {"error"}
    assert not any(f.swift_fails for f in by_check.values())
    assert report.swift_loads
    assert report.status == "error"


def test_float32_range_covers_the_grids(tmp_path):
    table = ideal_gas()
    rho = table.rho.copy()
    rho[-1] = 1e40
    _, found = check(tmp_path, copy_table(table, rho=rho), "float32-range")
    (finding,) = found
    assert "rho[47]" in finding.message
    assert finding.line == 15
    assert set(finding.indices[:, 0].tolist()) == {47}


def test_u_monotonic_reports_exactly_the_values_swift_overwrites(tmp_path):
    table = ideal_gas()
    u = table.u.copy()
    # At rho index 6, make u at T index 20 lower than at 17, 18 and 19: SWIFT copies it down onto
    # every node below it that holds a larger u (the suffix minimum), i.e. 17, 18 and 19.
    u[6, 20] = u[6, 17] * 0.99
    _, found = check(tmp_path, copy_table(table, u=u), "u-monotonic-T")
    (finding,) = found
    assert finding.severity == "warning"
    assert finding.indices.tolist() == [[6, 17], [6, 18], [6, 19]]
    assert finding.stats["rows"] == 1
    expected = (u[6, 19] - u[6, 20]) / u[6, 19]
    assert np.isclose(finding.stats["max_relative_change"], expected, rtol=1e-6)


def test_nonpositive_P_and_c_are_warnings_but_placeholders_are_not(tmp_path):
    table = ideal_gas()
    assert np.all(table.P[0, :] == 0)
    assert np.all(table.c[:, 0] == 0)
    P = table.P.copy()
    P[10, 10] = -5.0
    P[11, 10] = 0.0
    c = table.c.copy()
    c[12, 3] = -1.0
    broken = copy_table(table, P=P, c=c)
    _, found = check(tmp_path, broken, "P-nonpositive")
    assert [(f.severity, sorted(map(tuple, f.indices.tolist()))) for f in found] == [
        ("warning", [(10, 10), (11, 10)])
    ]
    assert found[0].stats["zero"] == 1
    assert found[0].stats["negative"] == 1
    _, found = check(tmp_path, broken, "c-nonpositive")
    assert [f.indices.tolist() for f in found] == [[[12, 3]]]


def test_all_zero_entropy_is_reported_and_entropy_physics_skipped(tmp_path):
    table = copy_table(ideal_gas(), s=np.zeros((48, 40)))
    report = validate_file(write_sesame(tmp_path / "t.txt", table))
    (finding,) = [f for f in report.findings if f.check == "s-zero"]
    assert finding.severity == "warning"
    assert finding.indices.shape == (48 * 40, 2)
    assert report.checks["maxwell"].startswith("not run")
    assert report.checks["s-monotonic-T"].startswith("not run")


def test_outliers_find_an_isolated_spike_and_only_it(tmp_path):
    table = ideal_gas()
    s = table.s.copy()
    s[20, 15] *= 1e8
    P = table.P.copy()
    P[30, 25] *= 1e-7
    _, found = check(tmp_path, copy_table(table, s=s, P=P), "outliers")
    by_quantity = {f.stats["quantity"]: f for f in found}
    assert set(by_quantity) == {"s", "P"}
    assert by_quantity["s"].indices.tolist() == [[20, 15]]
    assert by_quantity["P"].indices.tolist() == [[30, 25]]
    assert np.isclose(by_quantity["s"].stats["max_decades"], 8, atol=0.1)
    # A spike under the threshold (here 9 decades) is not one.
    _, quieter = check(tmp_path, copy_table(table, s=s), "outliers", outliers=9)
    assert quieter == []


def test_outliers_ignore_steps_that_are_not_isolated(tmp_path):
    table = ideal_gas()
    P = table.P.copy()
    P[25:, :] *= 1e9  # a jump across a whole band: not a spike
    _, found = check(tmp_path, copy_table(table, P=P), "outliers")
    assert found == []


@pytest.mark.parametrize(
    ("release", "severity", "changes_swift"),
    [
        ("v2025.04", "warning", True),
        ("v2025.10", "warning", True),
        ("v2026.01", "info", False),
        ("v2026.04", "info", False),
    ],
)
def test_non_zero_first_entries_matter_only_to_releases_that_drop_them(
    tmp_path, release, severity, changes_swift
):
    table = ideal_gas()
    rho = table.rho.copy()
    rho[0] = 0.05
    report, found = check(tmp_path, copy_table(table, rho=rho), "grid-first-entry", swift_version=release)
    (finding,) = found
    assert report.swift_version == release
    assert finding.severity == severity
    assert finding.changes_swift is changes_swift
    assert "rho[0] = 0.05" in finding.message
    assert release in finding.message
    assert finding.line == 15
    assert set(finding.indices[:, 0].tolist()) == {0}


def test_unknown_swift_release_is_refused_before_reading(tmp_path):
    with pytest.raises(EosToolError, match=r"v2025\.04, v2025\.10, v2026\.01, v2026\.04"):
        validate_file(tmp_path / "missing.txt", swift_version="v2024.01")


def test_negative_and_repeated_grid_entries_are_errors(tmp_path):
    table = ideal_gas()
    T = table.T.copy()
    T[5] = T[4]
    T[9] = -1.0
    _, found = check(tmp_path, copy_table(table, T=T), "grid-monotonic")
    (finding,) = found
    assert "T[9] = -1 is not positive" in finding.message
    assert "T[5]" in finding.message
    assert finding.line == 16
    assert sorted(set(finding.indices[:, 1].tolist())) == [5, 9]


# --- HM80 -------------------------------------------------------------------------------------------


def hm80_check(tmp_path, table: HM80Table, name: str):
    path = tmp_path / "t_hm80.txt"
    path.write_text(hm80_text(table))
    report = validate_file(path, material="HM80_rock", select=[name])
    return report, [f for f in report.findings if f.check == name]


def hm80_copy(table: HM80Table, **changes) -> HM80Table:
    arrays = {"P": table.P.copy(), "T": table.T.copy(), **changes}
    return HM80Table(
        table.log_rho_min,
        table.log_rho_max,
        table.log_u_min,
        table.log_u_max,
        version_date=table.version_date,
        header=table.header,
        **arrays,
    )


def test_hm80_nonpositive_pressure_is_an_error(tmp_path):
    table = ideal_gas_hm80()
    P = table.P.copy()
    P[3, 4] = -1.0
    report, found = hm80_check(tmp_path, hm80_copy(table, P=P), "P-nonpositive")
    (finding,) = found
    assert finding.severity == "error"
    assert finding.indices.tolist() == [[3, 4]]
    assert finding.line == 14 + 3  # the P block starts on line 14, one density per line
    assert report.swift_loads  # SWIFT loads it; its look-ups near the point are NaN


def test_hm80_grid_must_increase(tmp_path):
    table = ideal_gas_hm80()
    flipped = HM80Table(
        table.log_rho_max,
        table.log_rho_min,
        table.log_u_min,
        table.log_u_max,
        P=table.P,
        T=table.T,
        version_date=20230710,
        header=table.header,
    )
    _, found = hm80_check(tmp_path, flipped, "grid-monotonic")
    assert found[0].severity == "error"
    assert "ln rho" in found[0].message
    assert found[0].line == 13


def test_hm80_temperature_beyond_float32_is_an_error_swift_does_not_read(tmp_path):
    table = ideal_gas_hm80()
    T = table.T.copy()
    T[1, 1] = 1e40
    report, found = hm80_check(tmp_path, hm80_copy(table, T=T), "float32-range")
    assert [f.indices.tolist() for f in found] == [[[1, 1]]]
    assert not found[0].swift_fails
    assert report.swift_loads


def test_axis_spikes_are_the_decades_above_or_below_both_neighbours_of_one_sign():
    from eostool.validate.values import _axis_spikes

    rng = np.random.default_rng(5)
    log = rng.normal(scale=2.0, size=(12, 9))
    log[rng.random(log.shape) < 0.1] = np.nan
    sign = np.where(rng.random(log.shape) < 0.8, 1.0, -1.0)
    for axis in (0, 1):
        found = _axis_spikes(log, sign, axis)
        view, s = (log, sign) if axis == 0 else (log.T, sign.T)
        expected = np.zeros(view.shape)
        for i in range(1, view.shape[0] - 1):
            for j in range(view.shape[1]):
                b, c, a = view[i - 1, j], view[i, j], view[i + 1, j]
                if not (s[i - 1, j] == s[i, j] == s[i + 1, j]) or np.isnan([a, b, c]).any():
                    continue
                if c > max(a, b):
                    expected[i, j] = c - max(a, b)
                elif c < min(a, b):
                    expected[i, j] = c - min(a, b)
        np.testing.assert_allclose(found if axis == 0 else found.T, expected, rtol=0, atol=1e-12)
