"""Tests of ``eostool fetch`` through click's CliRunner, against a loopback HTTP server; outputs are
read back through the library."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import zipfile

import pytest
from click.testing import CliRunner
from fetch_helpers import TableServer, dead_url, hm80_text, listing, make_manifest, sesame_text

from eostool.cli.main import cli
from eostool.fetch import download as fetching

TABLES = {
    "HM80_ice.txt": hm80_text("HM80_ice").encode(),
    "SESAME_iron_2140.txt": sesame_text("SESAME iron").encode(),
}
VARIANTS = {"SESAME_iron_2140.txt": sesame_text("SESAME iron", scale=2.0).encode()}
FAST = ["--retries", "1", "--backoff", "0.001", "--timeout", "5"]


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
def manifest_file(server, tmp_path):
    path = tmp_path / "manifest.json"
    path.write_text(json.dumps(make_manifest(TABLES, server.url, VARIANTS)))
    return path


@pytest.fixture
def dest(tmp_path):
    return tmp_path / "data"


def run(*args: str):
    return CliRunner().invoke(cli, ["fetch", *args])


def states(dest, manifest_file):
    statuses = fetching.list_tables(directory=dest, manifest=manifest_file)
    return {s.entry.file: s.state for s in statuses}


def test_fetch_named_tables_into_dir(server, manifest_file, dest):
    result = run("HM80_ice", "300", "--dir", str(dest), "--manifest", str(manifest_file), *FAST)
    assert result.exit_code == 0, result.output
    assert states(dest, manifest_file) == {"HM80_ice.txt": "verified", "SESAME_iron_2140.txt": "verified"}
    assert "HM80_ice.txt: fetched from http://127.0.0.1" in result.stderr
    assert "eostool fetch: 2 fetched; tables in" in result.stderr
    assert "%|" not in result.stderr  # no progress bar when stderr is not a terminal
    assert result.stdout == ""


def test_second_run_says_already_present_and_downloads_nothing(server, manifest_file, dest):
    assert run("--all", "--dir", str(dest), "--manifest", str(manifest_file)).exit_code == 0
    count = len(server.requests)
    result = run("--all", "--dir", str(dest), "--manifest", str(manifest_file))
    assert result.exit_code == 0
    assert "HM80_ice.txt: already present, verified" in result.stderr
    assert len(server.requests) == count


def test_force_refetches(server, manifest_file, dest):
    run("HM80_ice", "--dir", str(dest), "--manifest", str(manifest_file))
    result = run("HM80_ice", "--force", "--dir", str(dest), "--manifest", str(manifest_file))
    assert result.exit_code == 0
    assert server.requested("HM80_ice.txt") == 2


def test_a_404_exits_1_with_a_hint_and_fetches_the_rest(server, manifest_file, dest):
    server.plan("HM80_ice.txt", "404")
    result = run("--all", "--dir", str(dest), "--manifest", str(manifest_file), *FAST)
    assert result.exit_code == 1
    assert "eostool: error: HM80_ice.txt: HTTP 404" in result.stderr
    assert "--mirror URL" in result.stderr
    assert "1 failed (HM80_ice.txt)" in result.stderr
    assert listing(dest) == ["SESAME_iron_2140.txt"]


def test_a_dead_server_exits_1_and_leaves_nothing(tmp_path, dest):
    manifest = tmp_path / "dead.json"
    manifest.write_text(json.dumps(make_manifest(TABLES, dead_url())))
    result = run("--all", "--dir", str(dest), "--manifest", str(manifest), *FAST)
    assert result.exit_code == 1
    assert result.stderr.count("cannot connect to 127.0.0.1") == 2
    assert listing(dest) == []


def test_mirror_option_and_quiet(server, tmp_path, dest):
    manifest = tmp_path / "dead.json"
    manifest.write_text(json.dumps(make_manifest(TABLES, dead_url())))
    result = run("-q", "--all", "--mirror", server.url, "--dir", str(dest), "--manifest", str(manifest))
    assert result.exit_code == 0, result.output
    assert (result.stdout, result.stderr) == ("", "")
    assert states(dest, manifest) == dict.fromkeys(TABLES, "verified")


def test_from_a_wheel(tmp_path, dest, manifest_file):
    wheel = tmp_path / "woma-1.0-py3-none-any.whl"
    with zipfile.ZipFile(wheel, "w") as out:
        for name, data in TABLES.items():
            out.writestr(f"woma/data/{name}", data)
    manifest = tmp_path / "offline.json"
    manifest.write_text(json.dumps(make_manifest(TABLES, dead_url())))
    result = run("--all", "--from", str(wheel), "--dir", str(dest), "--manifest", str(manifest))
    assert result.exit_code == 0, result.output
    assert "eostool fetch: 2 imported;" in result.stderr
    assert states(dest, manifest) == dict.fromkeys(TABLES, "verified")


def test_from_wins_over_the_mirror_environment_variable(tmp_path, dest, monkeypatch):
    monkeypatch.setenv(fetching.ENV_MIRROR, dead_url())
    source = tmp_path / "tables"
    source.mkdir()
    (source / "HM80_ice.txt").write_bytes(TABLES["HM80_ice.txt"])
    manifest = tmp_path / "offline.json"
    manifest.write_text(json.dumps(make_manifest(TABLES, dead_url())))
    result = run("HM80_ice", "--from", str(source), "--dir", str(dest), "--manifest", str(manifest))
    assert result.exit_code == 0, result.output
    assert states(dest, manifest)["HM80_ice.txt"] == "verified"


def test_list_shows_name_id_size_and_state(manifest_file, dest):
    dest.mkdir()
    (dest / "HM80_ice.txt").write_bytes(TABLES["HM80_ice.txt"])
    result = run("--list", "--dir", str(dest), "--manifest", str(manifest_file))
    assert result.exit_code == 0
    rows = {line.split()[0]: line.split() for line in result.stdout.splitlines()[2:]}
    assert rows["HM80_ice"][1:3] == ["201", "HM80_ice.txt"]
    assert rows["HM80_ice"][-1] == "verified"
    assert rows["SESAME_iron"][1] == "300"
    assert rows["SESAME_iron"][-1] == "missing"
    assert result.stdout.splitlines()[0] == f"# tables in {dest}"


def test_list_as_json_reports_variants_and_modified(manifest_file, dest):
    dest.mkdir()
    (dest / "HM80_ice.txt").write_text("edited\n")
    (dest / "SESAME_iron_2140.txt").write_bytes(VARIANTS["SESAME_iron_2140.txt"])
    result = run("--list", "--format", "json", "--dir", str(dest), "--manifest", str(manifest_file))
    assert result.exit_code == 0
    report = json.loads(result.stdout)
    assert {t["file"]: t["state"] for t in report["tables"]} == {
        "HM80_ice.txt": "modified",
        "SESAME_iron_2140.txt": "known variant",
    }
    assert report["tables"][0]["ids"] == [201]
    assert report["tables"][0]["size"] == len(TABLES["HM80_ice.txt"])


def test_verify_exits_1_when_a_table_is_modified(manifest_file, dest):
    dest.mkdir()
    (dest / "HM80_ice.txt").write_bytes(TABLES["HM80_ice.txt"])
    good = run("--verify", "--dir", str(dest), "--manifest", str(manifest_file))
    assert good.exit_code == 0
    assert "verified" in good.stdout
    assert "SESAME_iron" not in good.stdout  # only what is there is re-hashed
    (dest / "HM80_ice.txt").write_bytes(TABLES["HM80_ice.txt"].replace(b"1.0", b"1.1", 1))
    bad = run("--verify", "--dir", str(dest), "--manifest", str(manifest_file))
    assert bad.exit_code == 1
    assert "modified (not the published file): HM80_ice.txt" in bad.stderr
    named = run("--verify", "SESAME_iron", "--dir", str(dest), "--manifest", str(manifest_file))
    assert named.exit_code == 1
    assert "missing: SESAME_iron_2140.txt" in named.stderr


def test_swift_params_prints_an_eos_section(dest):
    dest.mkdir()
    (dest / "ANEOS_iron_S20.txt").write_text("x")
    result = run("--swift-params", "ANEOS_iron", "Til_iron", "--dir", str(dest))
    assert result.exit_code == 0
    assert result.stdout.splitlines() == [
        "EoS:",
        "    planetary_use_ANEOS_iron: 1",
        f"    planetary_ANEOS_iron_table_file: {dest / 'ANEOS_iron_S20.txt'}",
        "    planetary_use_Til_iron: 1",
    ]


def test_data_dir_comes_from_the_environment(server, manifest_file, tmp_path):
    result = run("HM80_ice", "--manifest", str(manifest_file))
    assert result.exit_code == 0
    assert (tmp_path / "default-data-dir" / "HM80_ice.txt").read_bytes() == TABLES["HM80_ice.txt"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([], "name the tables to fetch"),
        (["HM80_ice", "--all"], "give NAMEs or --all, not both"),
        (["--list", "--verify"], "--list and --verify cannot be combined"),
        (["--swift-params"], "--swift-params needs material NAMEs"),
        (
            ["HM80_ice", "--mirror", "http://127.0.0.1/", "--from", "."],
            "--mirror and --from cannot be combined",
        ),
        (["HM80_ice", "--timeout", "nan"], "'nan' is not a finite number"),
        (["HM80_ice", "--timeout", "inf"], "'inf' is not a finite number"),
        (["HM80_ice", "--timeout", "0"], "'0' is not > 0"),
        (["HM80_ice", "--backoff", "inf"], "'inf' is not a finite number"),
        (["HM80_ice", "--deadline", "-1"], "'-1' is not > 0"),
        (["HM80_ice", "--mirror", "http://[::1"], "is not a valid URL"),
        (["HM80_ice", "--mirror", "http://127.0.0.1:99999999/"], "is not a valid URL"),
        (["HM80_ice", "--mirror", "ftp://example.org/"], "expected an http://, https:// or file:// URL"),
    ],
    ids=[
        "nothing",
        "names-and-all",
        "two-modes",
        "params-without-names",
        "mirror-and-from",
        "timeout-nan",
        "timeout-inf",
        "timeout-zero",
        "backoff-inf",
        "deadline-negative",
        "mirror-bad-ipv6",
        "mirror-bad-port",
        "mirror-ftp",
    ],
)
def test_misuse_exits_2_and_says_why(args, message):
    result = run(*args)
    assert result.exit_code == 2
    assert message in result.stderr
    assert "Traceback" not in result.stderr


def test_an_unknown_material_is_a_one_line_error():
    result = run("ANEOS_irn")
    assert result.exit_code == 1
    (line,) = result.stderr.splitlines()
    assert line.startswith("eostool: error: unknown material 'ANEOS_irn'; did you mean ANEOS_iron")


def test_help_has_examples():
    result = CliRunner().invoke(cli, ["fetch", "--help"])
    assert result.exit_code == 0
    assert "$ eostool fetch ANEOS_iron" in result.output
    assert "$ eostool fetch --swift-params" in result.output


def test_swift_params_with_an_unknown_name_prints_nothing_to_stdout(dest):
    result = run("--swift-params", "ANEOS_iron", "foo", "--dir", str(dest))
    assert result.exit_code == 1
    assert result.stdout == ""
    (line,) = result.stderr.splitlines()  # no warning about ANEOS_iron before the error either
    assert line.startswith("eostool: error: unknown material 'foo'")


def test_from_a_file_that_is_not_a_zip_is_one_clear_error(tmp_path, dest, manifest_file):
    not_zip = tmp_path / "notzip.zip"
    not_zip.write_text("hello\n")
    result = run("--all", "--from", str(not_zip), "--dir", str(dest), "--manifest", str(manifest_file))
    assert result.exit_code == 1
    assert result.stderr.splitlines() == [
        f"eostool: error: {not_zip} is not a zip archive (or wheel), nor a directory"
    ]
    assert listing(dest) == []


def test_dir_option_shows_its_environment_variable_in_help():
    result = CliRunner().invoke(cli, ["fetch", "--help"])
    assert result.exit_code == 0
    text = " ".join(result.output.split())
    option_help = text[text.index("--dir, --data-dir DIR") : text.index("--mirror URL")]
    assert "[env var: EOSTOOL_DATA_DIR]" in option_help


@pytest.mark.parametrize("args", [["-q", "fetch"], ["fetch", "-q"]], ids=["eostool-q", "fetch-q"])
def test_quiet_either_way_silences_summary_and_retry_warnings(server, manifest_file, dest, args):
    server.plan("HM80_ice.txt", "500")
    result = CliRunner().invoke(
        cli, [*args, "HM80_ice", "--dir", str(dest), "--manifest", str(manifest_file), *FAST]
    )
    assert result.exit_code == 0, result.output
    assert (result.stdout, result.stderr) == ("", "")
    assert server.requested("HM80_ice.txt") == 2  # it did retry, silently
    assert states(dest, manifest_file)["HM80_ice.txt"] == "verified"


def test_quiet_still_shows_errors(server, manifest_file, dest):
    server.plan("HM80_ice.txt", "404")
    result = CliRunner().invoke(
        cli, ["-q", "fetch", "HM80_ice", "--dir", str(dest), "--manifest", str(manifest_file), *FAST]
    )
    assert result.exit_code == 1
    assert "eostool: error: HM80_ice.txt: HTTP 404" in result.stderr


def _start_fetch_and_wait_mid_file(server, manifest_file, dest, tmp_path):
    """Run `python -m eostool fetch HM80_ice` in a process of its own until it is mid-download:
    its temporary file exists and the server has sent half of the table, then waits."""
    server.plan("HM80_ice.txt", "hang")
    env = {**os.environ, "NO_PROXY": "127.0.0.1,localhost", "no_proxy": "127.0.0.1,localhost"}
    command = [sys.executable, "-m", "eostool", "fetch", "HM80_ice", "--dir", str(dest)]
    command += ["--manifest", str(manifest_file)]
    proc = subprocess.Popen(command, cwd=tmp_path, env=env, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline and proc.poll() is None:
        # the temporary file is made before the request is sent, so both mean "mid-download"
        parts = list(dest.glob(".HM80_ice.txt.*.part")) if dest.is_dir() else []
        if parts and server.requested("HM80_ice.txt"):
            return proc, parts[0]
        time.sleep(0.02)
    proc.kill()
    pytest.fail(f"the fetch never got to its download: {proc.communicate()[1]}")


def test_sigterm_mid_download_leaves_no_partial_file(server, manifest_file, dest, tmp_path):
    proc, _ = _start_fetch_and_wait_mid_file(server, manifest_file, dest, tmp_path)
    proc.send_signal(signal.SIGTERM)
    proc.communicate(timeout=30)
    assert proc.returncode != 0
    assert listing(dest) == []


def test_the_next_fetch_removes_what_a_sigkill_left(server, manifest_file, dest, tmp_path):
    proc, part = _start_fetch_and_wait_mid_file(server, manifest_file, dest, tmp_path)
    proc.kill()
    proc.communicate(timeout=30)
    assert listing(dest) == [part.name]  # SIGKILL runs no clean-up
    result = CliRunner().invoke(
        cli, ["-v", "fetch", "HM80_ice", "--dir", str(dest), "--manifest", str(manifest_file), *FAST]
    )
    assert result.exit_code == 0, result.output
    assert (
        f"eostool: info: removed {part}, a partial HM80_ice.txt left by an interrupted fetch" in result.stderr
    )
    assert listing(dest) == ["HM80_ice.txt"]
    assert states(dest, manifest_file)["HM80_ice.txt"] == "verified"
