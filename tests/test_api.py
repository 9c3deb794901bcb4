"""The Python API: eostool.material() and its table look-up."""

from __future__ import annotations

import numpy as np
import pytest

import eostool
from eostool.errors import InputError, MaterialError, TableNotFoundError


def test_material_by_name_evaluates_scalars_to_floats():
    iron = eostool.material("Til_iron")
    P = iron.pressure(7800.0, 1.0e6)
    assert isinstance(P, float)
    assert P == pytest.approx(1.44857149e10, rel=2e-5)
    assert iron.info.id == 100


def test_material_by_id_broadcasts_arrays():
    water = eostool.material(102)
    rho = np.array([[998.0], [1100.0]])
    u = np.array([1e5, 1e6, 1e7])
    assert water.pressure(rho, u).shape == (2, 3)


def test_ideal_gas_takes_gamma():
    gas = eostool.material("idg_def", gamma=1.4)
    assert gas.pressure(2.0, 10.0) == pytest.approx(0.4 * 2.0 * 10.0)


def test_missing_table_says_how_to_get_it(tmp_path):
    with pytest.raises(TableNotFoundError, match="eostool fetch ANEOS_iron"):
        eostool.material("ANEOS_iron", data_dir=tmp_path)


def test_table_found_in_the_data_directory(tmp_path, real_table):
    source = real_table("swift/HM80_ice.txt")
    (tmp_path / "HM80_ice.txt").write_bytes(source.read_bytes())
    ice = eostool.material("HM80_ice", data_dir=tmp_path)
    assert ice.pressure(719.692017, 523424.969) == pytest.approx(1.922672e9, rel=2e-5)


def test_table_path_names_its_material(real_table):
    path = real_table("swift/SESAME_iron_2140.txt")
    eos = eostool.material(path)
    assert eos.info.name == "SESAME_iron"


def test_custom_tillotson_needs_a_parameter_file():
    with pytest.raises(TableNotFoundError, match="table=FILE") as caught:
        eostool.material("Til_custom_3")
    assert caught.value.render({"table": "--table"}).endswith("give it as --table FILE")


def test_unknown_material_is_a_clear_error():
    with pytest.raises(MaterialError, match="unknown material"):
        eostool.material("unobtainium")


def test_analytic_material_refuses_a_table(real_table):
    with pytest.raises(MaterialError, match="analytic and reads no table"):
        eostool.material("Til_iron", table=real_table("swift/SESAME_iron_2140.txt"))


def test_ideal_gas_options_are_refused_by_other_materials():
    with pytest.raises(MaterialError, match="options of the ideal gas"):
        eostool.material("Til_iron", gamma=1.4)


def test_a_table_published_for_another_material_is_warned_about(real_table, caplog):
    eostool.material("ANEOS_iron", table=real_table("swift/SESAME_iron_2140.txt"))
    assert "SESAME_iron's published table, read here as ANEOS_iron" in caplog.text


def test_inputs_that_do_not_broadcast_are_an_eostool_error():
    iron = eostool.material("Til_iron")
    with pytest.raises(InputError, match=r"\(3,\) and \(2,\) do not broadcast"):
        iron.pressure([1.0, 2.0, 3.0], [1.0, 2.0])
    with pytest.raises(InputError, match="numbers"):
        iron.pressure("dense", 1.0)


def test_scalar_inputs_give_python_floats_for_every_lookup():
    iron = eostool.material("Til_iron")
    assert type(iron.internal_energy_from_temperature(7800.0, 1000.0)) is float
    assert type(iron.temperature(7800.0, 1e6)) is float


def test_ideal_gas_with_heat_capacity_has_a_temperature():
    gas = eostool.material("idg_def", c_v=1000.0)
    assert gas.temperature(2.0, 3.0e5) == pytest.approx(300.0)
    assert gas.pressure_from_temperature(2.0, 300.0) == pytest.approx((2.0 / 3.0) * 2.0 * 3.0e5)
    assert gas.density_from_pressure_temperature(4.0e5, 300.0) == pytest.approx(2.0)


def test_tables_compute_in_swifts_float32_by_default(real_table):
    path = real_table("swift/SESAME_iron_2140.txt")
    swift_like = eostool.material("SESAME_iron", table=path)
    double = eostool.material("SESAME_iron", table=path, precision="float64")
    # SWIFT's own float32 result, to the last float32 digit
    assert swift_like.pressure(5361.81299, 4851843.0) == pytest.approx(8.20600986e9, rel=1e-7)
    assert double.pressure(5361.81299, 4851843.0) == pytest.approx(8.20600986e9, rel=2e-5)
    assert double.pressure(5361.81299, 4851843.0) != swift_like.pressure(5361.81299, 4851843.0)


def test_precision_is_checked_and_analytic_materials_take_it_as_a_no_op():
    iron = eostool.material("Til_iron")
    assert eostool.material("Til_iron", precision="float64").pressure(7800.0, 1e6) == iron.pressure(
        7800.0, 1e6
    )
    with pytest.raises(MaterialError, match="unknown precision 'float16'"):
        eostool.material("Til_iron", precision="float16")
