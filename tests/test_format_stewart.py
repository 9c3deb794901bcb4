"""Stewart-style SESAME (NEW-SESAME-STD.TXT + NEW-SESAME-EXT.TXT): small tables generated here in
the layout Stewart's ANEOS tools write, read back to the values written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from eostool.errors import FormatError
from eostool.formats import lanl, stewart
from eostool.formats.lanl import encode_grid_table

RHO = np.array([1.0e-20, 0.5, 3.32, 10.0])  # g/cm^3
T = np.array([1.0, 298.0, 1.0e4])  # K


def grid(f) -> np.ndarray:
    return f(RHO[:, None], T[None, :])


P = grid(lambda r, t: r * t * 1.0e-3 - 1.0)  # GPa
U = grid(lambda r, t: 1.0e-3 * t + 0.1 * r)  # MJ/kg
A = grid(lambda r, t: 0.1 * r - 2.0e-6 * t * np.log(t + 1.0))  # MJ/kg
S = grid(lambda r, t: 1.0e-3 + 1.0e-6 * t / (r + 1.0))  # MJ/K/kg
CS = grid(lambda r, t: 1.0e5 * (1.0 + r) * np.sqrt(t))  # cm/s
CV = grid(lambda r, t: 1.0e-3 + 0.0 * r * t)  # MJ/K/kg
KPA = grid(lambda r, t: np.where(t > 300.0, 2.0, 1.0) + 0.0 * r)


def stewart_text(mat_id: int, arrays: list[np.ndarray], python_style: bool = False) -> str:
    """A table laid out as Stewart's writers do: INDEX, 201, 301; 16-character words, 5 a line."""
    words301 = encode_grid_table(RHO, T, arrays)
    fmt = "{:16.8e}" if python_style else "{:16.8E}"
    index = [mat_id, 190802.0, 190802.0, 1.0, 2.0, 201.0, 301.0, 5.0, float(words301.size)]

    def block(words, final_newline=True):
        text = ""
        for n, w in enumerate(words, 1):
            text += fmt.format(w)
            if n % 5 == 0:
                text += "\n"
        if len(words) % 5 and final_newline:
            text += "\n"
        return text

    if python_style:
        head = f" INDEX      MATID ={mat_id:7d}    NWDS = {9:8d}\n"
    else:
        head = f" INDEX     MATID ={mat_id:7d}   NWDS = {9:8d}\n"
    return (
        head
        + block(index)
        + f" RECORD     TYPE ={201:5d}     NWDS = {5:8d}\n"
        + block([70.0, 140.691, 3.32, 1.1e12, 298.0])
        + f" RECORD     TYPE ={301:5d}     NWDS = {words301.size:8d}\n"
        + block(words301, final_newline=False)
    )


def as_written(values: np.ndarray) -> np.ndarray:
    """The values a reader gets back from 16.8E words."""
    return np.vectorize(lambda v: float(f"{v:.8E}"))(values)


@pytest.fixture
def std_and_ext(tmp_path) -> Path:
    (tmp_path / "NEW-SESAME-STD.TXT").write_text(stewart_text(5000, [P, U, A]))
    (tmp_path / "NEW-SESAME-EXT.TXT").write_text(stewart_text(5000, [S, CS, CV, KPA]))
    return tmp_path / "NEW-SESAME-STD.TXT"


def test_std_and_ext_are_read_together(std_and_ext):
    lanl_file = stewart.read(std_and_ext)
    assert lanl_file.source_format == "stewart"
    material = lanl_file.material()
    assert material.material_id == 5000
    assert material.table_ids == [201, 301]
    assert material.table_201() == lanl.Table201(70.0, 140.691, 3.32, 1.1e12, 298.0)
    table = material.table_301()
    np.testing.assert_array_equal(table.rho, as_written(RHO))
    np.testing.assert_array_equal(table.T, T)
    np.testing.assert_array_equal(table.P, as_written(P))
    np.testing.assert_array_equal(table.E, as_written(U))
    np.testing.assert_array_equal(table.A, as_written(A))
    assert sorted(material.extra) == ["c_s", "c_v", "phase", "s"]
    np.testing.assert_array_equal(material.extra["s"], as_written(S))
    np.testing.assert_array_equal(material.extra["c_s"], as_written(CS))
    np.testing.assert_array_equal(material.extra["phase"], KPA)
    assert material.record(301).created == "190802"
    assert material.meta["ext_source"].endswith("NEW-SESAME-EXT.TXT")


def test_std_alone_reads_without_extra(tmp_path):
    path = tmp_path / "NEW-SESAME-STD.TXT"
    path.write_text(stewart_text(7, [P, U, np.zeros_like(P)]))
    material = stewart.read(path).material()
    assert material.extra == {}
    assert not material.table_301().A.any()


def test_ext_can_be_skipped_or_named(std_and_ext, tmp_path):
    assert stewart.read(std_and_ext, use_ext=False).material().extra == {}
    elsewhere = tmp_path / "other-ext.txt"
    elsewhere.write_text(stewart_text(5000, [2.0 * S, CS, CV, KPA]))
    material = stewart.read(std_and_ext, ext_path=elsewhere).material()
    np.testing.assert_array_equal(material.extra["s"], as_written(2.0 * S))


def test_notension_std_picks_up_the_plain_ext(std_and_ext):
    notension = std_and_ext.with_name("NEW-SESAME-STD-NOTENSION.TXT")
    notension.write_text(stewart_text(5000, [np.maximum(P, 0.0), U, A]))
    material = stewart.read(notension).material()
    assert "s" in material.extra
    assert (material.table_301().P >= 0).all()


def test_python_writer_spacing_and_lowercase_exponents_read_the_same(tmp_path):
    path = tmp_path / "NEW-SESAME-STD.TXT"
    path.write_text(stewart_text(5000, [P, U, A], python_style=True))
    table = stewart.read(path).material().table_301()
    np.testing.assert_array_equal(table.P, as_written(P))


def test_ext_on_another_grid_is_an_error(std_and_ext):
    ext = std_and_ext.with_name("NEW-SESAME-EXT.TXT")
    ext.write_text(stewart_text(5000, [S, CS, CV, KPA]).replace("3.32000000E+00", "3.33000000E+00"))
    with pytest.raises(FormatError, match=r"NEW-SESAME-EXT.TXT, line 6: EXT table 301 grid values"):
        stewart.read(std_and_ext)


def test_reading_the_ext_file_itself_says_to_read_the_std(std_and_ext):
    with pytest.raises(FormatError, match=r"looks like an EXT table: read the STD file"):
        stewart.read(std_and_ext.with_name("NEW-SESAME-EXT.TXT"))


def test_truncated_std_names_the_last_line(tmp_path):
    path = tmp_path / "NEW-SESAME-STD.TXT"
    lines = stewart_text(5000, [P, U, A]).split("\n")
    path.write_text("\n".join(lines[:9]) + "\n")
    with pytest.raises(FormatError, match=r"line 9: file ends inside table 301"):
        stewart.read(path)


def test_bad_word_names_line_and_column(tmp_path):
    path = tmp_path / "NEW-SESAME-STD.TXT"
    lines = stewart_text(5000, [P, U, A]).split("\n")
    lines[7] = lines[7][:16] + "  1.0000000?E+00" + lines[7][32:]
    path.write_text("\n".join(lines))
    with pytest.raises(FormatError, match=r"line 8: column 17: cannot read '1.0000000\?E\+00'"):
        stewart.read(path)


def test_missing_index_line_is_an_error(tmp_path):
    path = tmp_path / "NEW-SESAME-STD.TXT"
    path.write_text(stewart_text(5000, [P, U, A]).replace(" INDEX", " IDX", 1))
    with pytest.raises(FormatError, match=r"line 1: expected ' INDEX  MATID = \.\.\."):
        stewart.read(path)


def test_three_digit_fortran_exponent_in_a_16_character_word(tmp_path):
    path = tmp_path / "NEW-SESAME-STD.TXT"
    text = stewart_text(5000, [P, U, A]).replace("  1.40691000E+02", "  1.40691000-100")
    path.write_text(text)
    assert stewart.read(path).material().table_201().a_mean == 1.40691e-100


def test_identify_by_the_index_line(std_and_ext, tmp_path):
    assert stewart.identify(std_and_ext, std_and_ext.read_bytes()[:4096])
    card = b" 0  9999   101   240   r    22481   102082   4                                 0\n"
    assert not stewart.identify(tmp_path, card)


def test_a_stewart_table_written_as_lanl_keeps_every_digit(std_and_ext, tmp_path):
    source = stewart.read(std_and_ext)
    out = tmp_path / "aneos.ses"
    lanl.write(source, out)
    back = lanl.read(out).material(5000)
    assert back.table_ids == [201, 301]
    np.testing.assert_array_equal(back.record(301).words, source.material().record(301).words)
    np.testing.assert_array_equal(back.record(201).words, source.material().record(201).words)


def test_an_END_line_closes_the_file_as_pyko_water_tables_have_it(tmp_path):
    plain = tmp_path / "NEW-SESAME-STD.TXT"
    plain.write_text(stewart_text(5000, [P, U, A]))
    ended = tmp_path / "h2o_table_v8.3bNT.txt"
    ended.write_text(stewart_text(5000, [P, U, A]) + "\n END\n")
    a, b = stewart.read(plain, use_ext=False), stewart.read(ended)
    for table_id in (201, 301):
        np.testing.assert_array_equal(
            a.materials[5000].record(table_id).words, b.materials[5000].record(table_id).words
        )


def test_an_END_file_is_evaluated_by_query(tmp_path):
    from click.testing import CliRunner

    from eostool.cli.main import cli

    path = tmp_path / "h2o_table_v8.3bNT.txt"
    path.write_text(stewart_text(5000, [P, U, A]) + "\n END\n")
    # at the grid node rho = 10 g/cm^3, T = 1e4 K: P = 10 * 1e4 * 1e-3 - 1 = 99 GPa
    result = CliRunner().invoke(cli, ["query", str(path), "--rho", "10000", "--T", "1e4", "--format", "csv"])
    assert result.exit_code == 0, result.output
    P_Pa = float(result.output.splitlines()[1].split(",")[2])
    assert P_Pa == pytest.approx(99.0e9, rel=1e-6)


def test_text_after_the_records_that_is_not_END_is_an_error(tmp_path):
    path = tmp_path / "NEW-SESAME-STD.TXT"
    path.write_text(stewart_text(5000, [P, U, A]) + "\n ENDE\n")
    with pytest.raises(FormatError, match=r"or ' END', found 'ENDE'"):
        stewart.read(path)
