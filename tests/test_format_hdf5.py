"""eostool's HDF5 layouts: exact round trips, text -> HDF5 -> text byte for byte, the documented layout."""

from __future__ import annotations

import gzip

import h5py
import numpy as np
import pytest

import eostool
from eostool.errors import FormatError, OutputExistsError
from eostool.files import read_head
from eostool.formats import hdf5, hm80
from eostool.model import HM80Table, SesameTable

HM80_TABLES = ["swift/HM80_HHe.txt", "swift/HM80_ice.txt", "swift/HM80_rock.txt"]
SESAME_TABLES = [
    "swift/SESAME_iron_2140.txt",
    "swift/SESAME_basalt_7530.txt",
    "swift/SESAME_water_7154.txt",
    "swift/SS08_water.txt",
    "swift/CMS19_H.txt",
    "swift/CMS19_He.txt",
    "swift/CD21_HHe.txt",
]
ANEOS = "swift/ANEOS_iron_S20.txt.gz"


def awkward_values(shape, seed):
    """float64 values that a lossy store would change: many digits, subnormals, -0, inf, NaN."""
    rng = np.random.default_rng(seed)
    values = rng.standard_normal(shape) * 10.0 ** rng.integers(-300, 300, shape)
    flat = values.reshape(-1)
    flat[:5] = [5e-324, -0.0, np.inf, -np.inf, np.nan]
    return values


def sesame_table(num_rho=5, num_T=4) -> SesameTable:
    return SesameTable(
        rho=np.linspace(0.0, 1e4, num_rho) + np.pi,
        T=np.geomspace(1.0, 1e5, num_T) / 3.0,
        u=awkward_values((num_rho, num_T), 1),
        P=awkward_values((num_rho, num_T), 2),
        c=awkward_values((num_rho, num_T), 3),
        s=awkward_values((num_rho, num_T), 4),
        version_date=20220714,
        header=tuple(f"# line {i} µ° with trailing space " for i in range(12)),
        material="ANEOS_iron",
        meta={"source_file": "x.txt", "derived": "c from the table's derivatives"},
    )


def hm80_table() -> HM80Table:
    return HM80Table(
        log_rho_min=-2.302585092994046,
        log_rho_max=6.907755278982137,
        log_u_min=9.210340371976184,
        log_u_max=22.332700,
        P=awkward_values((3, 6), 5),
        T=awkward_values((3, 6), 6),
        version_date=20230710,
        header=tuple(f"# h{i}" for i in range(11)),
        material="HM80_HHe",
        meta={"source_format": "hm80"},
    )


def assert_same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    assert a.dtype == b.dtype == np.float64
    assert a.shape == b.shape
    assert np.array_equal(a.view(np.int64), b.view(np.int64))


# --- exact round trips --------------------------------------------------------------------------


def test_sesame_table_round_trips_every_bit(tmp_path):
    table = sesame_table()
    path = tmp_path / "t.h5"
    hdf5.write(table, path)
    back = hdf5.read(path)
    assert isinstance(back, SesameTable)
    for name in ("rho", "T", "u", "P", "c", "s"):
        assert_same_bits(getattr(back, name), getattr(table, name))
    assert back.header == table.header
    assert (back.material, back.version_date, back.meta) == (
        table.material,
        table.version_date,
        table.meta,
    )


def test_hm80_table_round_trips_every_bit(tmp_path):
    table = hm80_table()
    path = tmp_path / "t.h5"
    hdf5.write(table, path)
    back = hdf5.read(path)
    assert isinstance(back, HM80Table)
    assert_same_bits(back.P, table.P)
    assert_same_bits(back.T, table.T)
    for name in ("log_rho_min", "log_rho_max", "log_u_min", "log_u_max"):
        assert getattr(back, name) == getattr(table, name)
    assert (back.header, back.material, back.version_date, back.meta) == (
        table.header,
        table.material,
        table.version_date,
        table.meta,
    )


def test_empty_header_meta_and_unknown_material_round_trip(tmp_path):
    table = sesame_table()
    table.header, table.meta, table.material = (), {}, None
    hdf5.write(table, tmp_path / "t.h5")
    back = hdf5.read(tmp_path / "t.h5")
    assert (back.header, back.meta, back.material) == ((), {}, None)
    with h5py.File(tmp_path / "t.h5") as f:
        assert f.attrs["material_id"] == -1


@pytest.mark.parametrize("name", HM80_TABLES)
def test_hm80_text_to_hdf5_to_text_is_byte_exact(real_table, tmp_path, name):
    path = real_table(name)
    eostool.write_table(eostool.read_table(path, "hm80"), tmp_path / "t.h5", "hdf5")
    eostool.write_table(eostool.read_table(tmp_path / "t.h5", "hdf5"), tmp_path / "t.txt", "hm80")
    assert (tmp_path / "t.txt").read_bytes() == path.read_bytes()


@pytest.mark.parametrize("name", SESAME_TABLES)
def test_sesame_text_to_hdf5_to_text_is_byte_exact(real_table, tmp_path, name):
    pytest.importorskip("eostool.formats.swift", reason="the SWIFT SESAME-style text format is not there yet")
    path = real_table(name)
    eostool.write_table(eostool.read_table(path, "swift"), tmp_path / "t.h5", "hdf5")
    eostool.write_table(eostool.read_table(tmp_path / "t.h5", "hdf5"), tmp_path / "t.txt", "swift")
    assert (tmp_path / "t.txt").read_bytes() == path.read_bytes()


@pytest.fixture(scope="module")
def aneos_iron():
    """The ANEOS iron table, parsed once for this module: (path, table)."""
    pytest.importorskip("eostool.formats.swift", reason="the SWIFT SESAME-style text format is not there yet")
    from conftest import real_table_path

    path = real_table_path(ANEOS)
    return path, eostool.read_table(path, "swift")


def test_aneos_iron_text_to_hdf5_to_text_is_byte_exact(aneos_iron, tmp_path):
    path, table = aneos_iron
    eostool.write_table(table, tmp_path / "t.h5", "hdf5")
    back = eostool.read_table(tmp_path / "t.h5")
    assert back.u.shape == (836, 812)
    eostool.write_table(back, tmp_path / "t.txt", "swift")
    assert (tmp_path / "t.txt").read_bytes() == gzip.decompress(path.read_bytes())


# --- the documented layout (docs/formats.md) ------------------------------------------------------


def test_sesame_layout_is_as_documented(tmp_path):
    table = sesame_table(num_rho=5, num_T=4)
    hdf5.write(table, tmp_path / "t.h5")
    with h5py.File(tmp_path / "t.h5", "r") as f:
        assert f.attrs["eostool_layout"] == "sesame"
        assert f.attrs["eostool_layout_version"] == 1
        assert f.attrs["eostool_version"] == eostool.__version__
        assert f.attrs["material"] == "ANEOS_iron"
        assert f.attrs["material_id"] == 401
        assert f.attrs["version_date"] == 20220714
        assert list(f.attrs["header"]) == list(table.header)
        assert dict(f["provenance"].attrs) == table.meta
        units = {"rho": "kg/m^3", "T": "K", "u": "J/kg", "P": "Pa", "c": "m/s", "s": "J/K/kg"}
        for name, unit in units.items():
            assert f[name].attrs["units"] == unit
            assert f[name].dtype == np.float64
            assert f[name].compression is None
        assert f["rho"].shape == (5,)
        assert f["T"].shape == (4,)
        assert f["P"].shape == (5, 4)
        assert f["P"].dims[0][0].name == "/rho"
        assert f["P"].dims[1][0].name == "/T"
        np.testing.assert_array_equal(f["P"][()], table.P)


def test_hm80_layout_is_as_documented(tmp_path):
    table = hm80_table()
    hdf5.write(table, tmp_path / "t.h5")
    with h5py.File(tmp_path / "t.h5", "r") as f:
        assert f.attrs["eostool_layout"] == "hm80"
        assert f.attrs["material_id"] == 200
        assert (f.attrs["num_rho"], f.attrs["num_u"]) == (3, 6)
        assert f.attrs["log_rho_min"] == table.log_rho_min
        assert f.attrs["log_u_max"] == table.log_u_max
        assert (f["P"].attrs["units"], f["T"].attrs["units"]) == ("Pa", "K")
        np.testing.assert_array_equal(f["log_u"][()], table.log_u)
        assert f["T"].dims[0][0].name == "/log_rho"


# --- detection and errors -----------------------------------------------------------------------


def test_identify_by_signature(tmp_path, real_table):
    hdf5.write(hm80_table(), tmp_path / "t.bin")
    assert hdf5.identify(tmp_path / "t.bin", read_head(tmp_path / "t.bin"))
    text = real_table("swift/HM80_ice.txt")
    assert not hdf5.identify(text, read_head(text))


def test_identify_finds_the_signature_after_a_user_block(tmp_path):
    path = tmp_path / "ub.h5"
    with h5py.File(path, "w", userblock_size=512) as f:
        f.create_dataset("x", data=[1.0])
    head = read_head(path)
    assert head[:8] != hdf5.SIGNATURE
    assert hdf5.identify(path, head)


def test_gzipped_hdf5_file_is_read(tmp_path):
    table = hm80_table()
    hdf5.write(table, tmp_path / "t.h5")
    zipped = tmp_path / "t.h5.gz"
    zipped.write_bytes(gzip.compress((tmp_path / "t.h5").read_bytes()))
    assert hdf5.identify(zipped, read_head(zipped))
    assert_same_bits(hdf5.read(zipped).P, table.P)


def test_foreign_hdf5_file_is_a_clear_format_error(tmp_path):
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f.create_dataset("density", data=[1.0, 2.0])
    with pytest.raises(FormatError, match="not in an eostool layout") as info:
        hdf5.read(path)
    assert "density" in str(info.value)
    assert info.value.path == path


def test_unknown_or_newer_layout_is_a_format_error(tmp_path):
    path = tmp_path / "t.h5"
    hdf5.write(hm80_table(), path)
    with h5py.File(path, "a") as f:
        f.attrs["eostool_layout_version"] = 99
    with pytest.raises(FormatError, match="version 99"):
        hdf5.read(path)
    with h5py.File(path, "a") as f:
        f.attrs["eostool_layout_version"] = 1
        f.attrs["eostool_layout"] = "lanl"
    with pytest.raises(FormatError, match="unknown eostool HDF5 layout 'lanl'"):
        hdf5.read(path)


def test_missing_dataset_or_wrong_shape_is_named(tmp_path):
    path = tmp_path / "t.h5"
    hdf5.write(sesame_table(), path)
    with h5py.File(path, "a") as f:
        del f["s"]
    with pytest.raises(FormatError, match="lacks the dataset 's'"):
        hdf5.read(path)
    hdf5.write(sesame_table(), path)
    with h5py.File(path, "a") as f:
        del f["c"]
        f.create_dataset("c", data=np.zeros((4, 5)))
    with pytest.raises(FormatError, match=r"'c' has shape \(4, 5\)"):
        hdf5.read(path)


def test_text_file_read_as_hdf5_is_a_format_error(real_table):
    with pytest.raises(FormatError, match="not a readable HDF5 file"):
        hdf5.read(real_table("swift/HM80_ice.txt"))


def test_writer_refuses_other_objects_and_inconsistent_shapes(tmp_path):
    with pytest.raises(FormatError, match="not dict"):
        hdf5.write({}, tmp_path / "x.h5")
    table = sesame_table()
    table.P = table.P[:, :2]
    with pytest.raises(FormatError, match="P has shape"):
        hdf5.write(table, tmp_path / "y.h5")


def test_write_table_refuses_to_overwrite_without_force(tmp_path):
    path = tmp_path / "t.h5"
    eostool.write_table(hm80_table(), path, "hdf5")
    with pytest.raises(OutputExistsError):
        eostool.write_table(sesame_table(), path, "hdf5")
    eostool.write_table(sesame_table(), path, "hdf5", force=True)
    assert isinstance(hdf5.read(path), SesameTable)
    assert [p.name for p in tmp_path.iterdir()] == ["t.h5"]


def test_hm80_text_read_back_matches_through_both_formats(real_table, tmp_path):
    path = real_table("swift/HM80_rock.txt")
    text = hm80.read(path)
    hdf5.write(text, tmp_path / "t.h5")
    back = hdf5.read(tmp_path / "t.h5")
    assert_same_bits(back.P, text.P)
    assert_same_bits(back.T, text.T)
    assert back.meta == {"source": str(path), "source_format": "hm80"}


def test_detect_picks_hdf5_whatever_the_name(tmp_path):
    pytest.importorskip("eostool.formats.swift", reason="detection needs every format module")
    from eostool.formats.registry import detect

    path = tmp_path / "HM80_ice.txt"
    hdf5.write(hm80_table(), path)
    assert detect(path).name == "hdf5"
    assert isinstance(eostool.read_table(path), HM80Table)
