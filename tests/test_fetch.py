"""Tests of eostool.fetch: the manifest, verified downloads from a loopback server, local imports,
table states and SWIFT parameter lines. No test reaches beyond 127.0.0.1."""

from __future__ import annotations

import gzip
import json
import logging
import zipfile
from pathlib import Path

import pytest
from fetch_helpers import (
    SESAME_RHO,
    SESAME_T,
    TableServer,
    dead_url,
    hm80_pressure,
    hm80_text,
    listing,
    make_manifest,
    sesame_text,
    sesame_u,
    sha256,
)

from eostool import materials
from eostool.errors import FetchError, MaterialError
from eostool.fetch import download as fetching
from eostool.fetch.sources import HttpSource
from eostool.formats.registry import read_table

REPO = Path(__file__).resolve().parent.parent

TABLES = {
    "HM80_ice.txt": hm80_text("HM80_ice").encode(),
    "SESAME_iron_2140.txt": sesame_text("SESAME iron").encode(),
    "CMS19_H.txt": sesame_text("CMS19 H", version_date=20220905).encode(),
}
VARIANTS = {"CMS19_H.txt": sesame_text("CMS19 H", version_date=20220905, scale=2.0).encode()}
FAST = {"retries": 2, "backoff": 0.001, "timeout": 5.0}


def corrupted(data: bytes) -> bytes:
    """The same bytes with one digit changed: same size, different hash."""
    index = data.index(b"e+0") - 1
    digit = b"1" if data[index : index + 1] != b"1" else b"2"
    return data[:index] + digit + data[index + 1 :]


@pytest.fixture(autouse=True)
def _isolated(monkeypatch, tmp_path):
    monkeypatch.delenv(fetching.ENV_MIRROR, raising=False)
    monkeypatch.setenv("EOSTOOL_DATA_DIR", str(tmp_path / "default-data-dir"))
    for key in ("NO_PROXY", "no_proxy"):
        monkeypatch.setenv(key, "127.0.0.1,localhost")


@pytest.fixture
def server():
    with TableServer(TABLES) as running:
        yield running


@pytest.fixture
def manifest(server):
    return fetching.load_manifest(make_manifest(TABLES, server.url, VARIANTS))


@pytest.fixture
def dest(tmp_path):
    return tmp_path / "data"


# ------------------------------------------------------------------------------------------------
# The real manifest


def test_real_manifest_lists_every_published_table_with_registry_materials():
    real = fetching.load_manifest()
    with_tables = {m.table_file: m for m in materials.MATERIALS if m.table_file}
    assert {e.file for e in real.entries} == set(with_tables)
    assert len(real.entries) == 14
    assert real.url_base == "https://virgodb.cosma.dur.ac.uk/swift-webstorage/EoS/"
    for entry in real.entries:
        assert entry.materials == (with_tables[entry.file],)
        assert entry.format == ("hm80" if entry.file.startswith("HM80") else "swift")
        assert len(entry.sha256) == 64
    assert {e.file for e in real.entries if e.variants} == {"CMS19_H.txt", "CMS19_He.txt", "CD21_HHe.txt"}
    assert real.entry("CD21_HHe.txt").variants[0].size == 1784949


def test_package_manifest_and_tables_manifest_are_the_same_file():
    shipped = fetching.default_manifest_path().read_bytes()
    assert (REPO / "tables" / "manifest.json").read_bytes() == shipped


SHARED_SWIFT = [
    "SESAME_iron_2140.txt",
    "SESAME_basalt_7530.txt",
    "SESAME_water_7154.txt",
    "SS08_water.txt",
    "CD21_HHe.txt",
    "HM80_HHe.txt",
    "HM80_ice.txt",
    "HM80_rock.txt",
    "ANEOS_iron_S20.txt.gz",
]


@pytest.mark.parametrize("name", SHARED_SWIFT)
def test_real_manifest_verifies_the_real_tables(real_table, name):
    path = real_table(f"swift/{name}")
    entry = fetching.load_manifest().entry(name)
    size, digest = fetching.file_digest(path)  # the gzipped ANEOS table is hashed unzipped
    assert (size, digest) == (entry.size, entry.sha256)
    assert entry.state_of(size, digest) == fetching.VERIFIED


@pytest.mark.parametrize("name", ["CMS19_H.txt", "CMS19_He.txt"])
def test_real_manifest_knows_the_woma_cms19_tables_as_variants(real_table, name):
    path = real_table(f"swift/{name}")
    entry = fetching.load_manifest().entry(name)
    assert entry.state_of(*fetching.file_digest(path)) == fetching.VARIANT


def test_import_of_real_tables_with_the_real_manifest(real_table, tmp_path):
    shared = real_table("swift/HM80_ice.txt").parent
    real_table("swift/CMS19_H.txt")
    results = fetching.fetch(
        ["HM80_ice", "SESAME_iron", "CMS19_H"], directory=tmp_path / "data", from_path=shared
    )
    assert [(r.action, r.state) for r in results] == [
        (fetching.IMPORTED, fetching.VERIFIED),
        (fetching.IMPORTED, fetching.VERIFIED),
        (fetching.IMPORTED, fetching.VARIANT),
    ]
    assert listing(tmp_path / "data") == ["CMS19_H.txt", "HM80_ice.txt", "SESAME_iron_2140.txt"]


def test_names_ids_and_file_names_select_the_same_entry():
    real = fetching.load_manifest()
    picked = real.select(
        [
            "ANEOS_iron",
            "aneos_iron",
            401,
            "401",
            "ANEOS_iron_S20.txt",
            "ANEOS_iron_S20.txt.gz",
            "ANEOS_IRON_S20.TXT",
        ]
    )
    assert [e.file for e in picked] == ["ANEOS_iron_S20.txt"]


def test_selecting_a_material_without_a_table_is_a_clear_error():
    real = fetching.load_manifest()
    with pytest.raises(MaterialError, match=r"Til_iron .*needs no table"):
        real.select(["Til_iron"])
    with pytest.raises(MaterialError, match="you provide"):
        real.select(["custom_3"])
    with pytest.raises(MaterialError, match="did you mean ANEOS_iron"):
        real.select(["ANEOS_irn"])


def test_a_table_missing_from_the_manifest_is_a_fetch_error(manifest):
    with pytest.raises(FetchError, match=r"ANEOS_iron_S20\.txt is not in the manifest"):
        manifest.select(["ANEOS_iron"])


def test_a_manifest_that_disagrees_with_the_registry_is_rejected():
    data = {
        "url_base": "http://127.0.0.1/",
        "tables": [
            {
                "file": "HM80_ice.txt",
                "materials": [{"name": "HM80_ice", "id": 202}],
                "size": 1,
                "sha256": "0" * 64,
            }
        ],
    }
    with pytest.raises(FetchError, match="registry says 201"):
        fetching.load_manifest(data)


def test_a_malformed_manifest_file_names_the_file_and_line(tmp_path):
    path = tmp_path / "manifest.json"
    path.write_text('{"url_base": "x",\n "tables": [\n')
    with pytest.raises(FetchError, match=r"manifest.json, line 3"):
        fetching.load_manifest(path)
    path.write_text(
        json.dumps({"url_base": "x", "tables": [{"file": "HM80_ice.txt", "size": 1, "sha256": "abc"}]})
    )
    with pytest.raises(FetchError, match="not a SHA-256"):
        fetching.load_manifest(path)


# ------------------------------------------------------------------------------------------------
# Fetching over HTTP


def test_clean_fetch_writes_verified_readable_tables_and_nothing_else(server, manifest, dest):
    results = fetching.fetch(None, directory=dest, manifest=manifest, **FAST)
    assert [(r.action, r.state) for r in results] == [(fetching.FETCHED, fetching.VERIFIED)] * 3
    assert listing(dest) == sorted(TABLES)
    for name, data in TABLES.items():
        assert (dest / name).read_bytes() == data
        assert (dest / name).stat().st_mode & 0o777 == 0o644
    hm80 = read_table(dest / "HM80_ice.txt", format="hm80")
    assert hm80.P[2, 1] == pytest.approx(hm80_pressure(2, 1))
    sesame = read_table(dest / "SESAME_iron_2140.txt", format="swift")
    assert sesame.u[1, 1] == pytest.approx(sesame_u(SESAME_RHO[1], SESAME_T[1]))
    assert server.requests == list(TABLES)


def test_fetch_by_material_name_fetches_only_that_table(server, manifest, dest):
    (result,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert result.ok
    assert result.path == dest / "HM80_ice.txt"
    assert result.source == server.url + "HM80_ice.txt"
    assert listing(dest) == ["HM80_ice.txt"]


def test_a_wrong_hash_is_rejected_and_leaves_nothing(server, manifest, dest):
    server.files["SESAME_iron_2140.txt"] = corrupted(TABLES["SESAME_iron_2140.txt"])
    (result,) = fetching.fetch(["SESAME_iron"], directory=dest, manifest=manifest, **FAST)
    assert result.action == fetching.FAILED
    assert "SHA-256" in result.message
    assert sha256(TABLES["SESAME_iron_2140.txt"]) in result.message
    assert listing(dest) == []


def test_a_wrong_size_is_rejected_and_leaves_nothing(server, manifest, dest):
    server.files["HM80_ice.txt"] = TABLES["HM80_ice.txt"] + b"0.0 \n"
    (result,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert result.action == fetching.FAILED
    assert f"the published file {len(TABLES['HM80_ice.txt'])}" in result.message
    assert listing(dest) == []


@pytest.mark.parametrize(("name", "fmt"), [("HM80_ice.txt", "hm80"), ("SESAME_iron_2140.txt", "swift")])
def test_a_file_that_matches_its_hash_but_does_not_parse_is_rejected(dest, name, fmt):
    broken = TABLES[name][:-40]  # drops the last numbers of the table
    with TableServer({name: broken}) as running:
        test_manifest = make_manifest({name: broken}, running.url)
        (result,) = fetching.fetch(None, directory=dest, manifest=test_manifest, **FAST)
    assert result.action == fetching.FAILED
    assert f"not a valid {fmt} table" in result.message
    assert listing(dest) == []


def test_a_table_with_the_wrong_version_date_is_rejected(dest):
    old = hm80_text("HM80_ice", version_date=20190101).encode()
    with TableServer({"HM80_ice.txt": old}) as running:
        test_manifest = make_manifest({"HM80_ice.txt": old}, running.url)
        (result,) = fetching.fetch(None, directory=dest, manifest=test_manifest, **FAST)
    assert result.action == fetching.FAILED
    assert "version_date 20190101; SWIFT requires 20230710" in result.message
    assert listing(dest) == []


def test_a_dropped_connection_leaves_no_partial_file_and_a_second_run_succeeds(server, manifest, dest):
    server.plan("HM80_ice.txt", "drop", "drop", "drop")
    (first,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert first.action == fetching.FAILED
    assert "dropped" in first.message
    assert "gave up after 3 attempts" in first.message
    assert server.requested("HM80_ice.txt") == 3
    assert listing(dest) == []
    (second,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert (second.action, second.state) == (fetching.FETCHED, fetching.VERIFIED)
    assert (dest / "HM80_ice.txt").read_bytes() == TABLES["HM80_ice.txt"]


def test_a_dropped_connection_is_retried(server, manifest, dest):
    server.plan("HM80_ice.txt", "drop")
    (result,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert result.action == fetching.FETCHED
    assert server.requested("HM80_ice.txt") == 2


def test_a_404_fails_that_file_with_a_hint_without_retrying_and_the_rest_go_on(server, manifest, dest):
    server.plan("SESAME_iron_2140.txt", "404")
    results = fetching.fetch(None, directory=dest, manifest=manifest, **FAST)
    by_file = {r.entry.file: r for r in results}
    failed = by_file["SESAME_iron_2140.txt"]
    assert failed.action == fetching.FAILED
    assert "HTTP 404" in failed.message
    assert "--mirror" in failed.message
    assert "--from" in failed.message
    assert server.requested("SESAME_iron_2140.txt") == 1
    assert by_file["HM80_ice.txt"].ok
    assert by_file["CMS19_H.txt"].ok
    assert listing(dest) == ["CMS19_H.txt", "HM80_ice.txt"]


def test_a_500_that_recovers_is_retried_with_backoff(server, manifest, dest, caplog):
    server.plan("HM80_ice.txt", "500")
    with caplog.at_level(logging.WARNING, logger="eostool"):
        (result,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert (result.action, result.state) == (fetching.FETCHED, fetching.VERIFIED)
    assert server.requested("HM80_ice.txt") == 2
    assert "HTTP 500" in caplog.text
    assert "attempt 2 of 3" in caplog.text


def test_a_timeout_is_retried(server, manifest, dest):
    server.plan("HM80_ice.txt", "stall")
    (result,) = fetching.fetch(
        ["HM80_ice"], directory=dest, manifest=manifest, retries=1, backoff=0.001, timeout=0.1
    )
    assert (result.action, result.state) == (fetching.FETCHED, fetching.VERIFIED)
    assert server.requested("HM80_ice.txt") == 2


def test_a_500_that_persists_fails_after_the_retries(server, manifest, dest):
    server.plan("HM80_ice.txt", "500", "500", "500", "500")
    (result,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, retries=1, backoff=0.001)
    assert result.action == fetching.FAILED
    assert "HTTP 500" in result.message
    assert server.requested("HM80_ice.txt") == 2
    assert listing(dest) == []


def test_a_server_that_is_down_fails_every_file_with_a_hint(dest):
    test_manifest = make_manifest(TABLES, dead_url())
    results = fetching.fetch(None, directory=dest, manifest=test_manifest, **FAST)
    assert [r.action for r in results] == [fetching.FAILED] * 3
    assert all("cannot connect to 127.0.0.1" in r.message for r in results)
    assert all("--mirror URL" in r.message and "--from PATH" in r.message for r in results)
    assert listing(dest) == []


def test_a_second_run_downloads_nothing(server, manifest, dest):
    fetching.fetch(None, directory=dest, manifest=manifest, **FAST)
    before = len(server.requests)
    results = fetching.fetch(None, directory=dest, manifest=manifest, **FAST)
    assert [(r.action, r.state) for r in results] == [(fetching.PRESENT, fetching.VERIFIED)] * 3
    assert len(server.requests) == before


def test_force_fetches_anew(server, manifest, dest):
    fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    (again,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, force=True, **FAST)
    assert (again.action, again.state) == (fetching.FETCHED, fetching.VERIFIED)
    assert server.requested("HM80_ice.txt") == 2
    assert listing(dest) == ["HM80_ice.txt"]


def test_a_failed_forced_fetch_never_touches_the_good_file(server, manifest, dest):
    fetching.fetch(["SESAME_iron"], directory=dest, manifest=manifest, **FAST)
    good = dest / "SESAME_iron_2140.txt"
    stamp = good.stat().st_mtime_ns
    server.files["SESAME_iron_2140.txt"] = corrupted(TABLES["SESAME_iron_2140.txt"])
    (bad,) = fetching.fetch(["SESAME_iron"], directory=dest, manifest=manifest, force=True, **FAST)
    assert bad.action == fetching.FAILED
    assert bad.state == fetching.VERIFIED  # what is in place afterwards
    server.plan("SESAME_iron_2140.txt", "drop", "drop", "drop")
    (dropped,) = fetching.fetch(["SESAME_iron"], directory=dest, manifest=manifest, force=True, **FAST)
    assert dropped.action == fetching.FAILED
    assert good.read_bytes() == TABLES["SESAME_iron_2140.txt"]
    assert good.stat().st_mtime_ns == stamp
    assert listing(dest) == ["SESAME_iron_2140.txt"]


def test_a_modified_file_is_kept_unless_forced(server, manifest, dest):
    dest.mkdir()
    mine = dest / "HM80_ice.txt"
    mine.write_text("my own table\n")
    (kept,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert (kept.action, kept.state) == (fetching.FAILED, fetching.MODIFIED)
    assert "--force" in kept.message
    assert mine.read_text() == "my own table\n"
    assert server.requested("HM80_ice.txt") == 0
    (replaced,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, force=True, **FAST)
    assert replaced.state == fetching.VERIFIED
    assert mine.read_bytes() == TABLES["HM80_ice.txt"]


def test_a_known_variant_is_accepted_and_reported(server, manifest, dest):
    server.files["CMS19_H.txt"] = VARIANTS["CMS19_H.txt"]
    (result,) = fetching.fetch(["CMS19_H"], directory=dest, manifest=manifest, **FAST)
    assert (result.action, result.state) == (fetching.FETCHED, fetching.VARIANT)
    (again,) = fetching.fetch([305], directory=dest, manifest=manifest, **FAST)
    assert (again.action, again.state) == (fetching.PRESENT, fetching.VARIANT)


def test_an_interrupted_fetch_leaves_nothing(server, manifest, dest, monkeypatch):
    def interrupt(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(fetching, "_check_content", interrupt)
    with pytest.raises(KeyboardInterrupt):
        fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert server.requested("HM80_ice.txt") == 1
    assert listing(dest) == []


def test_the_mirror_environment_variable_replaces_the_manifest_url(server, dest, monkeypatch):
    monkeypatch.setenv(fetching.ENV_MIRROR, server.url)
    test_manifest = make_manifest(TABLES, dead_url())
    (result,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=test_manifest, **FAST)
    assert result.action == fetching.FETCHED
    assert server.requested("HM80_ice.txt") == 1


def test_the_default_data_directory_is_eostool_data_dir(server, manifest, tmp_path):
    (result,) = fetching.fetch(["HM80_ice"], manifest=manifest, **FAST)
    assert result.path == tmp_path / "default-data-dir" / "HM80_ice.txt"
    assert result.path.read_bytes() == TABLES["HM80_ice.txt"]


# ------------------------------------------------------------------------------------------------
# Local sources: file:// mirrors, directories, zips, wheels


def _offline_manifest():
    return make_manifest(TABLES, dead_url(), VARIANTS)


def test_a_file_url_mirror(tmp_path, dest):
    mirror = tmp_path / "mirror"
    mirror.mkdir()
    for name, data in TABLES.items():
        (mirror / name).write_bytes(data)
    results = fetching.fetch(
        None, directory=dest, manifest=_offline_manifest(), mirror=mirror.as_uri(), **FAST
    )
    assert [(r.action, r.state) for r in results] == [(fetching.FETCHED, fetching.VERIFIED)] * 3
    assert listing(dest) == sorted(TABLES)


def test_import_from_a_directory_searches_subdirectories_and_unzips_gz(tmp_path, dest):
    source = tmp_path / "downloads"
    (source / "eos" / "deeper").mkdir(parents=True)
    (source / "eos" / "HM80_ice.txt").write_bytes(TABLES["HM80_ice.txt"])
    (source / "eos" / "deeper" / "SESAME_iron_2140.txt.gz").write_bytes(
        gzip.compress(TABLES["SESAME_iron_2140.txt"])
    )
    (source / "CMS19_H.txt").write_bytes(VARIANTS["CMS19_H.txt"])
    results = fetching.fetch(None, directory=dest, manifest=_offline_manifest(), from_path=source, **FAST)
    states = {r.entry.file: (r.action, r.state) for r in results}
    assert states == {
        "HM80_ice.txt": (fetching.IMPORTED, fetching.VERIFIED),
        "SESAME_iron_2140.txt": (fetching.IMPORTED, fetching.VERIFIED),
        "CMS19_H.txt": (fetching.IMPORTED, fetching.VARIANT),
    }
    assert (dest / "SESAME_iron_2140.txt").read_bytes() == TABLES["SESAME_iron_2140.txt"]
    assert listing(dest) == sorted(TABLES)


def test_import_from_a_zip_archive(tmp_path, dest):
    archive = tmp_path / "tables.zip"
    with zipfile.ZipFile(archive, "w") as out:
        for name, data in TABLES.items():
            out.writestr(f"EoSTables/{name}", data)
    results = fetching.fetch(
        ["HM80_ice", "SESAME_iron"], directory=dest, manifest=_offline_manifest(), from_path=archive, **FAST
    )
    assert [(r.action, r.state) for r in results] == [(fetching.IMPORTED, fetching.VERIFIED)] * 2
    assert results[0].source == f"{archive}:EoSTables/HM80_ice.txt"
    assert listing(dest) == ["HM80_ice.txt", "SESAME_iron_2140.txt"]


def test_import_from_a_wheel_takes_the_shallowest_copy(tmp_path, dest):
    wheel = tmp_path / "woma-1.0-py3-none-any.whl"
    with zipfile.ZipFile(wheel, "w") as out:
        out.writestr("woma/__init__.py", "")
        out.writestr("woma-1.0.dist-info/METADATA", "Name: woma\n")
        out.writestr("woma/tests/old/data/HM80_ice.txt", b"an old copy\n")
        for name, data in TABLES.items():
            out.writestr(f"woma/data/{name}", data)
    results = fetching.fetch(None, directory=dest, manifest=_offline_manifest(), from_path=wheel, **FAST)
    assert all(r.action == fetching.IMPORTED for r in results)
    assert (dest / "HM80_ice.txt").read_bytes() == TABLES["HM80_ice.txt"]


def test_import_of_a_file_the_source_lacks_fails_that_file_only(tmp_path, dest):
    source = tmp_path / "some"
    source.mkdir()
    (source / "HM80_ice.txt").write_bytes(TABLES["HM80_ice.txt"])
    results = fetching.fetch(
        ["HM80_ice", "SESAME_iron"], directory=dest, manifest=_offline_manifest(), from_path=source, **FAST
    )
    assert [r.action for r in results] == [fetching.IMPORTED, fetching.FAILED]
    assert "no SESAME_iron_2140.txt (or SESAME_iron_2140.txt.gz) in" in results[1].message
    assert listing(dest) == ["HM80_ice.txt"]


def test_a_corrupt_import_is_rejected(tmp_path, dest):
    source = tmp_path / "some"
    source.mkdir()
    (source / "HM80_ice.txt").write_bytes(corrupted(TABLES["HM80_ice.txt"]))
    (result,) = fetching.fetch(
        ["HM80_ice"], directory=dest, manifest=_offline_manifest(), from_path=source, **FAST
    )
    assert result.action == fetching.FAILED
    assert "SHA-256" in result.message
    assert listing(dest) == []


def test_mirror_and_from_together_and_odd_mirrors_are_errors(tmp_path):
    with pytest.raises(FetchError, match="not both"):
        fetching.fetch(
            ["HM80_ice"], manifest=_offline_manifest(), mirror="http://127.0.0.1/", from_path=tmp_path
        )
    with pytest.raises(FetchError, match="expected an http"):
        fetching.fetch(["HM80_ice"], manifest=_offline_manifest(), mirror="ftp://127.0.0.1/")


# ------------------------------------------------------------------------------------------------
# States and SWIFT parameter lines


def test_list_reports_missing_verified_known_variant_and_modified(dest):
    dest.mkdir()
    (dest / "HM80_ice.txt").write_bytes(TABLES["HM80_ice.txt"])
    (dest / "CMS19_H.txt").write_bytes(VARIANTS["CMS19_H.txt"])
    (dest / "SESAME_iron_2140.txt.gz").write_bytes(gzip.compress(b"not it\n"))
    statuses = fetching.list_tables(directory=dest, manifest=_offline_manifest())
    assert {s.entry.file: s.state for s in statuses} == {
        "HM80_ice.txt": fetching.VERIFIED,
        "SESAME_iron_2140.txt": fetching.MODIFIED,
        "CMS19_H.txt": fetching.VARIANT,
    }
    (dest / "HM80_ice.txt").unlink()
    (status,) = fetching.list_tables(["HM80_ice"], directory=dest, manifest=_offline_manifest())
    assert (status.state, status.path) == (fetching.MISSING, dest / "HM80_ice.txt")


def test_swift_params_lines_name_swift_parameters_and_absolute_paths(tmp_path, caplog):
    dest = tmp_path / "data"
    dest.mkdir()
    (dest / "ANEOS_iron_S20.txt").write_text("x")
    with caplog.at_level(logging.WARNING, logger="eostool"):
        lines = fetching.swift_params_lines(
            ["ANEOS_iron", 201, "Til_granite", "idg_def", "Til_custom_3", "custom_2", "ANEOS_iron"],
            directory=dest,
        )
    assert lines == [
        "planetary_use_ANEOS_iron: 1",
        f"planetary_ANEOS_iron_table_file: {dest / 'ANEOS_iron_S20.txt'}",
        "planetary_use_HM80_ice: 1",
        f"planetary_HM80_ice_table_file: {dest / 'HM80_ice.txt'}",
        "planetary_use_Til_granite: 1",
        "planetary_use_idg_def: 1",
        "planetary_use_Til_custom_3: 1",
        "planetary_Til_custom_3_param_file: FILE  # the file you provide",
        "planetary_use_custom_2: 1",
        "planetary_custom_2_table_file: FILE  # the file you provide",
    ]
    assert "HM80_ice.txt is not in" in caplog.text
    assert "ANEOS_iron_S20.txt is not" not in caplog.text


def test_file_digest_hashes_the_unzipped_content(tmp_path):
    data = TABLES["HM80_ice.txt"]
    path = tmp_path / "t.txt.gz"
    path.write_bytes(gzip.compress(data))
    assert fetching.file_digest(path) == (len(data), sha256(data))


# ------------------------------------------------------------------------------------------------
# Interruptions, leftovers of killed runs, and messages that name the table, not its temporary file


def _interrupted_download(exc: BaseException, data: bytes):
    """Stands in for the HTTP source's retrieve: writes half the file, then is interrupted."""

    def retrieve(self, entry, out, progress):
        out.write_bytes(data[: len(data) // 2])
        raise exc

    return retrieve


@pytest.mark.parametrize("exc", [KeyboardInterrupt(), SystemExit(143)], ids=["ctrl-c", "sigterm"])
def test_an_interruption_mid_file_leaves_no_partial_file(manifest, dest, monkeypatch, exc):
    monkeypatch.setattr(HttpSource, "retrieve", _interrupted_download(exc, TABLES["HM80_ice.txt"]))
    with pytest.raises(type(exc)):
        fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert listing(dest) == []


def test_an_interrupted_forced_fetch_keeps_the_good_file(server, manifest, dest, monkeypatch):
    fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    fake = _interrupted_download(SystemExit(143), corrupted(TABLES["HM80_ice.txt"]))
    monkeypatch.setattr(HttpSource, "retrieve", fake)
    with pytest.raises(SystemExit):
        fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, force=True, **FAST)
    assert listing(dest) == ["HM80_ice.txt"]
    assert (dest / "HM80_ice.txt").read_bytes() == TABLES["HM80_ice.txt"]


def test_an_interruption_while_waiting_to_retry_leaves_no_partial_file(server, manifest, dest, monkeypatch):
    def interrupted_sleep(seconds):
        assert listing(dest) != []  # the dropped transfer's half file is still there
        raise SystemExit(143)

    monkeypatch.setattr(fetching, "time", type("FakeTime", (), {"sleep": staticmethod(interrupted_sleep)}))
    server.plan("HM80_ice.txt", "drop")
    with pytest.raises(SystemExit):
        fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert server.requested("HM80_ice.txt") == 1
    assert listing(dest) == []


def test_leftovers_of_a_killed_fetch_are_removed_when_their_table_is_fetched(server, manifest, dest, caplog):
    dest.mkdir()
    stale = [dest / ".HM80_ice.txt.k1ll3d_x.part", dest / ".HM80_ice.txt.q7x7cisa.part"]
    for path in stale:
        path.write_bytes(TABLES["HM80_ice.txt"][:100])
    others = [
        dest / ".SESAME_iron_2140.txt.q7x7cisa.part",  # a table this run does not fetch
        dest / ".HM80_ice.txt.gz.q7x7cisa.part",  # another output's temporary file
        dest / "HM80_ice.txt.q7x7cisa.part",  # not a hidden temporary name
    ]
    for path in others:
        path.write_bytes(b"x")
    assert fetching.stale_parts(manifest.entry("HM80_ice.txt"), dest) == stale
    with caplog.at_level(logging.INFO, logger="eostool"):
        (result,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert (result.action, result.state) == (fetching.FETCHED, fetching.VERIFIED)
    assert listing(dest) == sorted(p.name for p in [*others, dest / "HM80_ice.txt"])
    infos = [r.getMessage() for r in caplog.records if r.levelno == logging.INFO]
    assert infos == [f"removed {p}, a partial HM80_ice.txt left by an interrupted fetch" for p in stale]


def test_leftovers_are_removed_even_when_the_table_is_already_present(server, manifest, dest):
    fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    (dest / ".HM80_ice.txt.abcd1234.part").write_bytes(b"half")
    (again,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert again.action == fetching.PRESENT
    assert listing(dest) == ["HM80_ice.txt"]


def test_downloaded_gzip_bytes_are_hashed_as_they_are_and_named_by_table_and_url(dest):
    data = TABLES["HM80_ice.txt"]
    gzip_magic = b"\x1f\x8b" + data[2:]  # same size, not the published bytes, and not a valid gzip
    with TableServer({"HM80_ice.txt": gzip_magic}) as running:
        test_manifest = make_manifest({"HM80_ice.txt": data}, running.url)
        (result,) = fetching.fetch(None, directory=dest, manifest=test_manifest, **FAST)
    assert result.action == fetching.FAILED
    assert result.message.startswith(
        f"HM80_ice.txt from {running.url}HM80_ice.txt has SHA-256 {sha256(gzip_magic)}"
    )
    assert ".part" not in result.message
    assert listing(dest) == []


def test_a_reader_error_naming_the_temporary_file_names_the_table_instead(
    server, manifest, dest, monkeypatch
):
    from eostool.errors import EosToolError
    from eostool.formats import registry

    def failing_read(path, format=None):
        msg = f"{path}: cannot make sense of {Path(path).name}"
        raise EosToolError(msg)

    monkeypatch.setattr(registry, "read_table", failing_read)
    (result,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
    assert result.action == fetching.FAILED
    assert ".part" not in result.message
    assert f"{dest / 'HM80_ice.txt'}: cannot make sense of HM80_ice.txt" in result.message
    assert result.message.startswith(f"HM80_ice.txt from {server.url}HM80_ice.txt is not a valid hm80 table")


def test_a_truncated_gzip_source_is_named_in_the_message(tmp_path, dest):
    source = tmp_path / "downloads"
    source.mkdir()
    (source / "HM80_ice.txt.gz").write_bytes(gzip.compress(TABLES["HM80_ice.txt"])[:-20])
    (result,) = fetching.fetch(
        ["HM80_ice"], directory=dest, manifest=_offline_manifest(), from_path=source, **FAST
    )
    assert result.action == fetching.FAILED
    assert result.message.startswith(f"HM80_ice.txt: cannot read {source / 'HM80_ice.txt.gz'}: ")
    assert ".part" not in result.message
    assert listing(dest) == []


def test_from_a_file_that_is_not_a_zip_is_one_error(tmp_path, dest):
    not_zip = tmp_path / "notzip.zip"
    not_zip.write_text("hello\n")
    with pytest.raises(FetchError, match=r"notzip\.zip is not a zip archive \(or wheel\), nor a directory$"):
        fetching.fetch(None, directory=dest, manifest=_offline_manifest(), from_path=not_zip)
    broken = tmp_path / "broken.whl"
    with zipfile.ZipFile(broken, "w") as out:
        out.writestr("woma/data/HM80_ice.txt", TABLES["HM80_ice.txt"])
    broken.write_bytes(b"junk" + broken.read_bytes()[4:])  # damages the first member's header
    results = fetching.fetch(None, directory=dest, manifest=_offline_manifest(), from_path=broken)
    assert results[0].action == fetching.FAILED
    assert f"cannot read {broken}:woma/data/HM80_ice.txt" in results[0].message
    assert listing(dest) == []


def test_from_one_table_file_imports_it(tmp_path, dest):
    single = tmp_path / "HM80_ice.txt.gz"
    single.write_bytes(gzip.compress(TABLES["HM80_ice.txt"]))
    (result,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=_offline_manifest(), from_path=single)
    assert (result.action, result.state, result.source) == (fetching.IMPORTED, fetching.VERIFIED, str(single))
    assert (dest / "HM80_ice.txt").read_bytes() == TABLES["HM80_ice.txt"]


def test_swift_params_lines_look_up_every_name_before_saying_anything(tmp_path, caplog):
    with caplog.at_level(logging.WARNING, logger="eostool"), pytest.raises(MaterialError, match="'foo'"):
        fetching.swift_params_lines(["ANEOS_iron", "foo"], directory=tmp_path)
    assert caplog.records == []
