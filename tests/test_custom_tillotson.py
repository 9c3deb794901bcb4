"""Custom Tillotson (Til_custom_0..9, IDs 190-199) end to end: write a parameter file, validate it,
query, tabulate and plot it, and print SWIFT's parameter-file lines for it."""

from __future__ import annotations

import csv
import io
from dataclasses import fields

import numpy as np
import pytest
from click.testing import CliRunner

import eostool
from eostool.cli.main import cli
from eostool.eos.tillotson import PARAMS
from eostool.formats.registry import detect
from eostool.formats.tillotson_params import FIELDS, scan_tillotson_params
from eostool.validate import validate_file


def run(*args):
    return CliRunner().invoke(cli, [*args])


@pytest.fixture
def granite_file(tmp_path):
    path = tmp_path / "my_til.txt"
    result = run("convert", "Til_granite", "--to", "tillotson-params", "-o", str(path))
    assert result.exit_code == 0, result.output
    return path


@pytest.mark.parametrize("name", sorted(PARAMS))
def test_written_file_reads_back_in_swifts_float32_to_the_built_in_numbers(tmp_path, name):
    path = tmp_path / f"{name}.txt"
    assert run("convert", name, "--to", "tillotson-params", "-o", str(path)).exit_code == 0
    scan = scan_tillotson_params(path.read_text())  # SWIFT's fscanf("%f") grammar
    assert scan.error is None
    built_in = [getattr(PARAMS[name], f.name) for f in fields(PARAMS[name])][: len(FIELDS)]
    # set_Til_<name> assigns float literals; fscanf("%f") of the written text gives the same floats
    np.testing.assert_array_equal(np.float32(scan.values), np.float32(built_in))
    assert detect(path).name == "tillotson_params"


def test_query_reads_a_parameter_file_as_Til_custom_0_without_material(granite_file):
    result = run("query", str(granite_file), "--rho", "3000", "--u", "1e6", "--format", "csv")
    assert result.exit_code == 0, result.output
    row = next(csv.DictReader(io.StringIO(result.output)))
    granite = eostool.material("Til_granite")
    assert float(row["P"]) == granite.pressure(3000.0, 1e6)
    assert float(row["T"]) == granite.temperature(3000.0, 1e6)
    assert eostool.material(granite_file).info.name == "Til_custom_0"
    assert eostool.api.identify_material(granite_file, "Til_custom_4").id == 194


def test_material_option_names_the_custom_slot_and_refuses_a_built_in(granite_file):
    ok = run("query", str(granite_file), "--material", "Til_custom_3", "--rho", "3000", "--u", "1e6")
    assert ok.exit_code == 0, ok.output
    refused = run("query", str(granite_file), "--material", "Til_granite", "--rho", "3000", "--u", "1e6")
    assert refused.exit_code == 1
    assert "reads no table" in refused.output


def test_validate_says_swift_loads_a_good_parameter_file(granite_file):
    report = validate_file(granite_file)
    assert report.format == "tillotson_params"
    assert (report.material, report.material_id) == ("Til_custom_0", 190)
    assert report.swift_loads
    assert report.status == "ok"
    assert report.checks["tillotson-read"] == report.checks["tillotson-physics"] == "run"
    result = run("validate", str(granite_file))
    assert result.exit_code == 0, result.output
    assert "would load it as material ID 190 (Til_custom_0)" in result.output


@pytest.mark.parametrize(
    ("old", "new", "check", "line", "words", "loads"),
    [
        ("1.6e+07 3500000 1.8e+07", "1.6e+07 3.5e7 1.8e7", "tillotson-physics", 7, "u_iv must be less", True),
        ("\n0 0 0.01", "\n0.9 0.95 0.01", "tillotson-physics", 8, "0 <= eta_zero <= eta_min <= 1", True),
        ("\n2680 ", "\n-2680 ", "tillotson-physics", 6, "rho_0 must be > 0", True),
        ("0.01 790", "-1 790", "tillotson-physics", 8, "P_min must be >= 0", True),
        ("0.01 790", "0.01 0", "tillotson-physics", 8, "C_V must be > 0", True),
        ("1.3 1.8e+10 1.8e+10", "1.3 1.8e+10 nan", "tillotson-physics", 6, "B = nan: value is not", True),
        ("1.3 1.8e+10 1.8e+10", "1.3 1.8e+10 1e39", "tillotson-read", 6, "beyond float32", True),
        ("3500000", "3,5e6", "tillotson-read", 7, "cannot read ',5e6' as u_cv", False),
        ("\n100 1e+05 1 1e+05", "\n100 1e+05 1", "tillotson-read", 9, "found 17", False),
    ],
)  # fmt: skip
def test_validate_names_the_line_and_the_rule(granite_file, old, new, check, line, words, loads):
    text = granite_file.read_text()
    assert old in text
    granite_file.write_text(text.replace(old, new))
    report = validate_file(granite_file)
    found = [f for f in report.findings if f.check == check and f.severity == "error"]
    assert found, report.findings
    assert found[0].line == line
    assert words in found[0].message
    assert report.swift_loads is loads
    assert run("validate", str(granite_file)).exit_code == 1
    # what validate says SWIFT loads, eostool reads, and the other way round
    readable = run("query", str(granite_file), "--rho", "3000", "--u", "1e6").exit_code == 0
    assert readable is loads


def test_a_parameter_file_tabulates_to_a_swift_table(granite_file, tmp_path):
    out = tmp_path / "granite_table.txt"
    result = run("convert", str(granite_file), "--to", "swift", "--rho-grid", "270:10800:12",
                 "--T-grid", "100:1e5:8", "-o", str(out))  # fmt: skip
    assert result.exit_code == 0, result.output
    table = eostool.read_table(out)
    granite = eostool.material("Til_granite")
    i, j = 5, 4  # a node: the table holds the material's own values there
    assert table.P[i, j] == pytest.approx(
        granite.pressure_from_temperature(table.rho[i], table.T[j]), rel=1e-6
    )


def test_a_parameter_file_plots(granite_file, tmp_path):
    out = tmp_path / "map.png"
    result = run("plot", "map", str(granite_file), "-o", str(out))
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_fetch_prints_swift_parameter_lines_for_custom_files(granite_file, tmp_path):
    result = run("fetch", "--swift-params", f"Til_custom_0={granite_file}", "custom_2=t.txt", "Til_granite")
    assert result.exit_code == 0, result.output
    lines = [line.strip() for line in result.output.splitlines()]
    assert f"planetary_Til_custom_0_param_file: {granite_file}" in lines
    assert "planetary_use_custom_2: 1" in lines
    assert any(line.startswith("planetary_custom_2_table_file: /") for line in lines)
    assert "planetary_use_Til_granite: 1" in lines
    assert run("fetch", "--swift-params", "Til_granite=x.txt").exit_code == 1


def test_fetch_takes_a_published_table_file_name(tmp_path):
    result = run("fetch", "--data-dir", str(tmp_path), "--swift-params", "SESAME_iron_2140.txt")
    assert result.exit_code == 0, result.output
    assert f"planetary_SESAME_iron_table_file: {tmp_path / 'SESAME_iron_2140.txt'}" in result.output
