"""The tables shipped in tables/: up to date, small, documented, and made by the commands the README gives."""

from __future__ import annotations

import shlex
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import load_repo_script

import eostool
from eostool.cli.main import cli
from eostool.model import HM80Table, SesameTable

bundled = load_repo_script("tables/make_tables.py")


@pytest.fixture(scope="module")
def fresh(tmp_path_factory) -> Path:
    """Every bundled file, generated once into a temporary directory."""
    out = tmp_path_factory.mktemp("bundled")
    bundled.generate(out)
    return out


def test_tables_directory_is_what_eostool_generates_now():
    assert bundled.check() == []


def test_check_reports_a_changed_and_a_missing_file(fresh, tmp_path):
    for path in fresh.iterdir():
        (tmp_path / path.name).write_bytes(path.read_bytes())
    (tmp_path / "Til_iron_custom.txt").write_text("changed\n")
    (tmp_path / "Til_water_hm80.h5").unlink()
    (tmp_path / "stray.txt").write_text("x\n")
    (tmp_path / "manifest.json").write_text("{}\n")  # the fetch manifest is not generated here
    problems = bundled.check(tmp_path)
    assert len(problems) == 3
    assert any("stray.txt is not made by tables/make_tables.py" in p for p in problems)
    assert any("Til_iron_custom.txt differs" in p for p in problems)
    assert any("Til_water_hm80.h5 is missing" in p for p in problems)
    assert bundled.main(["--check", "--out", str(tmp_path)]) == 1


def test_generation_is_reproducible_byte_for_byte(fresh, tmp_path):
    bundled.generate(tmp_path)
    for path in fresh.iterdir():
        assert (tmp_path / path.name).read_bytes() == path.read_bytes(), path.name


def test_every_table_is_small_and_listed_in_the_readme(fresh):
    readme = (fresh / "README.md").read_text()
    names = [entry.name for entry in bundled.bundled_tables()]
    assert {
        "Til_iron_custom.txt",
        "Til_granite_custom.txt",
        "Til_basalt_custom.txt",
        "Til_water_custom.txt",
        "Til_water_hm80.txt",
    } <= set(names)
    for name in names:
        assert (fresh / name).stat().st_size < 100_000, name
        assert f"`{name}`" in readme
    assert "manifest.json" in readme


def test_custom_tables_read_back_as_custom_tables_with_the_fixed_date(fresh):
    for name in bundled.TILLOTSON_GRIDS:
        path = fresh / f"{name}_custom.txt"
        table = eostool.read_table(path)
        assert isinstance(table, SesameTable)
        assert table.version_date == bundled.VERSION_DATE
        assert eostool.identify_material(path).name == "custom_0"
        h5 = eostool.read_table(fresh / f"{name}_custom.h5")
        np.testing.assert_array_equal(h5.P, table.P)


def test_readme_counts_the_nodes_of_each_custom_table_as_the_file_holds_them(fresh):
    readme = (fresh / "README.md").read_text()
    for name in bundled.TILLOTSON_GRIDS:
        table = eostool.read_table(fresh / f"{name}_custom.txt")
        [row] = [line for line in readme.splitlines() if line.startswith(f"| `{name}_custom.txt`")]
        shape = f"grid of {table.rho.size} x {table.T.size} nodes, counting the zero first node"
        assert shape in row
        assert (table.rho[0], table.T[0]) == (0.0, 0.0)
        assert f"({table.rho.size} nodes)" in table.header[10]


def test_hm80_resampling_stands_in_for_hm80_ice(fresh):
    table = eostool.read_table(fresh / "Til_water_hm80.txt")
    assert isinstance(table, HM80Table)
    assert table.header[0] == "# Material HM80_ice"
    assert table.version_date == eostool.materials.lookup("HM80_ice").version_date
    assert eostool.material(fresh / "Til_water_hm80.txt").info.name == "HM80_ice"


@pytest.mark.parametrize("index", [0, 4])  # the first custom table and the HM80 resampling
def test_the_readme_command_makes_the_same_file(fresh, tmp_path, index):
    entry = bundled.bundled_tables()[index]
    for path in fresh.iterdir():  # the inputs a command reads
        if path.name != entry.name:
            (tmp_path / path.name).write_bytes(path.read_bytes())
    args = [
        str(tmp_path / a.removeprefix("tables/")) if a.startswith("tables/") else a
        for a in shlex.split(entry.command)
    ]
    assert args[:2] == ["eostool", "convert"]
    result = CliRunner().invoke(cli, args[1:])
    assert result.exit_code == 0, result.output
    assert (tmp_path / entry.name).read_bytes() == (fresh / entry.name).read_bytes()
