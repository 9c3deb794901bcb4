"""The ``eostool-validate`` pre-commit hook, run by pre-commit itself on commits of real tables.

pre-commit builds the hook's environment by installing this repository (at HEAD) with pip, so the
first run takes a minute or two; the environment is kept in ``.venv/pre-commit-home`` and reused
while HEAD stays the same. The test skips, saying why, when pre-commit cannot build it (no
package index reachable).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import REPO

HOOK_ID = "eostool-validate"


def _git(cwd: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.org"}
    env.update(GIT_COMMITTER_NAME="t", GIT_COMMITTER_EMAIL="t@example.org")
    return subprocess.run(["git", *args], cwd=cwd, env=env, capture_output=True, text=True, check=False)


def test_the_hook_is_declared_for_swift_and_hm80_table_files():
    (hook,) = [h for h in yaml.safe_load((REPO / ".pre-commit-hooks.yaml").read_text()) if h["id"] == HOOK_ID]
    assert hook["entry"] == "eostool validate"
    assert hook["language"] == "python"
    import re

    pattern = re.compile(hook["files"])
    for name in ("tables/SESAME_iron_2140.txt", "ANEOS_iron_S20.txt.gz", "HM80_ice.txt", "CMS19_H.txt"):
        assert pattern.search(name), name
    for name in ("README.txt", "requirements.txt", "notes/SESAME_iron.md"):
        assert not pattern.search(name), name


def test_pre_commit_runs_the_hook_on_a_commit_of_tables(real_table, tmp_path):
    water = real_table("swift/SESAME_water_7154.txt")
    iron = real_table("swift/SESAME_iron_2140.txt")
    pre_commit = shutil.which("pre-commit", path=str(Path(sys.executable).parent)) or shutil.which(
        "pre-commit"
    )
    head = _git(REPO, "rev-parse", "HEAD")
    if pre_commit is None or head.returncode != 0:
        pytest.skip("pre-commit is not installed, or this checkout is not a git repository")
    project = tmp_path / "project"
    project.mkdir()
    assert _git(project, "init", "-q").returncode == 0
    config = {"repos": [{"repo": str(REPO), "rev": head.stdout.strip(), "hooks": [{"id": HOOK_ID}]}]}
    (project / ".pre-commit-config.yaml").write_text(yaml.safe_dump(config))
    (project / "pyproject.toml").write_text('[tool.eostool.validate]\nignore = ["physics"]\n')
    home = REPO / ".venv" / "pre-commit-home" if (REPO / ".venv").is_dir() else tmp_path / "home"
    env = {**os.environ, "PRE_COMMIT_HOME": str(home)}
    installed = subprocess.run([pre_commit, "install"], cwd=project, env=env, capture_output=True, text=True)
    assert installed.returncode == 0, installed.stdout + installed.stderr

    shutil.copy(water, project / water.name)
    (project / "README.txt").write_text("not a table\n")
    _git(project, "add", ".")
    good = _git(project, "commit", "-m", "a table SWIFT loads")
    output = good.stdout + good.stderr
    if good.returncode != 0 and ("Installing environment" in output and "eostool validate" not in output):
        pytest.skip(f"pre-commit could not build the hook's environment: {output[-500:]}")
    assert good.returncode == 0, output
    assert "eostool validate (SWIFT EoS tables)" in output
    assert "Passed" in output

    lines = iron.read_text().splitlines(keepends=True)
    lines[200] = "nan " + lines[200].split(maxsplit=1)[1]
    (project / iron.name).write_text("".join(lines))
    _git(project, "add", iron.name)
    bad = _git(project, "commit", "-m", "a table with a NaN")
    output = bad.stdout + bad.stderr
    assert bad.returncode != 0, output  # the hook failed, so git made no commit
    assert "Failed" in output
    assert iron.name in output
    assert "finite" in output
    assert "README.txt" not in output  # not a table name: not passed to the hook
    assert "maxwell" not in output  # the project's pyproject.toml ignores the physics checks
    assert _git(project, "log", "--oneline").stdout.count("\n") == 1
