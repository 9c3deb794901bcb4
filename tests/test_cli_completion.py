"""Shell completion (click's): subcommands, options, plot kinds, formats and material names complete,
and the scripts the README tells bash, zsh and fish users to source are produced."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from eostool.cli.main import cli


def complete(line: str) -> list[str]:
    """What bash completion offers after ``line`` (a trailing space starts a new word)."""
    words = line.split()
    cword = len(words) if line.endswith(" ") else len(words) - 1
    env = {"_EOSTOOL_COMPLETE": "bash_complete", "COMP_WORDS": line, "COMP_CWORD": str(cword)}
    result = CliRunner().invoke(cli, [], prog_name="eostool", env=env)
    assert result.exit_code == 0, result.output
    return [row.split(",", 1)[1] for row in result.output.splitlines() if row.startswith("plain,")]


def test_subcommands_complete():
    assert complete("eostool qu") == ["query"]
    assert {"convert", "fetch", "plot", "query", "validate"} <= set(complete("eostool "))


def test_options_complete():
    assert "--hm80-material" in complete("eostool convert --hm")


def test_plot_kinds_complete():
    assert {"map", "isotherms", "compare", "findings", "coverage"} <= set(complete("eostool plot "))


def test_output_formats_complete_from_the_registry():
    offered = set(complete("eostool convert x.txt --to "))
    assert {"swift", "hm80", "hdf5", "lanl", "text"} <= offered


def test_material_names_complete():
    offered = complete("eostool convert ANEOS_")
    assert offered == ["ANEOS_forsterite", "ANEOS_iron", "ANEOS_Fe85Si15"]
    assert complete("eostool convert x --hm80-material HM80_") == ["HM80_HHe", "HM80_ice", "HM80_rock"]


@pytest.mark.parametrize(
    ("shell", "marker"), [("bash", "complete "), ("zsh", "compdef"), ("fish", "complete ")]
)
def test_the_readme_completion_scripts_are_produced(shell, marker):
    env = {"_EOSTOOL_COMPLETE": f"{shell}_source"}
    result = CliRunner().invoke(cli, [], prog_name="eostool", env=env)
    assert result.exit_code == 0
    assert marker in result.output
    assert "_EOSTOOL_COMPLETE" in result.output


@pytest.mark.parametrize(
    "line",
    [
        "eostool query ANEOS_",
        "eostool validate ANEOS_",
        "eostool fetch ANEOS_",
        "eostool plot map ANEOS_",
        "eostool hugoniot ANEOS_",
        "eostool isentrope ANEOS_",
        "eostool plot hugoniot ANEOS_",
    ],
)
def test_every_command_completes_material_names(line):
    assert complete(line) == ["ANEOS_forsterite", "ANEOS_iron", "ANEOS_Fe85Si15"]
