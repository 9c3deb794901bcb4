"""LANL SESAME ASCII: the real sample read to values checked by hand against its text, byte-exact
round trips, several materials per file, both word widths, Fortran exponents and corrupt files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from eostool.errors import FormatError, MaterialError
from eostool.files import read_head
from eostool.formats import lanl
from eostool.formats.lanl import LanlFile, LanlMaterial, LanlRecord, encode_grid_table
from eostool.formats.registry import write_table

SAMPLE = "lanl/matr_009999.ses"


@pytest.fixture
def sample(real_table) -> Path:
    return real_table(SAMPLE)


@pytest.fixture
def sample_lines(sample) -> list[str]:
    return sample.read_text(encoding="latin-1").split("\n")[:-1]


def write_lines(path: Path, lines: list[str]) -> Path:
    path.write_text("\n".join(lines) + "\n", encoding="latin-1")
    return path


def small_material(material_id: int, with_free_energy: bool = True) -> LanlMaterial:
    """A material with a comment, a 201 and a 3 x 2 table 301, built in memory."""
    rho = np.array([0.5, 1.0, 2.0])
    T = np.array([100.0, 1000.0])
    P = np.array([[-1.5, 2.25], [0.125, 3.5], [7.0, -1.0e-100]])
    E = np.array([[0.1, 1.1], [0.2, 1.2], [0.3, 1.3]])
    arrays = [P, E] + ([E - 0.05] if with_free_energy else [])
    common = {"created": "61524", "updated": "61524", "version": "1"}
    return LanlMaterial(
        material_id,
        records=[
            LanlRecord(material_id, 101, text=f"material. test {material_id} /", flag=0, tail="0", **common),
            LanlRecord(material_id, 201, words=np.array([26.0, 55.845, 7.85, 160.0, 0.0]), **common),
            LanlRecord(material_id, 301, words=encode_grid_table(rho, T, arrays), **common),
        ],
    )


# --- the real sample, checked against its text ------------------------------------------------


def test_sample_holds_one_material_with_its_tables(sample):
    lanl_file = lanl.read(sample)
    assert lanl_file.material_ids == [9999]
    material = lanl_file.material()
    assert material.table_ids == [101, 102, 201, 301, 303, 304, 305, 306]
    # card of 201: word count 5; line 10: "2.00000000E+00 4.00260000E+00 4.00000000E-01 0 0"
    assert material.table_201() == lanl.Table201(2.0, 4.0026, 0.4, 0.0, 0.0)
    comments = material.comments
    assert len(comments[101]) == 240
    assert len(comments[102]) == 232
    assert comments[102].endswith("x.        ")
    assert material.record(303).words.size == 2119  # kept raw


def test_sample_grids_match_the_file_text(sample):
    table = lanl.read(sample).material().table_301()
    # line 12: "3.80000000E+01 2.70000000E+01 0.00000000E+00 1.00000000E-06 1.00000000E-05"
    assert table.rho.shape == (38,)
    assert table.T.shape == (27,)
    np.testing.assert_array_equal(table.rho[:5], [0.0, 1.0e-6, 1.0e-5, 1.0e-4, 2.15443469e-4])
    assert table.rho[17] == 1.91061232e-01  # line 15, last word
    assert table.rho[-1] == 1.0e3  # line 19, last word
    # lines 20-25: the temperatures, 0, 6, 12, 100, 290, ... 1.16e8 K
    np.testing.assert_array_equal(table.T[:5], [0.0, 6.0, 12.0, 100.0, 290.0])
    assert table.T[-1] == 1.16e8


def test_sample_P_and_E_entries_match_the_file_text(sample):
    table = lanl.read(sample).material().table_301()
    assert table.P.shape == table.E.shape == (38, 27)
    assert table.A is None  # 2119 = 2 + 38 + 27 + 2 * 38 * 27: no free energy
    assert table.P[0, 0] == 0.0  # line 25, third word (the 68th word of the table)
    assert table.P[17, 0] == 2.93405283e-03  # line 28, last word
    assert table.P[37, 0] == 2.83092000e07  # line 32, last word
    assert table.P[0, 1] == 1.24624425e-08  # line 33, first word
    # line 230 runs words together: "7.25435501E+08-1.42000000E-02-1.42000000E-0211111"
    assert table.P[37, 26] == 7.25435501e08
    assert table.E[0, 0] == -1.42e-02
    assert table.E[1, 0] == -1.42e-02
    # line 435, "1.08470323E+06 1.08485256E+06 1.08531785E+06 1.08696790E+06   11110"
    assert table.E[37, 26] == 1.08696790e06
    assert table.E[34, 26] == 1.08470323e06


def test_sample_write_reproduces_the_file_byte_for_byte(sample, tmp_path):
    out = write_table(lanl.read(sample), tmp_path / "copy.ses", "lanl")
    assert out.read_bytes() == sample.read_bytes()


def test_sample_selected_by_id_round_trips_too(sample, tmp_path):
    lanl_file = lanl.read(sample, material_id="9999")
    lanl.write(lanl_file, tmp_path / "one.ses")
    assert (tmp_path / "one.ses").read_bytes() == sample.read_bytes()


def test_identify_recognises_the_header_card_only(sample, tmp_path):
    assert lanl.identify(sample, read_head(sample))
    assert not lanl.identify(tmp_path, b"# Material SESAME iron\n# version_date\n")
    assert not lanl.identify(tmp_path, b" INDEX     MATID =   5000   NWDS =        9\n")
    assert not lanl.identify(tmp_path, b" 2.00000000E+00 4.00260000E+00 4.00000000E-0111111\n")


# --- several materials, widths, exponents -----------------------------------------------------


def test_a_file_of_several_materials_keeps_all_or_selects_one(sample, tmp_path):
    combined = lanl.read(sample)
    combined.materials[1234] = small_material(1234)
    path = tmp_path / "two.ses"
    lanl.write(combined, path)

    both = lanl.read(path)
    assert both.material_ids == [9999, 1234]
    assert both.material(1234).table_ids == [101, 201, 301]
    np.testing.assert_array_equal(both.material(1234).table_301().P, small_material(1234).table_301().P)
    assert lanl.read(path, material_id=1234).material_ids == [1234]
    with pytest.raises(MaterialError, match=r"no material 42 .*9999, 1234"):
        lanl.read(path, material_id=42)
    with pytest.raises(MaterialError, match=r"several materials \(9999, 1234\)"):
        both.material()
    lanl.write(both, tmp_path / "again.ses")
    assert (tmp_path / "again.ses").read_bytes() == path.read_bytes()


def test_22_character_words_are_detected_and_round_trip(tmp_path):
    material = small_material(7)
    material.record(301).words[2:5] = [np.pi, 1.0 / 3.0, 2.0e-5 / 3.0]
    path = tmp_path / "wide.ses"
    lanl.write(LanlFile({7: material}), path, word_width=22)
    lines = path.read_text().split("\n")
    assert len(lines[2]) == 80
    assert len(lines[3]) == 22 * 5 + 5
    assert lines[3][:22] == " 2.600000000000000E+01"
    assert lines[3].endswith("11111")

    back = lanl.read(path)
    record = back.material(7).record(301)
    assert record.word_width == 22
    np.testing.assert_allclose(record.words, material.record(301).words, rtol=1e-15, atol=0)
    lanl.write(back, tmp_path / "wide2.ses")
    assert (tmp_path / "wide2.ses").read_bytes() == path.read_bytes()


def test_fortran_exponents_without_E_are_read_and_written(tmp_path):
    assert lanl.format_word(1.0e-100, 15) == " 1.00000000-100"
    assert lanl.format_word(-2.5e123, 15) == "-2.50000000+123"
    assert lanl.format_word(1.0e-100, 22) == " 1.000000000000000-100"
    assert lanl.format_word(-1.42e-2, 15) == "-1.42000000E-02"
    assert lanl.parse_word("1.00000000-100") == 1.0e-100
    assert lanl.parse_word("-2.5+123") == -2.5e123
    assert lanl.parse_word("1.5D+03") == 1500.0

    card = " 1    77   201     5   r    61524    61524   1" + " " * 33 + "1"
    words = " 1.00000000-100-2.50000000+123 7.85000000E+00 1.60000000E+02 0.00000000E+0011111"
    path = write_lines(tmp_path / "exp.ses", [card, words, lanl.END_CARD])
    table = lanl.read(path).material().table_201()
    assert table == lanl.Table201(1.0e-100, -2.5e123, 7.85, 160.0, 0.0)
    lanl.write(lanl.read(path), tmp_path / "exp2.ses")
    assert (tmp_path / "exp2.ses").read_bytes() == path.read_bytes()


def test_mask_columns_are_not_data(sample_lines, tmp_path):
    # a last line of 4 words: the mask "11110" follows 15 blank columns; digits there are not a word
    lines = list(sample_lines)
    assert lines[434].endswith("               11110")
    lines[434] = lines[434][:60] + "               99999"
    lines[12] = lines[12][:75]  # and a line without its mask at all
    table = lanl.read(write_lines(tmp_path / "m.ses", lines)).material().table_301()
    assert table.E[37, 26] == 1.08696790e06
    assert table.rho[7] == 2.15443469e-03


def test_file_without_end_card_reads_and_writes_without_one(sample_lines, tmp_path):
    path = write_lines(tmp_path / "noend.ses", sample_lines[:-1])
    lanl_file = lanl.read(path)
    assert lanl_file.end_card is None
    lanl.write(lanl_file, tmp_path / "noend2.ses")
    assert (tmp_path / "noend2.ses").read_bytes() == path.read_bytes()


def test_fresh_cards_follow_the_standard_columns():
    record = LanlRecord(
        12345, 301, words=np.zeros(7), flag=0, created="61524", updated="61524", version="1", tail="0"
    )
    card = lanl.format_card(record)
    assert card == " 0 12345   301     7   r    61524    61524   1" + " " * 33 + "0"
    assert len(card) == 80


# --- corrupt files: clear errors naming the line ----------------------------------------------


def test_truncated_table_names_the_end_of_the_file(sample_lines, tmp_path):
    path = write_lines(tmp_path / "cut.ses", sample_lines[:300])
    with pytest.raises(FormatError, match=r"line 300: file ends inside table 301 of material 9999"):
        lanl.read(path)


def test_bad_number_names_its_line_and_column(sample_lines, tmp_path):
    lines = list(sample_lines)
    lines[29] = lines[29][:15] + " 1.1x523948E-01" + lines[29][30:]
    with pytest.raises(FormatError, match=r"line 30: column 16: cannot read '1.1x523948E-01'") as err:
        lanl.read(write_lines(tmp_path / "bad.ses", lines))
    assert err.value.line == 30


def test_short_data_line_is_an_error(sample_lines, tmp_path):
    lines = list(sample_lines)
    lines[40] = lines[40][:40]
    with pytest.raises(FormatError, match=r"line 41: expected 5 words of 15 characters"):
        lanl.read(write_lines(tmp_path / "short.ses", lines))


def test_garbage_where_a_header_card_belongs_is_an_error(sample_lines, tmp_path):
    lines = list(sample_lines)
    lines[8] = "this is not a header card"
    with pytest.raises(FormatError, match=r"line 9: expected a LANL SESAME header card"):
        lanl.read(write_lines(tmp_path / "card.ses", lines))


def test_301_grid_sizes_that_do_not_fit_the_word_count_are_an_error(sample_lines, tmp_path):
    lines = list(sample_lines)
    lines[11] = " 3.90000000E+01" + lines[11][15:]
    with pytest.raises(FormatError, match=r"line 11: table 301 of material 9999: NR = 39, NT = 27"):
        lanl.read(write_lines(tmp_path / "nr.ses", lines))


def test_overlong_comment_line_is_an_error(sample_lines, tmp_path):
    lines = list(sample_lines)
    lines[1] += "x"
    with pytest.raises(FormatError, match=r"line 2: comment line longer than 80"):
        lanl.read(write_lines(tmp_path / "comment.ses", lines))


def test_empty_file_is_an_error(tmp_path):
    path = tmp_path / "empty.ses"
    path.write_text("\n\n")
    with pytest.raises(FormatError, match="no LANL SESAME header card"):
        lanl.read(path)
