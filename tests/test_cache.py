"""The checksum-keyed HDF5 copies of text tables: same table to the bit, keyed by content."""

from __future__ import annotations

import numpy as np
import pytest

from eostool.eos.sesame import Sesame
from eostool.formats import cache
from eostool.formats.registry import read_table


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("EOSTOOL_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache" / "tables"


def test_cached_copy_holds_the_same_table_to_the_bit(real_table, cache_dir):
    path = real_table("swift/SESAME_iron_2140.txt")
    direct = read_table(path)
    first = cache.read_table_cached(path)
    copies = list(cache_dir.glob("*.h5"))
    assert len(copies) == 1
    assert copies[0].name.startswith(cache.sha256_of(path))
    second = cache.read_table_cached(path)  # now from the copy
    for name in ("rho", "T", "u", "P", "c", "s"):
        assert np.array_equal(getattr(second, name), getattr(direct, name), equal_nan=True)
        assert np.array_equal(getattr(first, name), getattr(direct, name), equal_nan=True)
    assert second.header == direct.header
    assert second.version_date == direct.version_date
    rho, u = np.geomspace(100, 3e4, 200), np.geomspace(1e4, 1e8, 200)
    assert np.array_equal(
        Sesame(second, precision="float32").pressure(rho, u),
        Sesame(direct, precision="float32").pressure(rho, u),
    )


def test_a_changed_file_gets_a_new_copy(real_table, cache_dir, tmp_path):
    text = real_table("swift/SESAME_iron_2140.txt").read_text()
    path = tmp_path / "table.txt"
    path.write_text(text)
    cache.read_table_cached(path)
    lines = text.splitlines(keepends=True)
    path.write_text("".join(lines[:-1]) + lines[-1].replace("e", "E"))  # same numbers, new bytes
    cache.read_table_cached(path)
    assert len(list(cache_dir.glob("*.h5"))) == 2


def test_cache_off_writes_nothing(real_table, tmp_path, monkeypatch):
    monkeypatch.setenv("EOSTOOL_CACHE_DIR", "off")
    assert cache.cache_dir() is None
    table = cache.read_table_cached(real_table("swift/HM80_ice.txt"))
    assert table.P.shape == (table.num_rho, table.num_u)
    assert not any(tmp_path.iterdir())


def test_an_unwritable_cache_is_skipped(real_table, tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("EOSTOOL_CACHE_DIR", str(blocker))
    table = cache.read_table_cached(real_table("swift/HM80_ice.txt"))
    assert table.num_rho > 1
