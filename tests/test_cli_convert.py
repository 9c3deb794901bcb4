"""``eostool convert`` from the command line: exit codes, outputs read back through the library."""

from __future__ import annotations

import gzip
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import eostool
from eostool.cli.main import cli
from eostool.model import HM80Table, SesameTable

TIL_GRID = ["--rho-grid", "1000:20000:6", "--T-grid", "100:1e4:5"]


def run(*args):
    return CliRunner().invoke(cli, ["convert", *map(str, args)])


def small_tables(tmp_path: Path, names=("Til_iron", "Til_granite", "Til_water")) -> list[Path]:
    (tmp_path / "in").mkdir(exist_ok=True)
    paths = []
    for name in names:
        path = tmp_path / "in" / f"{name}.txt"
        result = run(name, "--to", "swift", *TIL_GRID, "-o", path)
        assert result.exit_code == 0, result.output
        paths.append(path)
    return paths


def test_single_file_output_format_comes_from_the_suffix(real_table, tmp_path):
    source = real_table("swift/SESAME_iron_2140.txt")
    result = run(source, "-o", tmp_path / "iron.h5")
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == str(tmp_path / "iron.h5")
    result = run(tmp_path / "iron.h5", "-o", tmp_path / "iron.txt")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "iron.txt").read_bytes() == source.read_bytes()


def test_lanl_to_swift_warns_about_the_dropped_tables(real_table, tmp_path):
    result = run(real_table("lanl/matr_009999.ses"), "--to", "swift", "-o", tmp_path / "he.txt")
    assert result.exit_code == 0, result.output
    assert "LANL tables" in result.stderr
    assert "303, 304, 305, 306 are dropped" in result.stderr
    assert isinstance(eostool.read_table(tmp_path / "he.txt"), SesameTable)


def test_unknown_material_id_is_an_error_listing_the_ones_present(real_table, tmp_path):
    result = run(
        real_table("lanl/matr_009999.ses"), "--to", "swift", "--material-id", "42", "-o", tmp_path / "x.txt"
    )
    assert result.exit_code == 1
    assert "no material 42" in result.stderr
    assert "9999" in result.stderr
    assert not (tmp_path / "x.txt").exists()


def test_material_id_selects_one_material_of_a_multi_material_file(real_table, tmp_path):
    from eostool.convert.lanl import from_sesame_table
    from eostool.formats import lanl

    small = small_tables(tmp_path, ("Til_iron",))[0]
    combined = lanl.read(real_table("lanl/matr_009999.ses"))
    combined.materials[1234] = from_sesame_table(eostool.read_table(small), 1234).materials[1234]
    two = tmp_path / "two.ses"
    lanl.write(combined, two)

    result = run(two, "--to", "swift", "-o", tmp_path / "x.txt")
    assert result.exit_code == 1
    assert "several materials (9999, 1234)" in result.stderr
    assert "--material-id" in result.stderr

    result = run(two, "--to", "swift", "--material-id", "1234", "-o", tmp_path / "iron.txt")
    assert result.exit_code == 0, result.output
    np.testing.assert_allclose(
        eostool.read_table(tmp_path / "iron.txt").P, eostool.read_table(small).P, rtol=1e-8
    )

    result = run(two, "--to", "lanl", "--material-id", "1234", "-o", tmp_path / "one.ses")
    assert result.exit_code == 0, result.output
    assert eostool.read_table(tmp_path / "one.ses").material_ids == [1234]
    assert "only material 1234 is written; the input also holds 9999" in result.stderr


def test_material_id_numbers_a_lanl_output(real_table, tmp_path):
    result = run(real_table("swift/SESAME_water_7154.txt"), "--material-id", "123", "-o", tmp_path / "w.ses")
    assert result.exit_code == 0, result.output
    assert eostool.read_table(tmp_path / "w.ses").material_ids == [123]


def test_hm80_to_swift_says_why_it_makes_no_sense(real_table, tmp_path):
    result = run(real_table("swift/HM80_ice.txt"), "--to", "swift", "-o", tmp_path / "x.txt")
    assert result.exit_code == 1
    assert "no temperature axis" in result.stderr
    assert not (tmp_path / "x.txt").exists()


def test_batch_with_a_corrupt_file_converts_the_rest_and_exits_1(tmp_path):
    paths = small_tables(tmp_path)
    bad = tmp_path / "in" / "corrupt.txt"
    lines = paths[0].read_text().splitlines(keepends=True)
    bad.write_text("".join(lines[:20]) + "1.0e+00 oops 3.0e+00 4.0e+00\n" + "".join(lines[21:]))
    result = run(tmp_path / "in", "--to", "hdf5", "--out-dir", tmp_path / "out", "-j", "2")
    assert result.exit_code == 1
    assert "failed: " in result.stderr
    assert "corrupt.txt" in result.stderr
    assert "converted 3, skipped 0, failed 1" in result.stderr
    written = sorted(Path(line).name for line in result.stdout.split())
    assert written == ["Til_granite.h5", "Til_iron.h5", "Til_water.h5"]
    for path in paths:
        table = eostool.read_table(tmp_path / "out" / (path.stem + ".h5"))
        np.testing.assert_array_equal(table.u, eostool.read_table(path).u)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == written  # no temporary left


def test_existing_outputs_are_skipped_without_force_and_replaced_with_it(tmp_path):
    paths = small_tables(tmp_path, ("Til_iron", "Til_water"))
    out = tmp_path / "out"
    out.mkdir()
    (out / "Til_iron.h5").write_bytes(b"old")
    result = run(*paths, "--to", "hdf5", "--out-dir", out)
    assert result.exit_code == 0, result.output
    assert "skipped: " in result.stderr
    assert "use --force" in result.stderr
    assert "converted 1, skipped 1, failed 0" in result.stderr
    assert (out / "Til_iron.h5").read_bytes() == b"old"
    result = run(*paths, "--to", "hdf5", "--out-dir", out, "--force")
    assert result.exit_code == 0, result.output
    assert "converted 2, skipped 0, failed 0" in result.stderr
    assert isinstance(eostool.read_table(out / "Til_iron.h5"), SesameTable)


def test_dry_run_lists_the_plan_and_writes_nothing(tmp_path):
    paths = small_tables(tmp_path, ("Til_iron", "Til_water"))
    out = tmp_path / "out"
    out.mkdir()
    (out / "Til_water.h5").write_bytes(b"old")
    result = run(*paths, tmp_path / "missing.txt", "--to", "hdf5", "--out-dir", out, "--dry-run")
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert lines[0] == f"fail {tmp_path / 'missing.txt'}: no such file"
    assert lines[1] == f"convert {paths[0]} (swift) -> {out / 'Til_iron.h5'} (hdf5)"
    assert lines[2].startswith(f"skip {paths[1]}: ")
    assert "would convert 1, would skip 1, would fail 1" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["Til_water.h5"]


def test_tabulated_tillotson_custom_table_matches_query_at_its_nodes(tmp_path):
    out = tmp_path / "iron.txt"
    result = run("Til_iron", "--to", "swift", *TIL_GRID, "--version-date", "20240101", "-o", out)
    assert result.exit_code == 0, result.output
    table = eostool.read_table(out)
    assert table.version_date == 20240101
    assert table.header[0] == "# Material Til_iron, tabulated by eostool"
    iron = eostool.material("Til_iron")
    # the grid asked for, after a zero node (1e-5 x the next node to SWIFT v2026.04)
    np.testing.assert_allclose(table.rho, [0.0, *np.geomspace(1000.0, 20000.0, 6)], rtol=1e-8)
    np.testing.assert_allclose(table.T, [0.0, *np.geomspace(100.0, 1e4, 5)], rtol=1e-8)
    rho_at = np.where(table.rho > 0, table.rho, 1e-5 * table.rho[1])
    T_at = np.where(table.T > 0, table.T, 1e-5 * table.T[1])
    R, TT = np.meshgrid(rho_at, T_at, indexing="ij")
    np.testing.assert_allclose(table.P, iron.pressure_from_temperature(R, TT), rtol=1e-8)
    np.testing.assert_allclose(table.u, iron.internal_energy_from_temperature(R, TT), rtol=1e-8)
    np.testing.assert_allclose(table.c, iron.sound_speed(R, table.u), rtol=1e-8)
    np.testing.assert_array_equal(table.s, 0.0)
    # what `eostool query` evaluates, at a node
    i, j = 3, 2
    result = CliRunner().invoke(
        cli,
        [
            "query",
            "custom_0",
            "--table",
            str(out),
            "--rho",
            repr(float(table.rho[i])),
            "--T",
            repr(float(table.T[j])),
            "--format",
            "csv",
            "--precision",
            "float64",
        ],
    )
    assert result.exit_code == 0, result.output
    header, row = result.stdout.strip().splitlines()
    values = dict(zip(header.split(","), row.split(","), strict=True))
    assert float(values["P"]) == pytest.approx(table.P[i, j], rel=1e-8)


def test_tabulated_hm80_table_of_a_material(tmp_path):
    out = tmp_path / "water_hm80.txt"
    result = run(
        "Til_water",
        "--to",
        "hm80",
        "--rho-grid",
        "500:3000:10",
        "--u-grid",
        "1e4:1e7:12",
        "--hm80-material",
        "HM80_ice",
        "-o",
        out,
    )
    assert result.exit_code == 0, result.output
    table = eostool.read_table(out)
    assert isinstance(table, HM80Table)
    assert (table.num_rho, table.num_u) == (10, 12)
    assert table.header[0] == "# Material HM80_ice"


def test_a_material_name_converts_its_fetched_table_into_the_current_directory(
    real_table, tmp_path, monkeypatch
):
    data, cwd = tmp_path / "data", tmp_path / "cwd"
    data.mkdir()
    cwd.mkdir()
    (data / "SESAME_iron_2140.txt").write_bytes(real_table("swift/SESAME_iron_2140.txt").read_bytes())
    monkeypatch.chdir(cwd)
    runner = CliRunner(env={"EOSTOOL_DATA_DIR": str(data)})
    result = runner.invoke(cli, ["convert", "SESAME_iron", "--to", "hdf5"])
    assert result.exit_code == 0, result.output
    assert (cwd / "SESAME_iron_2140.h5").is_file()
    assert sorted(p.name for p in data.iterdir()) == ["SESAME_iron_2140.txt"]
    result = CliRunner(env={"EOSTOOL_DATA_DIR": str(tmp_path / "empty")}).invoke(
        cli, ["convert", "SESAME_iron", "--to", "hdf5"]
    )
    assert result.exit_code == 1
    assert "eostool fetch SESAME_iron" in result.stderr


def test_default_tabulation_name(tmp_path):
    result = run("Til_basalt", "--to", "swift", *TIL_GRID, "--out-dir", tmp_path)
    assert result.exit_code == 0, result.output
    assert (tmp_path / "Til_basalt_custom.txt").is_file()


def test_ideal_gas_tabulated_on_an_hm80_grid_checked_by_hand(tmp_path):
    out = tmp_path / "idg.txt"
    result = run(
        "idg_def",
        "--gamma",
        "1.4",
        "--to",
        "hm80",
        "--rho-grid",
        "1:100:3",
        "--u-grid",
        "1e4:1e6:3",
        "--hm80-material",
        "HM80_HHe",
        "-o",
        out,
    )
    assert result.exit_code == 0, result.output
    table = eostool.read_table(out)
    # ln rho = 0, ln 10, ln 100 and ln u = ln 1e4, ln 1e5, ln 1e6 (ends kept to 7 digits)
    rho, u = np.exp(table.log_rho), np.exp(table.log_u)
    np.testing.assert_allclose(rho, [1.0, 10.0, 100.0], rtol=1e-6)
    np.testing.assert_allclose(u, [1e4, 1e5, 1e6], rtol=1e-6)
    # P = (gamma - 1) rho u: 0.4 * 10 * 1e5 = 4e5 Pa at the middle node
    assert table.P[1, 1] == pytest.approx(0.4 * rho[1] * u[1], rel=1e-6)
    assert table.P[1, 1] == pytest.approx(4e5, rel=1e-5)
    np.testing.assert_allclose(table.P, 0.4 * rho[:, None] * u[None, :], rtol=1e-6)
    # SWIFT's ideal gas has no temperature: T = 0, and the header says so
    np.testing.assert_array_equal(table.T, 0.0)
    assert any("T = 0" in line for line in table.header)


def test_ideal_gas_on_rho_T_is_a_clear_error(tmp_path):
    result = run(
        "idg_def",
        "--to",
        "swift",
        "--rho-grid",
        "1:100:3",
        "--T-grid",
        "100:1e4:3",
        "-o",
        tmp_path / "idg.txt",
    )
    assert result.exit_code == 1
    assert "idg_def does not provide u(rho, T) and P(rho, T)" in result.stderr
    assert "--cv J/K/kg" in result.stderr
    assert "--u-grid" in result.stderr
    assert not (tmp_path / "idg.txt").exists()


def test_ideal_gas_with_a_heat_capacity_tabulates_on_rho_T(tmp_path):
    out = tmp_path / "idg.txt"
    grid = ["--rho-grid", "1:100:3", "--T-grid", "100:1e4:3"]
    result = run("idg_def", "--gamma", "1.4", "--cv", "1000", "--to", "swift", *grid, "-o", out)
    assert result.exit_code == 0, result.output
    table = eostool.read_table(out)
    np.testing.assert_allclose(table.rho, [0.0, 1.0, 10.0, 100.0], rtol=1e-8)
    np.testing.assert_allclose(table.T, [0.0, 100.0, 1000.0, 1e4], rtol=1e-8)
    # u = c_v T and P = (gamma - 1) rho c_v T: 0.4 * 10 * 1000 * 1000 = 4e6 Pa at (10 kg/m^3, 1000 K)
    assert table.P[2, 2] == pytest.approx(4e6, rel=1e-8)
    rho, T = table.rho[1:, None], table.T[None, 1:]  # the nodes asked for, after the zero nodes
    np.testing.assert_allclose(table.u[1:, 1:], 1000.0 * T * np.ones_like(rho), rtol=1e-8)
    np.testing.assert_allclose(table.P[1:, 1:], 0.4 * rho * 1000.0 * T, rtol=1e-8)
    # the zero nodes hold the values at 1e-5 x the next node
    assert table.P[0, 0] == pytest.approx(0.4 * 1e-5 * 1000.0 * 1e-3, rel=1e-8)


def test_the_hm80_help_example_asks_for_the_hm80_material(real_table, tmp_path):
    source = real_table("swift/SESAME_iron_2140.txt")
    out = tmp_path / "iron_hm80.txt"
    result = run(source, "--to", "hm80", "--u-grid", "1e4:1e9:100", "-o", out)
    assert result.exit_code == 1
    assert "--hm80-material HM80_HHe|HM80_ice|HM80_rock" in result.stderr
    assert not out.exists()
    assert "--u-grid 1e4:1e9:100 --hm80-material HM80_rock" in run("--help").output
    result = run(source, "--to", "hm80", "--u-grid", "1e4:1e9:100", "--hm80-material", "HM80_rock", "-o", out)
    assert result.exit_code == 0, result.output
    rock = eostool.material(out)  # readable as the HM80 material it stands in for
    assert rock.info.name == "HM80_rock"
    table = eostool.read_table(out)
    assert (table.num_rho, table.num_u) == (100, 100)


def test_hm80_material_mends_an_hm80_table_that_names_none(real_table, tmp_path):
    from eostool.convert.tabulate import resample_to_hm80, uniform_log_grid
    from eostool.formats.registry import write_table

    # what `--to hm80` wrote before it asked for the material: "# Material SESAME_iron, resampled ..."
    iron = eostool.read_table(real_table("swift/SESAME_iron_2140.txt"))
    grid = uniform_log_grid(1e3, 2e4, 5), uniform_log_grid(1e5, 1e8, 6)
    write_table(resample_to_hm80(iron, *grid), tmp_path / "old.txt", "hm80")
    assert (
        eostool.read_table(tmp_path / "old.txt").header[0] == "# Material SESAME_iron, resampled by eostool"
    )
    result = run(tmp_path / "old.txt", "--hm80-material", "HM80_rock", "-o", tmp_path / "mended.txt")
    assert result.exit_code == 0, result.output
    old, mended = eostool.read_table(tmp_path / "old.txt"), eostool.read_table(tmp_path / "mended.txt")
    assert mended.header[0] == "# Material HM80_rock"
    assert mended.header[1:] == old.header[1:]
    np.testing.assert_array_equal(mended.P, old.P)
    assert eostool.material(tmp_path / "mended.txt").info.name == "HM80_rock"


def test_an_existing_output_named_with_o_is_an_error_without_force(tmp_path):
    [path] = small_tables(tmp_path, ("Til_iron",))
    out = tmp_path / "iron.h5"
    out.write_bytes(b"old")
    result = run(path, "-o", out)
    assert result.exit_code == 1
    assert f"{out} exists; use --force" in result.stderr
    assert out.read_bytes() == b"old"
    result = run(path, "-o", out, "--force")
    assert result.exit_code == 0, result.output
    assert isinstance(eostool.read_table(out), SesameTable)


def test_a_mixed_hdf5_batch_goes_back_to_text_by_kind(real_table, tmp_path):
    sources = [real_table("swift/HM80_ice.txt"), real_table("swift/SESAME_iron_2140.txt")]
    result = run(*sources, "--to", "hdf5", "--out-dir", tmp_path / "h5")
    assert result.exit_code == 0, result.output
    result = run(tmp_path / "h5", "--to", "text", "--out-dir", tmp_path / "rt")
    assert result.exit_code == 0, result.output
    assert "converted 2, skipped 0, failed 0" in result.stderr
    for source in sources:
        assert (tmp_path / "rt" / source.name).read_bytes() == source.read_bytes()
    result = run(tmp_path / "h5", "--to", "swift", "--out-dir", tmp_path / "sw")
    assert result.exit_code == 1
    assert "HM80_ice.h5: cannot convert an HM80 table to swift" in result.stderr
    assert "use --to hm80 or --to text" in result.stderr
    assert "converted 1, skipped 0, failed 1" in result.stderr


def test_shipped_tables_to_hdf5_skip_what_is_already_hdf5(tmp_path):
    copy = tmp_path / "tables"
    shutil.copytree(Path(__file__).resolve().parent.parent / "tables", copy)
    result = run(copy, "--to", "hdf5", "--out-dir", tmp_path / "t5")
    assert result.exit_code == 0, result.output
    assert "converted 5, skipped 5, failed 0" in result.stderr
    assert f"skipped: {copy / 'Til_iron_custom.h5'}: already in HDF5 format" in result.stderr
    assert sorted(p.name for p in (tmp_path / "t5").iterdir()) == sorted(p.name for p in copy.glob("*.h5"))


def test_swift_to_lanl_warns_that_c_and_a_zero_s_are_dropped(tmp_path):
    [path] = small_tables(tmp_path, ("Til_iron",))  # Tillotson: s = 0
    result = run(path, "--to", "lanl", "--material-id", "5", "-o", tmp_path / "iron.ses")
    assert result.exit_code == 0, result.output
    assert "warning" in result.stderr
    assert "the sound speed c" in result.stderr
    assert "the entropy s (all zero" in result.stderr
    assert eostool.read_table(tmp_path / "iron.ses").material_ids == [5]


def test_a_gz_output_name_writes_gzipped_swift_text(real_table, tmp_path):
    source = real_table("swift/SESAME_iron_2140.txt")
    out = tmp_path / "iron.txt.gz"
    result = run(source, "-o", out)
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:2] == b"\x1f\x8b"
    assert gzip.decompress(out.read_bytes()) == source.read_bytes()
    np.testing.assert_array_equal(eostool.read_table(out).P, eostool.read_table(source).P)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["Til_iron", "--to", "swift", "--rho-grid", "1:2", "--T-grid", "1:2:3"], "expected MIN:MAX:N"),
        (["Til_iron", "--to", "swift", "--rho-grid", "5:1:3", "--T-grid", "1:2:3"], "strictly increasing"),
        (["Til_iron", "--to", "swift", "--rho-grid", "0:10:3", "--T-grid", "1:2:3"], "MIN > 0"),
        (["Til_iron", "--to", "swift", "--T-grid", "1:2:3"], "needs --rho-grid"),
        (["Til_iron", "--to", "hm80", *TIL_GRID], "give --u-grid"),
        (
            ["Til_iron", "--to", "swift", "--rho-grid", "1:2:3", "--T-grid", "1:2:3", "--u-grid", "1:2:3"],
            "not both",
        ),
        (["Til_iron", "--to", "swift"], "to tabulate the material give --rho-grid"),
        (["a.txt", "b.txt", "-o", "c.h5"], "-o names the output of one input"),
        (["a.txt", "-o", "c.csv"], "cannot tell the output format"),
        (["a.txt", "-o", "c.h5", "--out-dir", "d"], "not both"),
        (["Til_iron", *TIL_GRID, "-o", "c.txt", "--out-dir", "d"], "not both"),
        (["Til_iron", "--to", "swift", *TIL_GRID, "--version-date", "2024-01-01"], "YYYYMMDD"),
    ],
)
def test_misuse_exits_2_with_a_clear_message(args, message):
    result = run(*args)
    assert result.exit_code == 2, result.output
    assert message in result.stderr


def test_help_names_the_units():
    result = run("--help")
    assert result.exit_code == 0
    assert "kg/m^3" in result.output
    assert "$ eostool convert" in result.output
