"""Fetching against hostile sources and neighbours: live temporary files of another fetch, unreadable
tables in the data directory, manifest file names, credentials in URLs (loopback servers only)."""

from __future__ import annotations

import gzip
import json
import os
import signal
import subprocess
import sys
import time
import zlib

import pytest
from fetch_helpers import TableServer, hm80_text, listing, make_manifest, sesame_text

from eostool.errors import FetchError
from eostool.fetch import download as fetching
from eostool.fetch.manifest import manifest_from_dict
from eostool.fetch.sources import redact

TABLES = {
    "HM80_ice.txt": hm80_text("HM80_ice").encode(),
    "SESAME_iron_2140.txt": sesame_text("SESAME").encode(),
}
FAST = {"retries": 0, "backoff": 0.001, "timeout": 5.0}


@pytest.fixture(autouse=True)
def _loopback(monkeypatch):
    monkeypatch.delenv(fetching.ENV_MIRROR, raising=False)
    for key in ("NO_PROXY", "no_proxy"):
        monkeypatch.setenv(key, "127.0.0.1,localhost")


def test_a_second_fetch_leaves_the_live_temporary_file_of_the_first_alone(tmp_path):
    dest = tmp_path / "data"
    with TableServer(TABLES) as server:
        manifest = tmp_path / "manifest.json"
        manifest.write_text(json.dumps(make_manifest(TABLES, server.url)))
        server.plan("HM80_ice.txt", "hang")
        env = {**os.environ, "NO_PROXY": "127.0.0.1", "no_proxy": "127.0.0.1"}
        command = [sys.executable, "-m", "eostool", "fetch", "HM80_ice", "--dir", str(dest)]
        first = subprocess.Popen([*command, "--manifest", str(manifest)], env=env, stderr=subprocess.PIPE)
        try:
            deadline = time.monotonic() + 30
            while not (
                dest.is_dir() and list(dest.glob(".HM80_ice.txt.*.part")) and server.requested("HM80_ice.txt")
            ):
                assert time.monotonic() < deadline, "the first fetch never started its download"
                time.sleep(0.02)
            (live,) = dest.glob(".HM80_ice.txt.*.part")
            assert fetching.stale_parts(fetching.load_manifest(manifest).entry("HM80_ice.txt"), dest) == []
            (second,) = fetching.fetch(["HM80_ice"], directory=dest, manifest=manifest, **FAST)
            assert second.action == fetching.FETCHED, second.message
            assert live.exists()  # still the first fetch's, mid-download
        finally:
            first.send_signal(signal.SIGTERM)
            first.communicate(timeout=30)
    assert listing(dest) == ["HM80_ice.txt"]  # the first cleaned up after itself when it was stopped
    assert (dest / "HM80_ice.txt").read_bytes() == TABLES["HM80_ice.txt"]


def test_list_goes_on_past_an_unreadable_table(tmp_path):
    dest = tmp_path / "data"
    dest.mkdir()
    (dest / "HM80_ice.txt.gz").write_bytes(gzip.compress(TABLES["HM80_ice.txt"])[:-12])
    (dest / "SESAME_iron_2140.txt").write_bytes(TABLES["SESAME_iron_2140.txt"])
    manifest = make_manifest(TABLES, "http://127.0.0.1:9/")
    states = {s.entry.file: s for s in fetching.list_tables(directory=dest, manifest=manifest)}
    assert states["HM80_ice.txt"].state == fetching.UNREADABLE
    assert "HM80_ice.txt.gz" in states["HM80_ice.txt"].message
    assert states["SESAME_iron_2140.txt"].state == fetching.VERIFIED


@pytest.mark.parametrize(
    "name", ["../escaped.txt", "/etc/passwd", ".hidden", "a/b.txt", "a\\b.txt", "", "..", "x\n.txt", " x.txt"]
)
def test_manifest_file_names_must_be_plain_base_names(name):
    data = make_manifest(TABLES, "http://127.0.0.1:9/")
    data["tables"][0]["file"] = name
    data["tables"][0]["format"] = "hm80"
    with pytest.raises(FetchError, match="is not a plain file name"):
        manifest_from_dict(data, source="m.json")


@pytest.mark.parametrize(
    ("url", "shown"),
    [
        ("http://user:secret@host:8080/x", "http://***@host:8080/x"),
        ("https://token@host/", "https://***@host/"),
        ("http://host/a@b", "http://host/a@b"),
        ("file:///tmp/x", "file:///tmp/x"),
    ],
)
def test_credentials_are_redacted(url, shown):
    assert redact(url) == shown


def test_a_download_that_drips_is_stopped_at_its_deadline(tmp_path):
    from hostile_helpers import HostileServer

    manifest = make_manifest(TABLES, "http://127.0.0.1:9/")
    with HostileServer(TABLES) as server:
        (result,) = fetching.fetch(
            ["HM80_ice"],
            directory=tmp_path,
            manifest=manifest,
            mirror=server.url + "slow/",
            deadline=0.6,
            **FAST,
        )
    assert result.action == fetching.FAILED
    assert "within 0.6 s" in result.message  # not the 217 s that one byte every 0.25 s would take
    assert listing(tmp_path) == []


# --- Content-Encoding, decoded by eostool itself ---------------------------------------------------
@pytest.mark.parametrize(
    ("encoding", "encode"),
    [
        ("gzip", lambda data: gzip.compress(data[:500]) + gzip.compress(data[500:])),  # two members
        ("deflate", zlib.compress),
        ("deflate", lambda data: zlib.compress(data)[2:-4]),  # raw deflate, as some servers send it
        ("identity", lambda data: data),
    ],
)
def test_a_body_decodes_the_same_fed_a_byte_at_a_time(encoding, encode):
    from eostool.fetch.sources import _BodyDecoder

    data = bytes(range(256)) * 8
    body = encode(data)
    decoder = _BodyDecoder(encoding, "127.0.0.1")
    out = b"".join(decoder(body[i : i + 1], len(data) + 1) for i in range(len(body)))
    decoder.finish("t.txt")
    assert out == data


def test_a_body_is_never_decoded_past_the_room_asked_for():
    from eostool.fetch.sources import _BodyDecoder

    decoder = _BodyDecoder("gzip", "127.0.0.1")
    assert len(decoder(gzip.compress(b"x" * 1_000_000), 1001)) == 1001


def test_a_body_cut_off_inside_its_gzip_stream_is_a_transfer_error():
    from eostool.fetch.sources import TransferError, _BodyDecoder

    decoder = _BodyDecoder("gzip", "127.0.0.1")
    decoder(gzip.compress(b"abc" * 100)[:-6], 1000)
    with pytest.raises(TransferError, match="cut off"):
        decoder.finish("t.txt")


def test_an_encoding_eostool_does_not_decode_is_refused():
    from eostool.fetch.sources import TransferError, _BodyDecoder

    with pytest.raises(TransferError, match="'br'"):
        _BodyDecoder("br", "127.0.0.1")
