"""The checksum-keyed copies of text tables and of what the core derives from them: the same table
to the bit, keyed by content, rebuilt when damaged, skipped when the cache is off or unwritable."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import eostool
from eostool import resolve
from eostool.eos.bracket import RowSearch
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
    copies = list(cache_dir.glob("*/table-auto"))
    assert len(copies) == 1
    assert copies[0].parent.name == f"{cache.sha256_of(path)}.v{cache.CACHE_VERSION}"
    second = cache.read_table_cached(path)  # now from the copy
    assert second.meta["cached_from"] == str(path)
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


def test_an_hm80_copy_is_the_same_table_and_a_damaged_copy_is_read_again(real_table, cache_dir):
    path = real_table("swift/HM80_ice.txt")
    direct = read_table(path)
    cache.read_table_cached(path)
    kept = cache.read_table_cached(path)
    assert np.array_equal(kept.P, direct.P)
    assert np.array_equal(kept.T, direct.T)
    for name in ("log_rho_min", "log_rho_max", "log_u_min", "log_u_max", "version_date", "header"):
        assert getattr(kept, name) == getattr(direct, name)
    kept.P[0, 0] = -1.0  # copy-on-write: the cached file is not changed
    assert cache.read_table_cached(path).P[0, 0] == direct.P[0, 0]
    (fields,) = cache_dir.glob("*/table-auto/fields.npy")
    fields.write_bytes(b"damaged")
    assert np.array_equal(cache.read_table_cached(path).P, direct.P)


def test_a_changed_file_gets_a_new_copy(real_table, cache_dir, tmp_path):
    text = real_table("swift/SESAME_iron_2140.txt").read_text()
    path = tmp_path / "table.txt"
    path.write_text(text)
    cache.read_table_cached(path)
    lines = text.splitlines(keepends=True)
    path.write_text("".join(lines[:-1]) + lines[-1].replace("e", "E"))  # same numbers, new bytes
    cache.read_table_cached(path)
    assert len(list(cache_dir.glob("*/table-auto"))) == 2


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


# --- the search buckets kept beside the copy ---------------------------------------------------
BUNDLED = Path(__file__).resolve().parents[1] / "tables" / "Til_iron_custom.txt"


def _searches(path):
    """A table's EoS built through the resolver (so with the cache), and its ln u and ln s searches."""
    eos = eostool.material(path)
    return eos, eos._u_cells, eos._s_cells


def test_search_buckets_are_kept_and_the_second_run_uses_them(cache_dir):
    first, u_first, _ = _searches(BUNDLED)
    assert not u_first.restored
    sets = sorted(p.name for p in cache_dir.glob("*/*"))
    assert sets == [
        "P-cells-float32-v1",
        "log_s-float32-rowsearch1",
        "log_u-float32-rowsearch1",
        "prepared-float32-v1",
        "table-auto",
    ]
    rho, u = np.geomspace(10, 3e4, 5000), np.geomspace(1e3, 1e9, 5000)
    made = {q: getattr(first, q)(rho, u) for q in ("pressure", "temperature", "sound_speed")}
    assert "c-cells-float32-v1" in {p.name for p in cache_dir.glob("*/*")}
    resolve._load_cached.cache_clear()
    second, u_second, s_second = _searches(BUNDLED)
    assert u_second.restored
    assert s_second.restored
    for quantity, values in made.items():  # P, c and s from the kept cells: the same to the bit
        assert np.array_equal(getattr(second, quantity)(rho, u), values, equal_nan=True)


def test_kept_entropy_buckets_give_the_same_u_from_s(real_table, cache_dir):
    path = real_table("swift/SESAME_basalt_7530.txt")
    first, _, _ = _searches(path)
    rho = np.geomspace(10, 3e4, 5000)
    s = first.entropy_from_temperature(rho, np.geomspace(10, 1e5, 5000))
    u = first.internal_energy_from_entropy(rho, s)
    s_of_u = first.entropy(rho, u)  # from its cells' ln s pairs, then kept
    assert "s-cells-float32-v1" in {p.name for p in cache_dir.glob("*/*")}
    resolve._load_cached.cache_clear()
    second, _, s_search = _searches(path)
    assert s_search.restored
    assert np.array_equal(second.internal_energy_from_entropy(rho, s), u)
    assert np.array_equal(second.entropy(rho, u), s_of_u, equal_nan=True)


def test_buckets_of_other_values_or_a_damaged_set_are_rebuilt(cache_dir):
    path = BUNDLED
    eos, search, _ = _searches(path)
    state = search.state()
    other = RowSearch(eos.prepared.log_u[:, ::-1].copy(), 1.0, state=state)  # other values
    assert not other.restored
    assert RowSearch(eos.prepared.log_u, 2.0, state=state).restored is False  # other buckets per node
    assert RowSearch(eos.prepared.log_u, 1.0, state=state).restored
    for missing in ("level0.records", "level1.segment_of", "run_end"):  # an incomplete set
        partial = {k: v for k, v in state.items() if k != missing}
        assert not RowSearch(eos.prepared.log_u, 1.0, state=partial).restored, missing
    (folder,) = cache_dir.glob("*/log_u-*")
    next(folder.glob("level0.records.npy")).write_bytes(b"not an array")
    resolve._load_cached.cache_clear()
    _, rebuilt, _ = _searches(path)
    assert not rebuilt.restored
    resolve._load_cached.cache_clear()
    assert _searches(path)[1].restored  # the damaged set was replaced
    rows = np.arange(2000) % eos.prepared.log_u.shape[0]
    log_u = np.log(np.geomspace(1e3, 1e9, 2000)).astype(np.float32)
    for got, want in zip(rebuilt.cells(rows, log_u), search.cells(rows, log_u), strict=True):
        assert np.array_equal(got, want)


@pytest.mark.parametrize("damage", ["bytes", "shape"])
def test_kept_cells_that_are_damaged_or_of_another_shape_are_made_again(cache_dir, damage):
    first = eostool.material(BUNDLED)
    rho, u = np.geomspace(10, 3e4, 3000), np.geomspace(1e3, 1e9, 3000)
    want = first.pressure(rho, u), first.sound_speed(rho, u)
    for name in ("P-cells", "c-cells"):
        (folder,) = cache_dir.glob(f"*/{name}-float32-v*")
        member = folder / ("log_P.npy" if name == "P-cells" else "log_c.npy")
        if damage == "bytes":  # the recorded CRC-32 no longer matches
            member.write_bytes(member.read_bytes()[:-8] + b"damaged!")
        else:  # a well-formed set, with its sums, for a table of another size
            cache.DerivedArrays(folder.parent).save(folder.name, {member.stem: np.zeros(7, np.complex64)})
    resolve._load_cached.cache_clear()
    again = eostool.material(BUNDLED)
    got = again.pressure(rho, u), again.sound_speed(rho, u)
    for g, w in zip(got, want, strict=True):
        assert np.array_equal(g, w, equal_nan=True)
    shape = (again.num_rho * (again.num_T - 1),)
    assert again._log_P_pairs.shape == shape
    assert again._c_tables[0].shape == shape


def test_cache_off_keeps_no_buckets(monkeypatch):
    monkeypatch.setenv("EOSTOOL_CACHE_DIR", "off")
    resolve._load_cached.cache_clear()
    eos, search, _ = _searches(BUNDLED)
    assert eos.store is None
    assert not search.restored


def test_kept_prepared_values_are_the_computed_ones(cache_dir):
    import dataclasses

    computed = eostool.material(BUNDLED).prepared
    assert list(cache_dir.glob("*/prepared-float32-v1"))
    resolve._load_cached.cache_clear()
    kept = eostool.material(BUNDLED).prepared
    for field in dataclasses.fields(computed):
        a, b = getattr(computed, field.name), getattr(kept, field.name)
        assert np.array_equal(a, b), field.name
        assert np.asarray(a).dtype == np.asarray(b).dtype, field.name
    (numbers,) = cache_dir.glob("*/prepared-float32-v1/numbers.npy")
    numbers.unlink()  # a set of another layout: prepared again
    resolve._load_cached.cache_clear()
    assert eostool.material(BUNDLED).prepared.u_fixed == computed.u_fixed


def _digest(path):
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def test_a_files_digest_is_noted_and_the_note_follows_the_file(tmp_path, cache_dir):
    import os

    table = tmp_path / "t.txt"
    table.write_bytes(b"first version\n")
    old = 1_600_000_000 * 10**9  # an mtime long past: not racy
    os.utime(table, ns=(old, old))
    cache._sha256_cached.cache_clear()
    assert cache.sha256_of(table) == _digest(table)
    (note,) = (cache_dir.parent / "digests").iterdir()
    # the next process reads the note: a note saying another digest is believed while size and
    # mtime match (which is how a note saves hashing the file again)...
    stamp = note.read_text().rsplit("\n", 1)[0]
    note.write_text(f"{stamp}\n{'0' * 64}")
    cache._sha256_cached.cache_clear()
    assert cache.sha256_of(table) == "0" * 64
    # ...and forgotten as soon as the file changes
    table.write_bytes(b"second version, longer\n")
    os.utime(table, ns=(old + 1, old + 1))
    cache._sha256_cached.cache_clear()
    assert cache.sha256_of(table) == _digest(table)
    # a damaged note is not believed either
    note.write_text("garbage")
    cache._sha256_cached.cache_clear()
    assert cache.sha256_of(table) == _digest(table)


def test_a_file_changed_just_now_gets_no_note(tmp_path, cache_dir):
    table = tmp_path / "t.txt"
    table.write_bytes(b"fresh\n")  # mtime now: it could change again within the same tick
    cache._sha256_cached.cache_clear()
    assert cache.sha256_of(table) == _digest(table)
    assert not (cache_dir.parent / "digests").exists()


def test_the_cache_off_notes_no_digest(tmp_path, monkeypatch):
    monkeypatch.setenv("EOSTOOL_CACHE_DIR", "off")
    table = tmp_path / "t.txt"
    table.write_bytes(b"x\n")
    cache._sha256_cached.cache_clear()
    assert cache.sha256_of(table) == _digest(table)


def test_a_name_that_is_not_utf8_is_noted_too(tmp_path, cache_dir):
    import os

    table = tmp_path / os.fsdecode(b"bad\xff.txt")
    table.write_bytes(b"x\n")
    old = 1_600_000_000 * 10**9
    os.utime(table, ns=(old, old))
    cache._sha256_cached.cache_clear()
    assert cache.sha256_of(table) == _digest(table)
    assert len(list((cache_dir.parent / "digests").iterdir())) == 1
    cache._sha256_cached.cache_clear()
    assert cache.sha256_of(table) == _digest(table)  # read back from the note
