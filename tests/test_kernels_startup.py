"""Start-up: a one-point query, from the command line or the API, never imports numba (half a second)
nor the compiled kernels; by default (``EOSTOOL_KERNELS=auto``) only arrays of 2^20 points load them."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

import pytest

from eostool.eos import compiled

PROBE = """
import sys
import numpy as np
{call}
watched = ("numba", "llvmlite", "eostool.eos.kernels.tillotson", "eostool.eos.kernels.ideal_gas")
print("IMPORTED:", *(m for m in watched if m in sys.modules))
"""

CLI = """
from eostool.cli.main import main
for material in ("Til_iron", "idg_def"):
    sys.argv = ["eostool", "query", material, "--rho", "7800", "--u", "1e6"]
    try:
        main()
    except SystemExit:
        pass
"""

API = """
import eostool
for name in ("Til_iron", "Til_water", "idg_def"):
    m = eostool.material(name)
    m.pressure(7800.0, 1e6), m.sound_speed(np.full(1000, 7800.0), 1e6)
    if name != "idg_def":
        m.temperature(7800.0, 1e6)
"""


def _imported(call: str, **env: str) -> str:
    environ = {**os.environ, **env}
    environ.pop(compiled.KERNELS_ENV, None)
    environ.update(env)
    command = [sys.executable, "-c", PROBE.format(call=call)]
    done = subprocess.run(command, capture_output=True, text=True, check=True, env=environ)
    return done.stdout.strip().splitlines()[-1].removeprefix("IMPORTED:").strip()


@pytest.mark.parametrize("call", [CLI, API], ids=["cli", "api"])
def test_a_one_point_query_imports_no_numba(call):
    assert _imported(call) == ""


@pytest.mark.skipif(importlib.util.find_spec("numba") is None, reason="numba (the fast extra) is absent")
def test_large_arrays_load_the_kernels_and_small_ones_do_not():
    til = "import eostool\neos = eostool.material('Til_iron')\n"
    big = til + "eos.pressure(np.full(1 << 23, 7800.0), 1e6)"
    assert _imported(big).split() == ["numba", "llvmlite", "eostool.eos.kernels.tillotson"]
    below = til + "eos.pressure(np.full((1 << 23) - 1, 7800.0), 1e6)"
    assert _imported(below) == ""
    # the chunks of a snapshot count together: the eighth chunk of 2^20 points loads them
    chunks = til + "for _ in range({n}):\n    eos.pressure(np.full(1 << 20, 7800.0), 1e6)"
    assert _imported(chunks.format(n=7)) == ""
    assert _imported(chunks.format(n=8)).split() == ["numba", "llvmlite", "eostool.eos.kernels.tillotson"]
    assert _imported(big, EOSTOOL_KERNELS="numpy") == ""
