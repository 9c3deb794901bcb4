"""LANL / Stewart tables <-> SWIFT-style tables: units on a hand-computed case, c derived on an
ideal gas whose sound speed is known, s from the free energy, fills, headers and round trips."""

from __future__ import annotations

import datetime
import logging

import numpy as np
import pytest

from eostool.convert.core import default_lanl_material_id
from eostool.convert.lanl import fill_invalid, from_sesame_table, reference_state, to_sesame_table
from eostool.errors import FormatError, MaterialError, UnsupportedError
from eostool.formats import lanl, stewart
from eostool.formats.lanl import LanlFile, LanlMaterial, LanlRecord, encode_grid_table
from eostool.materials import by_material_line
from eostool.model import SesameTable

GAMMA = 5.0 / 3.0
C_V = 3.0e3  # J/K/kg


def lanl_file(rho, T, arrays, material_id=77, extra=None) -> LanlFile:
    """A one-material LanlFile whose table 301 holds ``arrays`` (LANL units) on (rho, T)."""
    record = LanlRecord(
        material_id,
        301,
        words=encode_grid_table(rho, T, arrays),
        flag=0,
        tail="0",
        created="22481",
        updated="102082",
        version="4",
    )
    material = LanlMaterial(material_id, records=[record], extra=extra or {})
    return LanlFile({material_id: material})


def ideal_gas(rho_gcc, T):
    """P (GPa) and E (MJ/kg) of an ideal gas, P = (gamma - 1) rho u, u = c_v T, in LANL units."""
    u = C_V * np.broadcast_to(T[None, :], (rho_gcc.size, T.size))  # J/kg
    P = (GAMMA - 1.0) * (rho_gcc[:, None] * 1.0e3) * u  # Pa
    return P / 1.0e9, u / 1.0e6


# --- units and entropy on a case computed by hand ----------------------------------------------


def hand_case() -> LanlFile:
    rho = np.array([1.0, 2.0, 4.0])  # g/cm^3
    T = np.array([100.0, 200.0, 400.0])  # K
    P = np.array([[1.0, 2.0, 4.0], [3.0, 6.0, 12.0], [9.0, 18.0, 36.0]])  # GPa
    E = np.array([[0.5, 2.0, 5.0], [0.75, 2.5, 6.0], [1.0, 3.0, 7.0]])  # MJ/kg
    A = np.array([[-0.5, -1.0, -3.0], [-0.25, -1.5, -4.0], [0.0, -2.0, -5.0]])  # MJ/kg
    return lanl_file(rho, T, [P, E, A])


def test_units_are_converted_to_si_as_computed_by_hand():
    table = to_sesame_table(hand_case(), version_date=20240101)
    np.testing.assert_array_equal(table.rho, [1.0e3, 2.0e3, 4.0e3])  # g/cm^3 -> kg/m^3
    np.testing.assert_array_equal(table.T, [100.0, 200.0, 400.0])
    assert table.P[1, 2] == 12.0e9  # 12 GPa -> Pa
    assert table.u[2, 1] == 3.0e6  # 3 MJ/kg -> J/kg
    # s = (u - A)/T: (2 MJ/kg + 1 MJ/kg) / 200 K = 15000 J/K/kg
    assert table.s[0, 1] == pytest.approx(15000.0, rel=1e-14)
    # (7 + 5) MJ/kg / 400 K = 30000 J/K/kg
    assert table.s[2, 2] == pytest.approx(30000.0, rel=1e-14)
    assert table.version_date == 20240101
    assert table.meta["derived"] == "c, s"
    assert "free energy" in table.meta["s"]


def test_stewart_ext_values_are_used_with_their_units(tmp_path):
    rho, T = np.array([1.0, 2.0]), np.array([100.0, 200.0, 300.0])
    P, E = ideal_gas(rho, T)
    S = np.full(P.shape, 2.5e-3)  # MJ/K/kg
    CS = np.full(P.shape, 4.0e5)  # cm/s
    source = lanl_file(rho, T, [P, E, np.zeros_like(P)], extra={"s": S, "c_s": CS, "c_v": S, "phase": S})
    source.source_format = "stewart"
    table = to_sesame_table(source)
    np.testing.assert_array_equal(table.s, 2500.0)  # MJ/K/kg -> J/K/kg
    np.testing.assert_array_equal(table.c, 4000.0)  # cm/s -> m/s
    assert table.meta["derived"] == ""
    assert "EXT c_v" in table.meta["dropped"]
    assert "EXT phase" in table.meta["dropped"]
    assert table.header[0] == "# Material Stewart_77"


# --- derived sound speed -------------------------------------------------------------------------


def test_derived_sound_speed_of_an_ideal_gas_is_the_analytic_one():
    rho = np.geomspace(1.0e-6, 10.0, 25)
    T = np.geomspace(10.0, 1.0e5, 20)
    P, E = ideal_gas(rho, T)
    table = to_sesame_table(lanl_file(rho, T, [P, E]))
    expected = np.sqrt(GAMMA * (GAMMA - 1.0) * C_V * T)  # m/s, the same at every density
    np.testing.assert_allclose(table.c, np.broadcast_to(expected, table.c.shape), rtol=1e-9)
    assert "0/500 points filled" in table.header[9]


def test_points_with_no_thermodynamic_sound_speed_are_filled_from_the_nearest_T():
    rho = np.array([1.0, 2.0, 3.0])
    T = np.array([100.0, 200.0, 300.0, 400.0])
    P, E = ideal_gas(rho, T)
    E = E.copy()
    E[1, :2] = E[1, 1::-1]  # at rho = 2 g/cm^3, u(100 K) and u(200 K) swapped
    table = to_sesame_table(lanl_file(rho, T, [P, E]))
    assert np.isfinite(table.c).all()
    # one-sided (du/dT) at T = 100 K is negative there; the central one at 200 K is positive
    assert table.c[1, 0] == table.c[1, 1] != table.c[1, 2]
    assert "1/12 points filled (nearest)" in table.header[9]
    floored = to_sesame_table(lanl_file(rho, T, [P, E]), c_fill="floor")
    assert floored.c[1, 0] == pytest.approx(1.0e-3 * np.delete(floored.c.ravel(), 4).min())
    np.testing.assert_array_equal(np.delete(floored.c.ravel(), 4), np.delete(table.c.ravel(), 4))


def test_fill_invalid_goes_along_T_then_along_rho():
    values = np.array([[1.0, np.nan, 3.0, np.nan], [np.nan] * 4, [5.0, 6.0, 7.0, 8.0]])
    filled, n = fill_invalid(values, np.isfinite(values))
    np.testing.assert_array_equal(filled[0], [1.0, 3.0, 3.0, 3.0])  # ties go to higher T
    np.testing.assert_array_equal(filled[1], [5.0, 6.0, 7.0, 8.0])  # from the next density
    assert n == 6


# --- entropy ------------------------------------------------------------------------------------


def test_entropy_from_free_energy_of_an_ideal_gas():
    # A = u - T s with s = c_v ln(T) - R ln(rho): a free energy of an ideal gas (up to constants)
    rho = np.array([1.0e-3, 1.0e-2, 1.0e-1])
    T = np.array([0.0, 100.0, 1000.0, 1.0e4])
    P, E = ideal_gas(rho, T)
    R_gas = (GAMMA - 1.0) * C_V
    with np.errstate(divide="ignore"):
        s = C_V * np.log(T)[None, :] - R_gas * np.log(rho * 1.0e3)[:, None]
    s[:, 0] = 0.0
    A = (E * 1.0e6 - T[None, :] * s) / 1.0e6
    table = to_sesame_table(lanl_file(rho, T, [P, E, A]))
    np.testing.assert_allclose(table.s[:, 1:], s[:, 1:], rtol=1e-9)
    np.testing.assert_array_equal(table.s[:, 0], table.s[:, 1])  # T = 0: nearest T > 0
    assert "3 points at T <= 0 filled" in table.header[10]


@pytest.mark.parametrize("free_energy", [None, "zeros"], ids=["no A", "A all zero"])
def test_without_free_energy_s_is_zero_with_a_warning(caplog, free_energy):
    rho, T = np.array([1.0, 2.0]), np.array([100.0, 200.0])
    P, E = ideal_gas(rho, T)
    arrays = [P, E] + ([np.zeros_like(P)] if free_energy else [])
    with caplog.at_level(logging.WARNING, logger="eostool"):
        table = to_sesame_table(lanl_file(rho, T, arrays))
    assert not table.s.any()
    assert "no free energy" in caplog.text
    assert table.header[10] == "# eostool: s = 0: the table has no free energy A (not a real entropy)"


# --- the real sample, headers, selection ----------------------------------------------------------


def test_real_sample_converts_to_a_finite_swift_table(real_table):
    source = lanl.read(real_table("lanl/matr_009999.ses"))
    table = to_sesame_table(source)
    assert (table.num_rho, table.num_T) == (38, 27)
    assert table.P[17, 0] == pytest.approx(2.93405283e-3 * 1e9, rel=1e-15)
    assert table.u[37, 26] == pytest.approx(1.08696790e6 * 1e6, rel=1e-15)
    assert table.rho[-1] == 1.0e6
    assert table.T[-1] == 1.16e8
    assert np.isfinite(table.c).all()
    assert (table.c > 0).all()
    assert source.dropped_tables() == [101, 102, 303, 304, 305, 306]
    assert table.meta["dropped"] == "table 101, table 102, table 303, table 304, table 305, table 306"
    assert table.meta["material_id"] == "9999"


def test_header_is_swifts_12_lines_naming_what_was_derived():
    table = to_sesame_table(hand_case(), name="my_gas")
    assert len(table.header) == 12
    assert table.header[0] == "# Material my_gas"
    assert table.header[1].startswith("# version_date")
    assert table.header[11].startswith("# u[num_rho-1, num_T-1]")
    assert all(line.startswith("#") and len(line) < 100 for line in table.header)
    assert "c derived" in table.header[9]
    assert "s = (u - A)/T" in table.header[10]
    assert by_material_line(table.header[0]) is None
    assert table.material is None


def test_version_date_defaults_to_today():
    table = to_sesame_table(hand_case())
    assert table.version_date == int(datetime.date.today().strftime("%Y%m%d"))
    assert "date of conversion" in table.meta["version_date"]


def test_several_materials_need_a_choice():
    both = hand_case()
    other = hand_case().material()
    other.material_id = 88
    both.materials[88] = other
    with pytest.raises(MaterialError, match=r"several materials \(77, 88\)"):
        to_sesame_table(both)
    assert to_sesame_table(both, 88).meta["material_id"] == "88"
    with pytest.raises(MaterialError, match=r"no material 5 .*77, 88"):
        to_sesame_table(both, 5)


def test_material_without_301_is_unsupported():
    record = LanlRecord(3, 201, words=np.zeros(5))
    with pytest.raises(UnsupportedError, match=r"no table 301 \(tables present: 201\)"):
        to_sesame_table(LanlFile({3: LanlMaterial(3, [record])}))


def test_decreasing_grid_is_a_format_error():
    rho, T = np.array([1.0, 3.0, 2.0]), np.array([100.0, 200.0])
    P, E = ideal_gas(rho, T)
    with pytest.raises(FormatError, match="density grid is not strictly increasing"):
        to_sesame_table(lanl_file(rho, T, [P, E]))


# --- SWIFT style -> LANL ------------------------------------------------------------------------


def test_reference_state_of_a_linear_isotherm():
    rho = np.array([1.0, 2.0, 3.0, 4.0])
    T = np.array([10.0, 300.0, 3000.0])
    P = np.zeros((4, 3))
    P[:, 1] = 50.0 * (rho / 2.5 - 1.0)  # GPa: zero at 2.5 g/cm^3, K = rho dP/drho = 50 GPa there
    P[:, 0] = -1.0  # the 10 K and 3000 K isotherms are farther from 298 K
    P[:, 2] = 1.0
    rho0, bulk = reference_state(rho, T, P)
    assert rho0 == pytest.approx(2.5, rel=1e-14)
    assert bulk == pytest.approx(50.0, rel=1e-14)
    assert reference_state(rho, T, np.ones((4, 3))) == (0.0, 0.0)


def test_swift_to_lanl_to_swift_keeps_u_P_and_s(tmp_path):
    original = to_sesame_table(hand_case())
    path = tmp_path / "back.ses"
    material_id = default_lanl_material_id(original)  # the one its meta records
    lanl.write(from_sesame_table(original, material_id), path)
    again = lanl.read(path)
    assert again.material_ids == [77]
    assert again.material().table_ids == [101, 201, 301]
    assert "converted by eostool" in again.material().comments[101]
    back = to_sesame_table(again)
    np.testing.assert_allclose(back.rho, original.rho, rtol=1e-8)
    np.testing.assert_allclose(back.u, original.u, rtol=1e-8)
    np.testing.assert_allclose(back.P, original.P, rtol=1e-8)
    np.testing.assert_allclose(back.s, original.s, rtol=1e-7)


def test_from_sesame_table_fills_201_and_omits_A_without_entropy():
    rho = np.array([0.0, 1.0e3, 2.0e3, 3.0e3])
    T = np.array([0.0, 298.0, 1000.0])
    P = np.broadcast_to((rho[:, None] - 1.5e3) * 1.0e6, (4, 3)).copy()  # zero at 1.5 g/cm^3
    table = SesameTable(
        rho=rho,
        T=T,
        u=np.ones((4, 3)),
        P=P,
        c=np.ones((4, 3)),
        s=np.zeros((4, 3)),
        version_date=20220714,
        material="SESAME_iron",
    )
    result = from_sesame_table(table, 2140, z_mean=26.0, a_mean=55.845, day=datetime.date(1981, 2, 24))
    material = result.material(2140)
    assert material.table_301().A is None
    t201 = material.table_201()
    assert (t201.z_mean, t201.a_mean, t201.exchange_coefficient) == (26.0, 55.845, 0.0)
    assert t201.rho0 == pytest.approx(1.5)  # g/cm^3
    assert t201.bulk_modulus == pytest.approx(1.5)  # GPa: rho dP/drho = 1.5 g/cm^3 x 1 GPa/(g/cm^3)
    assert material.record(301).created == "22481"
    assert "no A (s was all zero)" in material.comments[101]


def test_from_sesame_table_warns_what_it_drops(caplog):
    with_s = to_sesame_table(hand_case())
    assert np.any(with_s.s != 0)
    with caplog.at_level(logging.WARNING, logger="eostool"):
        from_sesame_table(with_s)
    [message] = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert "dropping the sound speed c" in message
    assert "entropy" not in message  # kept as A = u - T s
    caplog.clear()
    without_s = SesameTable(
        rho=with_s.rho,
        T=with_s.T,
        u=with_s.u,
        P=with_s.P,
        c=with_s.c,
        s=np.zeros_like(with_s.s),
        version_date=20220714,
        meta={"material_id": "77"},
    )
    with caplog.at_level(logging.WARNING, logger="eostool"):
        result = from_sesame_table(without_s)
    [message] = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert "the sound speed c" in message
    assert "the entropy s (all zero" in message
    assert result.material().table_301().A is None


def test_from_sesame_table_needs_a_material_id():
    table = to_sesame_table(hand_case())
    table.meta.pop("material_id")
    with pytest.raises(UnsupportedError, match="needs a material ID"):
        from_sesame_table(table)
    with pytest.raises(MaterialError, match="must be an integer"):
        from_sesame_table(table, "iron")


def test_stewart_std_and_ext_convert_end_to_end(tmp_path):
    rho, T = np.array([1.0, 2.0, 3.0]), np.array([100.0, 200.0])
    P, E = ideal_gas(rho, T)
    words = encode_grid_table(rho, T, [P, E, E - 0.1])
    text = " INDEX     MATID =     77   NWDS =        9\n"
    index = [77.0, 190802.0, 190802.0, 1.0, 2.0, 201.0, 301.0, 5.0, float(words.size)]
    for block in (index[:5], index[5:]):
        text += "".join(f"{w:16.8E}" for w in block) + "\n"
    text += " RECORD     TYPE =  201     NWDS =        5\n" + f"{0.0:16.8E}" * 5 + "\n"
    text += f" RECORD     TYPE =  301     NWDS = {words.size:8d}\n"
    text += "\n".join("".join(f"{w:16.8E}" for w in words[p : p + 5]) for p in range(0, words.size, 5))
    (tmp_path / "NEW-SESAME-STD.TXT").write_text(text)
    table = to_sesame_table(stewart.read(tmp_path / "NEW-SESAME-STD.TXT"))
    assert table.header[0] == "# Material Stewart_77"
    np.testing.assert_allclose(table.s, 0.1e6 / T[None, :] * np.ones((3, 1)), rtol=1e-7)
