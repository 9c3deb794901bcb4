"""``eostool query`` from the command line: numbers, formats, files and errors."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest
from click.testing import CliRunner

import eostool
from eostool.cli.main import cli


def run(*args):
    return CliRunner().invoke(cli, ["query", *args])


def test_query_prints_P_c_T_with_units():
    result = run("Til_iron", "--rho", "7800", "--u", "1e6")
    assert result.exit_code == 0, result.output
    header, row = result.output.strip().splitlines()
    assert "P [Pa]" in header
    assert "c [m/s]" in header
    assert "T [K]" in header
    values = [float(x) for x in row.split()]
    assert values[2] == pytest.approx(1.44857149e10, rel=2e-5)
    assert values[3] == pytest.approx(4662.06348, rel=2e-5)
    assert values[4] == pytest.approx(2227.16821, rel=2e-5)


def test_csv_repeats_inputs_then_outputs_then_flags():
    result = run("Til_iron", "--rho", "7800,500", "--u", "1e6", "--format", "csv", "--flags")
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(io.StringIO(result.output)))
    assert list(rows[0]) == ["rho", "u", "P", "c", "T", "eos_flags"]
    assert float(rows[1]["rho"]) == 500.0
    assert float(rows[1]["P"]) == pytest.approx(0.01)  # the P_min floor
    assert "floor" in rows[1]["eos_flags"]


def test_json_output_matches_the_python_api():
    result = run("Til_water", "--rho", "998", "--u", "1e6", "--format", "json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.output)
    assert doc["material"] == "Til_water"
    assert doc["units"]["P"] == "Pa"
    point = doc["points"][0]
    assert point["P"] == eostool.material("Til_water").pressure(998.0, 1e6)


def test_temperature_lookups_give_P_and_u():
    result = run("Til_iron", "--rho", "8000", "--T", "300,1000", "--format", "csv")
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(io.StringIO(result.output)))
    assert list(rows[0])[:3] == ["rho", "T", "P"]
    iron = eostool.material("Til_iron")
    assert float(rows[1]["u"]) == pytest.approx(iron.internal_energy_from_temperature(8000.0, 1000.0))


def test_grid_takes_every_combination():
    result = run("idg_def", "--rho", "1,2,3", "--u", "10,20", "--grid", "--format", "csv")
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(io.StringIO(result.output)))
    assert len(rows) == 6
    for row in rows:
        assert float(row["P"]) == pytest.approx((2.0 / 3.0) * float(row["rho"]) * float(row["u"]))


def test_input_csv_carries_extra_columns_and_writes_output_file(tmp_path):
    points = tmp_path / "points.csv"
    points.write_text("id,rho,u\na,7800,1e6\nb,10000,1e7\n")
    out = tmp_path / "out.csv"
    result = run("Til_iron", "--input", str(points), "--format", "csv", "-o", str(out))
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(out.open()))
    assert [r["id"] for r in rows] == ["a", "b"]
    assert float(rows[1]["P"]) == pytest.approx(1.85895584e11, rel=2e-5)
    again = run("Til_iron", "--input", str(points), "-o", str(out))
    assert again.exit_code == 1
    assert "exists" in again.output
    assert "--force" in again.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--rho", "abc", "--u", "1"], "'abc' is not a number"),
        (["--rho", "-5", "--u", "1"], "density must be positive"),
        (["--rho", "1", "--u", "-1"], "must not be negative"),
        (["--rho", "", "--u", "1"], "needs numbers"),
        (["--rho", "1,2,3", "--u", "1,2"], "--grid"),
        (["--rho", "1"], "exactly one of --u and --T"),
    ],
)
def test_bad_values_are_usage_errors(args, message):
    result = run("Til_iron", *args)
    assert result.exit_code == 2
    assert message in result.output


def test_bad_points_file_names_file_and_line(tmp_path):
    points = tmp_path / "points.csv"
    points.write_text("rho,u\n7800,1e6\n7800,lots\n")
    result = run("Til_iron", "--input", str(points))
    assert result.exit_code == 1
    assert f"{points}, line 3" in result.output
    assert "'lots' is not a number" in result.output
    assert "Traceback" not in result.output


def test_missing_table_says_fetch_or_table(tmp_path):
    result = run("ANEOS_iron", "--rho", "8000", "--u", "1e6", "--data-dir", str(tmp_path))
    assert result.exit_code == 1
    assert "eostool fetch ANEOS_iron" in result.output
    assert "--table" in result.output


def test_sesame_table_query_matches_swift(real_table):
    path = real_table("swift/SESAME_iron_2140.txt")
    result = run(
        "SESAME_iron", "--table", str(path), "--rho", "5361.81299", "--u", "4851843", "--format", "json"
    )
    assert result.exit_code == 0, result.output
    point = json.loads(result.output)["points"][0]
    assert point["P"] == pytest.approx(8.20600986e9, rel=2e-5)
    assert point["c"] == pytest.approx(5547.35547, rel=2e-5)
    assert point["T"] == pytest.approx(7853.85303, rel=2e-5)


def test_table_file_as_material_with_explicit_material_option(real_table):
    path = real_table("swift/HM80_ice.txt")
    result = run(
        str(path), "--material", "HM80_ice", "--rho", "719.692017", "--u", "523424.969", "--format", "csv"
    )
    assert result.exit_code == 0, result.output
    row = next(csv.DictReader(io.StringIO(result.output)))
    assert float(row["P"]) == pytest.approx(1.922672e9, rel=2e-5)
    assert float(row["c"]) == pytest.approx(1667.02319, rel=2e-5)


def test_output_suffix_chooses_the_format(tmp_path):
    out = tmp_path / "points.json"
    result = run("Til_iron", "--rho", "7800", "--u", "1e6", "-o", str(out))
    assert result.exit_code == 0, result.output
    assert json.loads(out.read_text())["points"][0]["rho"] == 7800.0
    assert "wrote 1 point to" in result.output


def test_flags_name_the_second_input(real_table):
    path = real_table("swift/SESAME_iron_2140.txt")
    result = run(str(path), "--rho", "1e9", "--T", "1e12", "--flags", "--format", "json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["points"][0]["eos_flags"] == ["rho_above", "T_above"]
    result = run(str(path), "--rho", "1e9", "--u", "1e6", "--flags", "--format", "csv")
    assert "rho_above" in result.output


def test_input_columns_keep_their_order(tmp_path):
    points = tmp_path / "points.csv"
    points.write_text("u,rho,label\n1e6,7800,a\n")
    result = run("Til_iron", "--input", str(points), "--format", "csv")
    assert result.exit_code == 0, result.output
    assert result.output.splitlines()[0] == "u,rho,label,P,c,T"


def test_a_repeated_column_in_the_points_file_is_an_error(tmp_path):
    points = tmp_path / "points.csv"
    points.write_text("rho,u,rho\n1,2,3\n")
    result = run("Til_iron", "--input", str(points))
    assert result.exit_code == 1
    assert "line 1: the header names column rho more than once" in result.output


def test_an_unknown_quantity_is_a_usage_error():
    result = run("Til_iron", "--rho", "7800", "--u", "1e6", "--quantities", "P,x")
    assert result.exit_code == 2
    assert "x: Til_iron gives P, c, T, gamma, cv, cp, KT, KS, alpha" in result.output


def test_precision_option_chooses_float64(real_table):
    path = real_table("swift/HM80_ice.txt")
    args = ("HM80_ice", "--table", str(path), "--rho", "719.692017", "--u", "523424.969", "--format", "json")
    swift_like = json.loads(run(*args).output)["points"][0]["P"]
    double = json.loads(run(*args, "--precision", "float64").output)["points"][0]["P"]
    assert swift_like == pytest.approx(1.922672e9, rel=1e-7)
    assert double == pytest.approx(1.922672e9, rel=2e-5)
    assert run(*args, "--precision", "float16").exit_code == 2


def test_non_finite_results_are_warned_about(real_table):
    path = real_table("swift/SESAME_iron_2140.txt")
    result = run("SESAME_iron", "--table", str(path), "--rho", "8000,8000", "--u", "1e6,1e39")
    assert result.exit_code == 0, result.output
    assert "1 of 2 points give inf or nan" in result.output
    assert "--precision float64" in result.output
    quiet = run("SESAME_iron", "--table", str(path), "--rho", "8000", "--u", "1e6")
    assert "inf or nan" not in quiet.output


def test_points_reading_held_or_floor_nodes_are_flagged_in_text_json_and_points_files(real_table, tmp_path):
    forsterite = real_table("swift/ANEOS_forsterite_S19.txt.gz")
    result = run(str(forsterite), "--rho", "6018", "--u", "1e6", "--flags", "--format", "json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["points"][0]["eos_flags"] == ["held"]  # issue 19's P = 36 GPa, T = 132 K
    iron = real_table("swift/ANEOS_iron_S20.txt.gz")
    points = tmp_path / "points.csv"
    points.write_text("rho,T\n7850,300\n8000,300\n7000,4000\n")
    out = tmp_path / "out.csv"
    result = run(str(iron), "--input", str(points), "--flags", "-o", str(out))
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert [r["eos_flags"] for r in rows] == ["floor", "floor", ""]  # P = 1e-21 Pa, the table's floor


def test_ranges_lin_and_log_for_any_input():
    result = run("Til_iron", "--rho", "3000:5000:5", "--u", "log:1e4:1e6:3", "--grid", "--format", "csv")
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(io.StringIO(result.output)))
    assert sorted({float(r["rho"]) for r in rows}) == [3000.0, 3500.0, 4000.0, 4500.0, 5000.0]
    assert sorted({float(r["u"]) for r in rows}) == pytest.approx([1e4, 1e5, 1e6])
    bad = run("Til_iron", "--rho", "log:0:10:3", "--u", "1")
    assert bad.exit_code == 2
    assert "log spacing needs MIN > 0" in bad.output


@pytest.mark.parametrize(
    ("pair", "values"),
    [
        (("--rho", "--P"), ("8000", "2e10")),
        (("--P", "--T"), ("2e10", "1000")),
        (("--P", "--u"), ("2e10", "1e6")),
    ],
)
def test_any_pair_on_the_command_line_meets_its_condition(pair, values):
    result = run("Til_iron", pair[0], values[0], pair[1], values[1], "--format", "json", "--flags",
                 "--quantities", "rho,u,T,P,gamma,KS")  # fmt: skip
    assert result.exit_code == 0, result.output
    point = json.loads(result.output)["points"][0]
    assert point["eos_flags"] == []
    iron = eostool.material("Til_iron")
    if "--T" in pair:
        assert iron.pressure_from_temperature(point["rho"], point["T"]) == pytest.approx(2e10, rel=1e-5)
    else:
        assert iron.pressure(point["rho"], point["u"]) == pytest.approx(2e10, rel=1e-5)
    assert json.loads(result.output)["units"]["KS"] == "Pa"


def test_a_pair_the_material_cannot_answer_is_one_line_exit_1():
    result = run("Til_iron", "--P", "1e9", "--s", "3")
    assert result.exit_code == 1
    assert "Til_iron cannot answer this pair: it has no entropy" in result.output
    assert result.output.count("\n") == 1
    misuse = run("Til_iron", "--u", "1e6", "--s", "3")
    assert misuse.exit_code == 2
    assert "--u and --s do not make a pair" in misuse.output


def test_help_lists_every_quantity_with_its_unit():
    result = run("--help")
    text = " ".join(result.output.split())
    for name in ("gamma [1]", "cv [J/K/kg]", "KT [Pa]", "alpha [1/K]", "dPdu_rho [kg/m^3]"):
        assert name in text


@pytest.mark.parametrize("material", ["Til_iron", "idg_def"])
def test_precision_reaches_the_analytic_models(material):
    # float64 is their default; --precision float32 gives SWIFT's float32 arithmetic, not a silent no-op
    from eostool.eos.ideal_gas import IdealGas
    from eostool.eos.tillotson import PARAMS, Tillotson

    def model(precision):
        if material == "idg_def":
            return IdealGas(precision=precision)
        return Tillotson(PARAMS[material], precision=precision)

    rho, u = 7800.0, 1.0e6
    answers = {}
    for precision in (None, "float32", "float64"):
        args = [material, "--rho", str(rho), "--u", str(u), "--quantities", "P", "--format", "json"]
        result = run(*args, *(["--precision", precision] if precision else []))
        assert result.exit_code == 0, result.output
        answers[precision] = json.loads(result.output)["points"][0]["P"]
    # text gives a float32 result to its 9 digits: read back as float32, the same number
    assert np.float32(answers["float32"]) == np.float32(model("float32").pressure(rho, u))
    assert answers[None] == answers["float64"] == model("float64").pressure(rho, u)
    assert answers["float32"] != answers["float64"]
