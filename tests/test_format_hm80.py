"""HM80 text tables: byte-exact round trips of SWIFT's files, hand-written tables, clear errors."""

from __future__ import annotations

import gzip

import numpy as np
import pytest

from eostool.errors import FormatError, OutputExistsError
from eostool.files import read_head
from eostool.formats import hm80
from eostool.formats.registry import write_table
from eostool.model import HM80Table

REAL = ["swift/HM80_HHe.txt", "swift/HM80_ice.txt", "swift/HM80_rock.txt"]
HEADER = "".join(line + "\n" for line in hm80.default_header("HM80_rock"))


def small_text(
    grid="0.000000e+00 1.000000e+00 2 5.000000e+00 7.000000e+00 3 ", body="1 2 3\n4 5 6\n10 20 30\n40 50 60\n"
) -> str:
    """A 2 x 3 HM80 table: P rows (1 2 3), (4 5 6); T rows (10 20 30), (40 50 60)."""
    return HEADER + "20230710 \n" + grid + "\n" + body


def parse_error(text: str, tmp_path) -> FormatError:
    path = tmp_path / "bad.txt"
    path.write_text(text, encoding="latin-1")
    with pytest.raises(FormatError) as info:
        hm80.read(path)
    assert info.value.path == path
    return info.value


@pytest.mark.parametrize("name", REAL)
def test_write_of_read_reproduces_swift_file_byte_for_byte(real_table, tmp_path, name):
    path = real_table(name)
    out = tmp_path / "out.txt"
    hm80.write(hm80.read(path), out)
    assert out.read_bytes() == path.read_bytes()


def test_gzip_file_reads_like_the_plain_one(real_table, tmp_path):
    path = real_table("swift/HM80_ice.txt")
    zipped = tmp_path / "HM80_ice.txt.gz"
    zipped.write_bytes(gzip.compress(path.read_bytes()))
    plain, unzipped = hm80.read(path), hm80.read(zipped)
    np.testing.assert_array_equal(plain.P, unzipped.P)
    np.testing.assert_array_equal(plain.T, unzipped.T)
    assert unzipped.material == "HM80_ice"
    assert hm80.format_table(unzipped) == path.read_bytes()


def test_real_ice_table_values_as_in_the_file(real_table):
    table = hm80.read(real_table("swift/HM80_ice.txt"))
    assert table.material == "HM80_ice"
    assert table.version_date == 20230710
    assert len(table.header) == 11
    assert table.header[0] == "# Material HM80_ice"
    assert (table.log_rho_min, table.log_rho_max) == (0.0, 8.699515)
    assert (table.log_u_min, table.log_u_max) == (6.907755, 22.3327)
    assert table.P.shape == table.T.shape == (100, 100)
    # first numbers of the P block run along u (the first line), then the second line is rho[1]
    assert table.P[0, :3].tolist() == [1.224635e06, 1.224804e06, 1.225001e06]
    assert table.P[1, 0] == 1.337119e06
    assert table.T[0, 0] == 341.126
    assert table.T[-1, -1] == 1.362464e06


@pytest.mark.parametrize("name", REAL)
def test_identify_accepts_hm80_files(real_table, name):
    path = real_table(name)
    assert hm80.identify(path, read_head(path))


@pytest.mark.parametrize("name", ["swift/SESAME_iron_2140.txt", "swift/CD21_HHe.txt", "lanl/matr_009999.ses"])
def test_identify_rejects_sesame_style_and_lanl_files(real_table, name):
    path = real_table(name)
    assert not hm80.identify(path, read_head(path))


def test_identify_needs_the_material_line_and_the_grid_line(tmp_path):
    path = tmp_path / "t.txt"
    assert hm80.identify(path, small_text().encode())
    assert not hm80.identify(path, small_text().replace("# Material", "# Stuff").encode())
    assert not hm80.identify(path, ("# extra\n" + small_text()).encode())
    assert not hm80.identify(path, small_text(grid="2 3").encode())


def test_hand_written_table_parses_to_its_numbers(tmp_path):
    path = tmp_path / "small.txt"
    path.write_text(small_text())
    table = hm80.read(path)
    assert table.P.tolist() == [[1, 2, 3], [4, 5, 6]]
    assert table.T.tolist() == [[10, 20, 30], [40, 50, 60]]
    assert (table.log_rho_min, table.log_rho_max, table.log_u_min, table.log_u_max) == (0.0, 1.0, 5.0, 7.0)
    assert table.material == "HM80_rock"
    assert table.meta == {"source": str(path), "source_format": "hm80"}


def test_numbers_may_be_spread_over_lines_as_swifts_fscanf_allows(tmp_path):
    path = tmp_path / "small.txt"
    path.write_text(small_text(body="1 2 3 4\n5 6 10 20 30 40\n50\n60\n"))
    table = hm80.read(path)
    assert table.P.tolist() == [[1, 2, 3], [4, 5, 6]]
    assert table.T.tolist() == [[10, 20, 30], [40, 50, 60]]


def test_writer_uses_swifts_number_layout(tmp_path):
    table = HM80Table(
        log_rho_min=-2.302585,
        log_rho_max=6.907755,
        log_u_min=9.21034,
        log_u_max=22.3327,
        P=np.array([[1.5, -2.0], [3e10, 0.0]]),
        T=np.array([[1.0, 2.0], [3.0, 4.0]]),
        version_date=20230710,
        material="HM80_HHe",
    )
    path = tmp_path / "t.txt"
    hm80.write(table, path)
    lines = path.read_text().split("\n")
    assert lines[0] == "# Material HM80_HHe"
    assert lines[11] == "20230710 "
    assert lines[12] == "-2.302585e+00 6.907755e+00 2 9.210340e+00 2.233270e+01 2 "
    assert lines[13] == "1.500000e+00 -2.000000e+00 "
    assert lines[14] == "3.000000e+10 0.000000e+00 "
    assert lines[15:] == ["1.000000e+00 2.000000e+00 ", "3.000000e+00 4.000000e+00 ", ""]
    back = hm80.read(path)
    np.testing.assert_array_equal(back.P, table.P)
    assert all(len(line) <= hm80.MAX_HEADER_CHARS for line in back.header)


def test_writer_refuses_header_lines_swift_would_split(tmp_path):
    table = hm80.parse(small_text())
    long_header = (table.header[0] + " " + "x" * 90, *table.header[1:])
    table.header = long_header
    with pytest.raises(FormatError, match="100-byte buffer"):
        hm80.write(table, tmp_path / "t.txt")
    table.header = long_header[:5]
    with pytest.raises(FormatError, match="exactly 11 header lines"):
        hm80.write(table, tmp_path / "t.txt")


def test_header_line_of_98_characters_is_accepted(tmp_path):
    table = hm80.parse(small_text())
    table.header = ("# Material HM80_ice " + "y" * 78, *table.header[1:])
    assert len(table.header[0]) == 98
    hm80.write(table, tmp_path / "t.txt")
    assert hm80.read(tmp_path / "t.txt").header[0] == table.header[0]


def test_write_table_through_the_registry_is_atomic_and_needs_force(tmp_path):
    table = hm80.parse(small_text())
    out = tmp_path / "out.txt"
    write_table(table, out, "hm80")
    first = out.read_bytes()
    with pytest.raises(OutputExistsError):
        write_table(table, out, "hm80")
    table.P = table.P * 2
    write_table(table, out, "hm80", force=True)
    assert out.read_bytes() != first
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


# --- malformed input: a FormatError naming file and line ------------------------------------------


def test_too_few_numbers_names_the_last_line(tmp_path):
    err = parse_error(small_text(body="1 2 3\n4 5 6\n10 20 30\n40 50\n"), tmp_path)
    assert "expected 2 x 2 x 3 = 12 numbers" in str(err)
    assert "found 11" in str(err)
    assert err.line == 17


def test_extra_numbers_name_the_line_of_the_first_extra(tmp_path):
    err = parse_error(small_text(body="1 2 3\n4 5 6\n10 20 30\n40 50 60\n70\n"), tmp_path)
    assert "found 13" in str(err)
    assert err.line == 18


def test_a_token_that_is_not_a_number_names_its_line(tmp_path):
    err = parse_error(small_text(body="1 2 3\n4 5 6\n10 2O 30\n40 50 60\n"), tmp_path)
    assert "'2O'" in str(err)
    assert err.line == 16
    assert "line 16" in str(err)


def test_counts_must_be_integers_of_at_least_two(tmp_path):
    err = parse_error(small_text(grid="0 1 2.0 5 7 3"), tmp_path)
    assert "num_rho" in str(err)
    assert err.line == 13
    err = parse_error(small_text(grid="0 1 1 5 7 3"), tmp_path)
    assert "at least 2" in str(err)


def test_grid_ends_must_increase(tmp_path):
    err = parse_error(small_text(grid="1 1 2 5 7 3"), tmp_path)
    assert "log_rho_max > log_rho_min" in str(err)


def test_version_date_must_be_an_integer(tmp_path):
    err = parse_error(small_text().replace("20230710 \n", "2023-07-10\n"), tmp_path)
    assert "version_date" in str(err)
    assert err.line == 12


def test_short_header_is_an_error(tmp_path):
    err = parse_error("# Material HM80_ice\n# two\n20230710\n", tmp_path)
    assert "11 header lines" in str(err)


def test_missing_grid_line_is_an_error(tmp_path):
    err = parse_error(HEADER + "20230710 \n0 1 2\n", tmp_path)
    assert "log_rho_min log_rho_max num_rho" in str(err)


@pytest.mark.parametrize("name", REAL)
def test_detect_picks_hm80_among_all_formats(real_table, name):
    pytest.importorskip("eostool.formats.swift", reason="detection needs every format module")
    from eostool.formats.registry import detect

    assert detect(real_table(name)).name == "hm80"
