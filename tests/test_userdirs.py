"""eostool's cache and data directories are platformdirs' (on Linux computed without importing it)."""

from __future__ import annotations

import subprocess
import sys

import platformdirs
import pytest

from eostool import userdirs


@pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="the XDG rule is eostool's own on Linux only"
)
@pytest.mark.parametrize("value", [None, "", "   ", "/tmp/xdg base", "relative/dir"])
def test_the_directories_are_platformdirs_whatever_the_xdg_variables(monkeypatch, value):
    for variable in ("XDG_CACHE_HOME", "XDG_DATA_HOME"):
        if value is None:
            monkeypatch.delenv(variable, raising=False)
        else:
            monkeypatch.setenv(variable, value)
    assert str(userdirs.user_cache_dir()) == platformdirs.user_cache_dir("eostool")
    assert str(userdirs.user_data_dir()) == platformdirs.user_data_dir("eostool", appauthor=False)


@pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="elsewhere platformdirs finds the directories"
)
def test_a_one_point_query_does_not_import_platformdirs():
    probe = (
        "import sys\nfrom eostool.cli.main import main\n"
        "sys.argv = ['eostool', 'query', 'Til_iron', '--rho', '7800', '--u', '1e6']\n"
        "try:\n    main()\nexcept SystemExit:\n    pass\n"
        "print('platformdirs' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "False"
