"""validate's settings: pyproject.toml / eostool.toml, per-file ignores, overrides, --show-config."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner
from test_validate_tables import copy_table, ideal_gas, write_sesame

from eostool.cli.main import cli
from eostool.errors import EosToolError
from eostool.validate.config import find_config, load_settings


def run(*args):
    return CliRunner().invoke(cli, ["validate", *[str(a) for a in args]])


@pytest.fixture
def project(tmp_path, monkeypatch):
    """A project directory (the working directory) with two tables: one with c three times too
    large (a sound-speed warning), one clean."""
    table = ideal_gas()
    (tmp_path / "tables").mkdir()
    write_sesame(tmp_path / "tables" / "fast.txt", copy_table(table, c=table.c * 3))
    write_sesame(tmp_path / "tables" / "clean.txt", table)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def checks_of(result) -> dict[str, set[str]]:
    return {r["path"].split("/")[-1]: {f["check"] for f in r["findings"]} for r in json.loads(result.stdout)}


def test_pyproject_settings_apply_and_the_command_line_overrides_them(project):
    (project / "pyproject.toml").write_text(
        '[project]\nname = "x"\n\n[tool.eostool.validate]\nstrict = true\nswift-version = "v2025.10"\n'
        "thresholds = { sound-speed = 5.0 }\n"
    )
    result = run("tables/fast.txt", "-f", "json")
    (report,) = json.loads(result.stdout)
    assert report["swift_version"] == "v2025.10"
    sound = next(f for f in report["findings"] if f["check"] == "sound-speed")
    assert sound["severity"] == "info"  # c is 3x, below the configured 5x
    assert sound["stats"]["threshold"] == 5.0
    overridden = run(
        "tables/fast.txt", "-f", "json", "--threshold", "sound-speed=0.5", "--swift-version", "v2026.04"
    )
    (report,) = json.loads(overridden.stdout)
    assert report["swift_version"] == "v2026.04"
    assert next(f for f in report["findings"] if f["check"] == "sound-speed")["severity"] == "warning"
    assert overridden.exit_code == 1  # strict from the configuration: the warning fails
    assert run("tables/fast.txt", "--no-strict", "--threshold", "sound-speed=0.5").exit_code == 0


def test_eostool_toml_wins_over_pyproject_and_per_file_ignores_match_globs(project):
    (project / "pyproject.toml").write_text('[tool.eostool.validate]\nignore = ["values"]\n')
    (project / "eostool.toml").write_text(
        '[validate]\nselect = ["physics", "format"]\n'
        '[validate.per-file-ignores]\n"tables/fast*.txt" = ["sound-speed"]\n'
    )
    found = checks_of(run("tables", "-f", "json"))
    assert "sound-speed" not in found["fast.txt"]
    assert "sound-speed" in found["clean.txt"]
    assert "finite" not in found["clean.txt"]  # only physics and format are selected
    path, table = find_config(project / "tables")  # found from a subdirectory
    assert path == project / "eostool.toml"
    assert table["select"] == ["physics", "format"]


def test_show_config_names_each_setting_and_where_it_comes_from(project):
    (project / "pyproject.toml").write_text(
        '[tool.eostool.validate]\nignore = "outliers"\nbaseline = "b.json"\n'
    )
    result = run("--show-config", "--swift-version", "v2026.01")
    assert result.exit_code == 0, result.output
    lines = {line.split()[0]: line for line in result.stdout.splitlines()}
    assert f"configuration file: {project / 'pyproject.toml'}" in result.stdout
    assert "outliers" in lines["ignore"]
    assert "[tool.eostool.validate]" in lines["ignore"]
    assert str(project / "b.json") in lines["baseline"]
    assert lines["swift-version"].split()[1] == "v2026.01"
    assert lines["swift-version"].endswith("[command line]")
    assert lines["select"].endswith("[default]")
    assert "round-off=1e-10" in result.stdout
    # lines fit 100 columns, but for the paths of this test's own temporary folder
    assert max(len(line.replace(str(project), "PROJECT")) for line in result.stdout.splitlines()) <= 100
    isolated = run("--show-config", "--no-config")
    assert "(none found)" in isolated.stdout


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[tool.eostool.validate]\nwobble = 1\n", "unknown setting 'wobble'"),
        ('[tool.eostool.validate]\nselect = ["bogus"]\n', "unknown check 'bogus'"),
        ('[tool.eostool.validate]\nthresholds = { maxwell = "big" }\n', "threshold maxwell must be a number"),
        ('[tool.eostool.validate]\nswift-version = "v1999.01"\n', "unknown SWIFT release 'v1999.01'"),
        ('[tool.eostool.validate]\nstrict = "yes"\n', "strict must be true or false"),
        ("[tool.eostool.validate\n", "is not valid TOML"),
    ],
)
def test_a_bad_configuration_is_a_usage_error_naming_the_file_and_key(project, text, message):
    (project / "pyproject.toml").write_text(text)
    result = run("tables/clean.txt")
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert "pyproject.toml" in result.stderr
    with pytest.raises(EosToolError, match=r"pyproject\.toml"):
        load_settings(start=project)


def test_a_configured_baseline_is_relative_to_the_configuration_file(project):
    (project / "pyproject.toml").write_text('[tool.eostool.validate]\nbaseline = "ci/baseline.json"\n')
    (project / "ci").mkdir()
    written = run("tables", "--write-baseline", "ci/baseline.json", "--no-baseline")
    assert written.exit_code == 0, written.output
    (project / "tables" / "sub").mkdir()
    again = run("tables/fast.txt")  # finds the baseline through the configuration
    assert again.exit_code == 0, again.output
    assert "known from the baseline" in again.stdout
    assert run("tables/fast.txt", "--no-baseline", "--strict").exit_code == 1
