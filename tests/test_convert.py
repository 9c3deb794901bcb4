"""The conversion library: round trips between formats, LANL units, coercion errors, batches."""

from __future__ import annotations

import gzip
import shutil
from pathlib import Path

import numpy as np
import pytest

import eostool
from eostool import convert as conv
from eostool.errors import OutputExistsError, UnsupportedError
from eostool.model import HM80Table, SesameTable

LANL_SAMPLE = "lanl/matr_009999.ses"


def options(to: str, **kwargs) -> conv.ConvertOptions:
    return conv.ConvertOptions(to=to, **kwargs)


# --- names and formats ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("name", "fmt"),
    [
        ("a.h5", "hdf5"),
        ("a.HDF5", "hdf5"),
        ("a.ses", "lanl"),
        ("a.txt", conv.TEXT),
        ("iron.txt.gz", conv.TEXT),  # write_table gzips a .gz name: the suffix before it is the format
        ("he.ses.GZ", "lanl"),
    ],
)
def test_output_format_follows_the_suffix(name, fmt):
    assert conv.target_format(None, name) == fmt


def test_to_wins_over_the_suffix_and_unknown_suffixes_are_errors():
    assert conv.target_format("lanl", "a.txt") == "lanl"
    with pytest.raises(UnsupportedError, match=r"cannot tell the output format from 'a\.csv'"):
        conv.target_format(None, "a.csv")
    with pytest.raises(UnsupportedError, match="--to"):
        conv.target_format(None, None)


@pytest.mark.parametrize(
    ("source", "to", "fmt", "name"),
    [
        ("ANEOS_iron_S20.txt.gz", "hdf5", "swift", "ANEOS_iron_S20.h5"),
        ("matr_009999.ses", "swift", "lanl", "matr_009999.txt"),
        ("HM80_ice.txt", "hdf5", "hm80", "HM80_ice.h5"),
        ("iron.h5", "swift", "hdf5", "iron.txt"),
        ("SESAME_iron_2140.txt", "hm80", "swift", "SESAME_iron_2140_hm80.txt"),
        ("NEW-SESAME-STD.TXT", "lanl", "stewart", "NEW-SESAME-STD.ses"),
    ],
)
def test_batch_output_names(source, to, fmt, name):
    assert conv.output_name(source, to, fmt) == name


# --- round trips ----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["swift/SESAME_iron_2140.txt", "swift/HM80_ice.txt"])
def test_text_to_hdf5_to_text_is_byte_exact(real_table, tmp_path, name):
    source = real_table(name)
    conv.convert_file(source, tmp_path / "t.h5", options("hdf5"))
    back = conv.convert_file(tmp_path / "t.h5", tmp_path / "back.txt", options(conv.TEXT))
    assert back.target_format == ("hm80" if "HM80" in name else "swift")
    assert (tmp_path / "back.txt").read_bytes() == source.read_bytes()


def test_swift_to_lanl_to_swift_keeps_rho_T_u_P_digit_for_digit(real_table, tmp_path):
    source = real_table("swift/SESAME_basalt_7530.txt")
    result = conv.convert_file(source, tmp_path / "b.ses", options("lanl"))
    assert result.target_format == "lanl"
    lanl_file = eostool.read_table(tmp_path / "b.ses")
    assert lanl_file.material_ids == [7530]  # the SESAME number in the file name
    conv.convert_file(tmp_path / "b.ses", tmp_path / "b.txt", options("swift"))
    original, back = eostool.read_table(source), eostool.read_table(tmp_path / "b.txt")
    # both formats keep 9 significant digits; the unit factors are powers of ten
    np.testing.assert_allclose(back.rho, original.rho, rtol=2e-9, atol=0)
    np.testing.assert_array_equal(back.T, original.T)
    np.testing.assert_allclose(back.u, original.u, rtol=2e-9, atol=0)
    np.testing.assert_allclose(back.P, original.P, rtol=2e-9, atol=0)


def test_lanl_to_lanl_carries_every_table_through(real_table, tmp_path):
    source = real_table(LANL_SAMPLE)
    conv.convert_file(source, tmp_path / "copy.ses", options("lanl"))
    assert (tmp_path / "copy.ses").read_bytes() == source.read_bytes()


def test_lanl_to_hdf5_to_lanl_keeps_table_301(real_table, tmp_path):
    source = real_table(LANL_SAMPLE)
    conv.convert_file(source, tmp_path / "he.h5", options("hdf5"))
    conv.convert_file(tmp_path / "he.h5", tmp_path / "he.ses", options("lanl"))
    first = eostool.read_table(source).material().table_301()
    again = eostool.read_table(tmp_path / "he.ses")
    assert again.material_ids == [9999]  # kept in the HDF5 provenance
    second = again.material().table_301()
    np.testing.assert_array_equal(second.rho, first.rho)
    np.testing.assert_array_equal(second.T, first.T)
    np.testing.assert_allclose(second.P, first.P, rtol=1e-15, atol=0)
    np.testing.assert_allclose(second.E, first.E, rtol=1e-15, atol=0)


def test_hm80_text_to_hdf5_keeps_every_value(real_table, tmp_path):
    source = real_table("swift/HM80_rock.txt")
    conv.convert_file(source, tmp_path / "rock.h5", options("hdf5"))
    a, b = eostool.read_table(source), eostool.read_table(tmp_path / "rock.h5")
    assert isinstance(b, HM80Table)
    np.testing.assert_array_equal(b.P, a.P)
    np.testing.assert_array_equal(b.T, a.T)
    assert (b.log_rho_min, b.log_u_max, b.version_date) == (a.log_rho_min, a.log_u_max, a.version_date)


# --- LANL -> SWIFT units, by hand -----------------------------------------------------------------
def test_lanl_to_swift_converts_units_as_computed_by_hand(real_table, tmp_path):
    source = real_table(LANL_SAMPLE)
    conv.convert_file(source, tmp_path / "he.txt", options("swift"))
    table = eostool.read_table(tmp_path / "he.txt")
    assert isinstance(table, SesameTable)
    # matr_009999.ses, table 301: line 15 ends with rho[17] = 1.91061232E-01 g/cm^3; lines 20-25
    # hold T = 0, 6, 12, 100, 290 K ...; line 28 ends with P[17, 0] = 2.93405283E-03 GPa; line 435
    # holds E[37, 26] = 1.08696790E+06 MJ/kg.
    assert table.rho[17] == pytest.approx(191.061232, rel=1e-12)  # x 1e3 kg/m^3 per g/cm^3
    np.testing.assert_array_equal(table.T[:5], [0.0, 6.0, 12.0, 100.0, 290.0])
    assert table.P[17, 0] == pytest.approx(2.93405283e6, rel=1e-12)  # x 1e9 Pa per GPa
    assert table.u[37, 26] == pytest.approx(1.08696790e12, rel=1e-12)  # x 1e6 J/kg per MJ/kg
    assert table.header[0] == "# Material LANL_9999"


def test_dropped_lanl_tables_are_reported_as_warnings(real_table, tmp_path):
    source = real_table(LANL_SAMPLE)
    messages = conv.convert_file(source, tmp_path / "he.h5", options("hdf5")).warnings
    assert any("303, 304, 305, 306 are dropped" in m for m in messages), messages


# --- conversions that make no sense --------------------------------------------------------------
@pytest.mark.parametrize("to", ["swift", "lanl"])
def test_hm80_to_a_rho_T_format_is_a_clear_error(real_table, tmp_path, to):
    source = real_table("swift/HM80_ice.txt")
    with pytest.raises(UnsupportedError, match=r"cannot convert an HM80 table to .*no temperature"):
        conv.convert_file(source, tmp_path / "x.out", options(to))
    assert not (tmp_path / "x.out").exists()


def test_existing_output_is_not_overwritten_without_force(real_table, tmp_path):
    source = real_table("swift/HM80_ice.txt")
    out = tmp_path / "ice.h5"
    out.write_bytes(b"keep me")
    with pytest.raises(OutputExistsError, match="--force"):
        conv.convert_file(source, out, options("hdf5"))
    assert out.read_bytes() == b"keep me"
    conv.convert_file(source, out, options("hdf5", force=True))
    assert isinstance(eostool.read_table(out), HM80Table)


# --- resampling to HM80 ---------------------------------------------------------------------------
def test_sesame_table_resampled_to_hm80_on_the_given_grid(real_table, tmp_path):
    source = real_table("swift/SESAME_iron_2140.txt")
    opts = options("hm80", rho_grid=(1000.0, 20000.0, 30), u_grid=(1e5, 1e8, 40), hm80_material="HM80_rock")
    conv.convert_file(source, tmp_path / "iron_hm80.txt", opts)
    table = eostool.read_table(tmp_path / "iron_hm80.txt")
    assert isinstance(table, HM80Table)
    assert (table.num_rho, table.num_u) == (30, 40)
    assert table.log_rho_min == pytest.approx(np.log(1000.0), abs=1e-6)
    assert table.log_u_max == pytest.approx(np.log(1e8), abs=1e-6)
    # the values are SWIFT's SESAME look-ups at the nodes
    iron = eostool.material("SESAME_iron", table=source, precision="float64")
    rho, u = np.exp(table.log_rho)[:, None], np.exp(table.log_u)[None, :]
    expected = iron.pressure(rho, u)
    ok = expected > 0
    np.testing.assert_allclose(table.P[ok], expected[ok], rtol=1e-6)  # HM80 text keeps 7 digits
    np.testing.assert_allclose(table.T, iron.temperature(rho, u), rtol=1e-6)
    assert table.header[0] == "# Material HM80_rock"


def test_resampling_to_hm80_without_an_hm80_material_is_refused(real_table, tmp_path):
    # the # Material line of an HM80 table fixes its sound-speed rule: without one of SWIFT's three
    # HM80 materials there, neither SWIFT nor eostool.material() could use the output
    source = real_table("swift/SESAME_iron_2140.txt")
    with pytest.raises(UnsupportedError, match=r"--hm80-material HM80_HHe\|HM80_ice\|HM80_rock"):
        conv.convert_file(source, tmp_path / "x.txt", options("hm80", u_grid=(1e4, 1e9, 20)))
    assert not (tmp_path / "x.txt").exists()
    plan = conv.plan_batch([source], options("hm80"), out_dir=tmp_path)  # known before reading it
    assert plan[0].status == "failed"
    assert "--hm80-material" in plan[0].reason
    opts = options("hm80", hm80_material="SESAME_iron")  # not an HM80 material
    with pytest.raises(UnsupportedError, match="--hm80-material"):
        conv.convert_file(source, tmp_path / "x.txt", opts)


def test_sesame_table_resampled_to_hm80_spans_the_table_by_default(real_table, tmp_path):
    source = real_table("swift/SESAME_water_7154.txt")
    conv.convert_file(source, tmp_path / "w.txt", options("hm80", hm80_material="HM80_ice"))
    table = eostool.read_table(tmp_path / "w.txt")
    water = eostool.read_table(source)
    assert (table.num_rho, table.num_u) == (100, 100)
    assert table.log_rho_max == pytest.approx(np.log(water.rho.max()), abs=1e-5)
    assert table.log_u_min == pytest.approx(np.log(water.u[water.u > 0].min()), abs=1e-5)


# --- tabulated Tillotson tables read back as custom tables ----------------------------------------
def test_tabulated_tillotson_table_reproduces_the_model_at_its_nodes(tmp_path):
    iron = eostool.material("Til_iron")
    rho, T = [2000.0, 5000.0, 7800.0, 12000.0, 20000.0], [100.0, 500.0, 2000.0, 10000.0]
    path = tmp_path / "iron.txt"
    conv.tabulate_material(iron, path, options("swift"), rho_T=(rho, T), version_date=20250101)
    custom = eostool.material("custom_0", table=path, precision="float64")
    R, TT = np.meshgrid(rho, T, indexing="ij")
    P_model = iron.pressure_from_temperature(R, TT)
    u_model = iron.internal_energy_from_temperature(R, TT)
    # %.8e keeps 9 significant digits
    np.testing.assert_allclose(custom.pressure_from_temperature(R, TT), P_model, rtol=1e-8)
    np.testing.assert_allclose(custom.internal_energy_from_temperature(R, TT), u_model, rtol=1e-8)
    # P(rho, u) at the nodes the file holds, wherever SWIFT's look-up interpolates: u within the next
    # density's u range (below it SWIFT falls back to the lower-T node; see the Sesame core).
    u_nodes = eostool.read_table(path).u[1:, 1:]  # after the zero placeholder nodes
    interpolates = np.ones(u_nodes.shape, dtype=bool)
    interpolates[:-1] = u_nodes[:-1] >= u_nodes[1:, :1]
    assert interpolates.sum() >= 10
    P_custom = custom.pressure(R, u_nodes)
    np.testing.assert_allclose(P_custom[interpolates], P_model[interpolates], rtol=1e-8)
    c_custom = custom.sound_speed(R, u_nodes)
    np.testing.assert_allclose(c_custom[interpolates], iron.sound_speed(R, u_model)[interpolates], rtol=1e-8)
    assert eostool.identify_material(path).name == "custom_0"
    table = eostool.read_table(path)
    assert table.version_date == 20250101
    np.testing.assert_array_equal(table.rho, [0.0, *rho])
    np.testing.assert_array_equal(table.T, [0.0, *T])


def test_tabulated_hm80_table_of_tillotson_reads_back_as_hm80(tmp_path):
    water = eostool.material("Til_water")
    grid = ((500.0, 3000.0, 20), (1e4, 1e7, 30))
    conv.tabulate_material(
        water, tmp_path / "w.txt", options("hm80", hm80_material="HM80_ice"), hm80_grid=grid
    )
    table = eostool.read_table(tmp_path / "w.txt")
    rho, u = np.exp(table.log_rho)[:, None], np.exp(table.log_u)[None, :]
    np.testing.assert_allclose(table.P, water.pressure(rho, u), rtol=1e-6)
    hm80 = eostool.material(tmp_path / "w.txt", precision="float64")  # its # Material line says HM80_ice
    assert hm80.info.name == "HM80_ice"
    np.testing.assert_allclose(hm80.pressure(rho, u), water.pressure(rho, u), rtol=1e-5)


def test_tabulating_an_hm80_table_needs_an_hm80_material(tmp_path):
    water = eostool.material("Til_water")
    grid = ((500.0, 3000.0, 5), (1e4, 1e7, 5))
    with pytest.raises(UnsupportedError, match=r"tabulating Til_water on an HM80 grid.*--hm80-material"):
        conv.tabulate_material(water, tmp_path / "w.txt", options("hm80"), hm80_grid=grid)
    assert not (tmp_path / "w.txt").exists()


# --- batches --------------------------------------------------------------------------------------
def _small_tables(tmp_path: Path, n: int = 3) -> list[Path]:
    """A few small SWIFT tables, tabulated here from Tillotson."""
    paths = []
    for i, name in enumerate(["Til_iron", "Til_granite", "Til_water"][:n]):
        path = tmp_path / "in" / f"t{i}.txt"
        conv.tabulate_material(
            eostool.material(name), path, options("swift"), rho_T=([1e3, 2e3, 4e3], [100.0, 1e3])
        )
        paths.append(path)
    return paths


def _corrupt(path: Path) -> Path:
    text = path.read_text().splitlines(keepends=True)
    path.write_text("".join(text[:-2]) + "1.0e+00 2.0e+00\n")  # the last row lacks numbers
    return path


def test_batch_converts_the_good_files_and_reports_the_corrupt_one(tmp_path):
    paths = _small_tables(tmp_path)
    bad = tmp_path / "in" / "bad.txt"
    bad.write_text(paths[0].read_text())
    _corrupt(bad)
    opts = options("hdf5")
    plan = conv.plan_batch([tmp_path / "in"], opts, out_dir=tmp_path / "out")
    assert [item.status for item in plan] == ["convert"] * 4
    results = conv.run_batch(plan, opts, jobs=1)
    status = {item.source.name: item.status for item in results}
    assert status == {
        "bad.txt": "failed",
        "t0.txt": "converted",
        "t1.txt": "converted",
        "t2.txt": "converted",
    }
    failed = next(item for item in results if item.status == "failed")
    assert "bad.txt" in failed.reason
    assert not (tmp_path / "out" / "bad.h5").exists()
    for i, path in enumerate(paths):
        a, b = eostool.read_table(path), eostool.read_table(tmp_path / "out" / f"t{i}.h5")
        np.testing.assert_array_equal(b.P, a.P)
    line, details = conv.summarise(results)
    assert line == "converted 3, skipped 0, failed 1"
    assert len(details) == 1
    assert details[0].startswith("failed: ")


def test_batch_in_worker_processes_gives_the_same_files(tmp_path):
    paths = _small_tables(tmp_path)
    opts = options("hdf5")
    serial = conv.run_batch(conv.plan_batch(paths, opts, out_dir=tmp_path / "a"), opts, jobs=1)
    parallel = conv.run_batch(conv.plan_batch(paths, opts, out_dir=tmp_path / "b"), opts, jobs=2)
    assert [r.status for r in parallel] == [r.status for r in serial] == ["converted"] * 3
    for path in paths:
        name = path.stem + ".h5"
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_plan_skips_existing_outputs_and_refuses_to_overwrite_inputs(tmp_path):
    paths = _small_tables(tmp_path, 2)
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "t0.h5").write_bytes(b"old")
    plan = conv.plan_batch(paths, options("hdf5"), out_dir=tmp_path / "out")
    assert [(item.status, item.source.name) for item in plan] == [
        ("skipped", "t0.txt"),
        ("convert", "t1.txt"),
    ]
    assert "exists; use --force" in plan[0].reason
    forced = conv.plan_batch(paths, options("hdf5", force=True), out_dir=tmp_path / "out")
    assert [item.status for item in forced] == ["convert", "convert"]
    same = conv.plan_batch(paths[:1], options("swift", force=True), output=paths[0])
    assert same[0].status == "failed"
    assert "overwrite the input" in same[0].reason


def test_an_explicit_existing_output_fails_where_a_batch_output_is_skipped(tmp_path):
    [path] = _small_tables(tmp_path, 1)
    out = tmp_path / "t0.h5"
    out.write_bytes(b"old")
    [single] = conv.plan_batch([path], options("hdf5"), output=out)
    assert (single.status, single.reason) == ("failed", f"{out} exists; use --force to overwrite it")
    [batch] = conv.plan_batch([path], options("hdf5"), out_dir=tmp_path)
    assert batch.status == "skipped"
    [forced] = conv.plan_batch([path], options("hdf5", force=True), output=out)
    assert forced.status == "convert"


def test_a_batch_skips_inputs_already_in_the_target_format(tmp_path):
    # a copy of the shipped tables/: each stem as .txt and .h5, which both used to map to one .h5
    shipped = Path(__file__).resolve().parent.parent / "tables"
    copy = tmp_path / "tables"
    shutil.copytree(shipped, copy)
    opts = options("hdf5")
    plan = conv.plan_batch([copy], opts, out_dir=tmp_path / "t5")
    texts = sorted(p.name for p in copy.glob("*.txt"))
    assert len(texts) == 5
    status = {item.source.name: (item.status, item.reason) for item in plan}
    for text in texts:
        h5 = text.removesuffix(".txt") + ".h5"
        assert status[text] == ("convert", "")
        assert status[h5] == ("skipped", "already in HDF5 format")
    results = conv.run_batch(plan, opts)
    assert conv.summarise(results)[0] == "converted 5, skipped 5, failed 0"
    for text in texts:
        h5 = text.removesuffix(".txt") + ".h5"
        a, b = eostool.read_table(tmp_path / "t5" / h5), eostool.read_table(copy / h5)
        np.testing.assert_array_equal(a.P, b.P)
        assert a.header == b.header
    # and back: the .txt are already text, each .h5 gives its text back byte for byte
    text_opts = options(conv.TEXT)
    back = conv.run_batch(conv.plan_batch([copy], text_opts, out_dir=tmp_path / "rt"), text_opts)
    assert conv.summarise(back)[0] == "converted 5, skipped 5, failed 0"
    for text in texts:
        assert (tmp_path / "rt" / text).read_bytes() == (copy / text).read_bytes()


def test_two_inputs_with_one_output_the_first_wins_and_the_other_is_skipped(tmp_path):
    [first] = _small_tables(tmp_path, 1)
    second = tmp_path / "other" / first.name
    second.parent.mkdir()
    second.write_bytes(first.read_bytes())
    plan = conv.plan_batch([first, second], options("hdf5"), out_dir=tmp_path / "out")
    assert [item.status for item in plan] == ["convert", "skipped"]
    assert (
        plan[1].reason == f"{first} converts to {tmp_path / 'out' / 't0.h5'} already (the first input wins)"
    )
    line, details = conv.summarise(conv.run_batch(plan, options("hdf5")))
    assert line == "converted 1, skipped 1, failed 0"
    assert details == [f"skipped: {second}: {plan[1].reason}"]


def test_lanl_to_lanl_in_a_batch_converts_only_to_select_a_material(real_table, tmp_path):
    source = real_table(LANL_SAMPLE)
    [plain] = conv.plan_batch([source], options("lanl"), out_dir=tmp_path)
    assert (plain.status, plain.reason) == ("skipped", "already in LANL SESAME format")
    [chosen] = conv.plan_batch([source], options("lanl", material_id=9999), out_dir=tmp_path)
    assert chosen.status == "convert"


def test_a_gzipped_input_in_the_target_format_is_decompressed_not_skipped(tmp_path):
    [path] = _small_tables(tmp_path, 1)
    packed = tmp_path / "packed" / "t0.txt.gz"
    packed.parent.mkdir()
    packed.write_bytes(gzip.compress(path.read_bytes()))
    opts = options("swift")
    [item] = conv.run_batch(conv.plan_batch([packed], opts, out_dir=tmp_path / "out"), opts)
    assert item.status == "converted", item.reason
    assert (tmp_path / "out" / "t0.txt").read_bytes() == path.read_bytes()


def test_plan_reports_inputs_that_name_nothing(tmp_path):
    plan = conv.plan_batch([tmp_path / "nope.txt", str(tmp_path / "*.ses"), tmp_path], options("hdf5"))
    assert [(item.status, item.reason) for item in plan] == [
        ("failed", "no such file"),
        ("failed", "no file matches this pattern"),
        ("failed", "no table files in this directory"),
    ]


def test_directories_expand_to_their_table_files_only(tmp_path):
    _small_tables(tmp_path, 2)
    (tmp_path / "in" / "notes.md").write_text("# not a table\n")
    (tmp_path / "in" / ".hidden.txt").write_text("x")
    files, missing = conv.expand_inputs([tmp_path / "in", tmp_path / "in" / "t0.txt"])
    assert [f.name for f in files] == ["t0.txt", "t1.txt"]
    assert missing == []


# --- Stewart-style SESAME (STD + EXT) -------------------------------------------------------------
def _stewart(path: Path, rho, T, arrays) -> None:
    """A Stewart-style table as his ANEOS tools lay it out: INDEX, 201, 301; 16-character words."""

    def block(words):
        lines = ["".join(f"{w:16.8E}" for w in words[i : i + 5]) for i in range(0, len(words), 5)]
        return "\n".join(lines) + "\n"

    words = [len(rho), len(T), *rho, *T]
    for array in arrays:
        words += list(np.asarray(array).T.ravel())  # density varies fastest
    index = [5000.0, 190802.0, 190802.0, 1.0, 2.0, 201.0, 301.0, 5.0, float(len(words))]
    path.write_text(
        f" INDEX     MATID =   5000   NWDS = {9:8d}\n{block(index)}"
        f" RECORD     TYPE =  201     NWDS = {5:8d}\n{block([26.0, 55.8, 7.85, 1.0e12, 298.0])}"
        f" RECORD     TYPE =  301     NWDS = {len(words):8d}\n{block(words)}"
    )


def test_stewart_std_and_ext_convert_to_swift_in_si_units(tmp_path):
    rho, T = np.array([1.0, 5.0, 10.0]), np.array([100.0, 1000.0])  # g/cm^3, K
    P = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])  # GPa
    U = np.array([[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]])  # MJ/kg
    S = np.array([[1e-3, 2e-3], [3e-3, 4e-3], [5e-3, 6e-3]])  # MJ/K/kg
    CS = np.array([[1e5, 2e5], [3e5, 4e5], [5e5, 6e5]])  # cm/s
    src = tmp_path / "aneos"
    src.mkdir()
    _stewart(src / "NEW-SESAME-STD.TXT", rho, T, [P, U, np.zeros_like(P)])
    _stewart(src / "NEW-SESAME-EXT.TXT", rho, T, [S, CS, np.ones_like(P), np.ones_like(P)])
    opts = options("swift")
    plan = conv.plan_batch([src], opts, out_dir=tmp_path / "out")
    assert [item.source.name for item in plan] == ["NEW-SESAME-STD.TXT"]  # EXT is read with its STD
    [result] = conv.run_batch(plan, opts)
    assert result.status == "converted", result.reason
    table = eostool.read_table(tmp_path / "out" / "NEW-SESAME-STD.txt")
    np.testing.assert_allclose(table.rho, [1e3, 5e3, 1e4])  # x 1e3
    np.testing.assert_array_equal(table.T, T)
    np.testing.assert_allclose(table.P, P * 1e9)
    np.testing.assert_allclose(table.u, U * 1e6)
    np.testing.assert_allclose(table.s, S * 1e6)
    np.testing.assert_allclose(table.c, CS * 1e-2)


def test_stewart_to_lanl_warns_that_the_ext_arrays_are_dropped(tmp_path):
    rho, T = np.array([1.0, 5.0, 10.0]), np.array([100.0, 1000.0])
    P = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    _stewart(tmp_path / "NEW-SESAME-STD.TXT", rho, T, [P, P / 10, np.zeros_like(P)])
    _stewart(tmp_path / "NEW-SESAME-EXT.TXT", rho, T, [P / 1e3, P * 1e5, P, P])
    outcome = conv.convert_file(tmp_path / "NEW-SESAME-STD.TXT", tmp_path / "a.ses", options("lanl"))
    messages = outcome.warnings
    assert any("EXT table's c_s, c_v, phase, s are dropped" in m for m in messages), messages
    table_301 = eostool.read_table(tmp_path / "a.ses").material().table_301()
    np.testing.assert_array_equal(table_301.P, P)  # 16-character words hold 9 digits, as 15 do
