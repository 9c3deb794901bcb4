"""The format registry: detection by content, atomic writes, gzip outputs, directories of tables."""

from __future__ import annotations

import gzip

import pytest

import eostool
from eostool.errors import FormatError, OutputExistsError
from eostool.files import atomic_path
from eostool.formats.registry import detect, table_files_in


def test_detection_reads_content_not_names(tmp_path, real_table):
    disguised = tmp_path / "iron.dat"
    disguised.write_bytes(real_table("swift/SESAME_iron_2140.txt").read_bytes())
    assert detect(disguised).name == "swift"
    hm80 = tmp_path / "ice.h5"
    hm80.write_bytes(real_table("swift/HM80_ice.txt").read_bytes())
    assert detect(hm80).name == "hm80"


def test_an_unrecognised_text_file_is_named_as_such(tmp_path):
    notes = tmp_path / "notes.txt"
    notes.write_text("# some notes\nnot a table\n")
    with pytest.raises(FormatError, match=r"notes\.txt: not a table eostool recognises"):
        detect(notes)


def test_gz_output_is_compressed_and_reads_back(tmp_path, real_table):
    source = real_table("swift/SESAME_basalt_7530.txt")
    table = eostool.read_table(source)
    out = eostool.write_table(table, tmp_path / "basalt.txt.gz", "swift")
    assert gzip.decompress(out.read_bytes()) == source.read_bytes()
    assert eostool.read_table(out).P.tobytes() == table.P.tobytes()


def test_hdf5_is_not_gzipped_on_top(tmp_path, real_table):
    table = eostool.read_table(real_table("swift/HM80_ice.txt"))
    with pytest.raises(FormatError, match=r"name the output \.h5"):
        eostool.write_table(table, tmp_path / "ice.h5.gz", "hdf5")


def test_atomic_path_keeps_an_existing_file_and_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("good")
    with pytest.raises(OutputExistsError, match="--force"), atomic_path(target):
        pass

    def failing_write():
        with atomic_path(target, force=True) as tmp:
            tmp.write_text("half")
            raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        failing_write()
    assert target.read_text() == "good"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


def test_outputs_get_ordinary_permissions(tmp_path):
    with atomic_path(tmp_path / "out.txt") as tmp:
        tmp.write_text("x")
    assert (tmp_path / "out.txt").stat().st_mode & 0o044 == 0o044


def test_a_directory_of_inputs_holds_only_its_tables(tmp_path, real_table):
    (tmp_path / "README.md").write_text("# tables\n")
    (tmp_path / "manifest.json").write_text("{}\n")
    (tmp_path / ".hidden.txt.part").write_text("partial")
    (tmp_path / "HM80_ice.txt").write_bytes(real_table("swift/HM80_ice.txt").read_bytes())
    assert [p.name for p in table_files_in(tmp_path)] == ["HM80_ice.txt"]
