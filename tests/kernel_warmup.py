"""Compile every numba kernel into numba's on-disk cache, on the second core, while the test suite
runs on the first (tests/conftest.py starts it): a fresh checkout otherwise spends about two minutes
of the suite compiling them in the tests that first call them. The same types as the tests use:
both precisions, float64 and float32 inputs, fresh and given (float64, float32) outputs. Each kernel
compiles only once either way: a test that gets there first compiles it itself. The inverse
solves of SESAME-style tables (eostool.eos.kernels.sesame_inverse) take the longest, about two
minutes per precision, so tests/conftest.py runs one process per precision
(``kernel_warmup.py float32``, ``kernel_warmup.py float64``; no argument: both)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
LOOK_UPS = ("pressure", "sound_speed", "temperature", "entropy")


def _materials(precisions):
    from eostool.eos.hm80 import HM80
    from eostool.eos.ideal_gas import IdealGas
    from eostool.eos.sesame import Sesame
    from eostool.eos.tillotson import PARAMS, Tillotson
    from eostool.formats import hm80, swift

    sesame = swift.read(REPO / "tables" / "Til_iron_custom.txt")
    rock = hm80.read(REPO / "tables" / "Til_water_hm80.txt")
    for precision in precisions:
        yield Sesame(sesame, precision=precision)
        yield HM80(rock, "HM80_rock", precision=precision)
        yield Tillotson(PARAMS["Til_iron"], precision=precision)
        yield IdealGas(precision=precision)


def main(precisions: tuple[str, ...] = ("float64", "float32")) -> None:
    from eostool.eos.sesame import Sesame
    from eostool.errors import EosToolError

    os.environ["EOSTOOL_KERNELS"] = "compiled"
    os.environ["EOSTOOL_THREADS"] = "1"
    for eos in _materials(precisions):
        for dtype in (np.float64, np.float32):
            rho, u = np.full(64, 5000.0, dtype), np.full(64, 1e6, dtype)
            for name in LOOK_UPS:
                look_up = getattr(eos, name, None)
                if look_up is None:
                    continue
                try:
                    look_up(rho, u)
                    for out in (np.empty(64), np.empty(64, np.float32)):
                        look_up(rho, u, out=out)
                except (EosToolError, NotImplementedError):  # a look-up the family lacks
                    continue
        if isinstance(eos, Sesame):
            _sesame_extras(eos)


def _sesame_extras(eos) -> None:
    """The SESAME-style flags and derivatives, the look-ups from (rho, s) and (rho, T), and the
    inverse solves (the grid's settle and the scan: one kernel each for every pair; P = 1e30 Pa has
    no root, so it is scanned)."""
    from eostool.eos.inverse import state

    rho, u = np.full(64, 5000.0), np.full(64, 1e6)
    eos.flags(rho, u)
    eos.partials(rho, u, True)
    y = np.full(64, 1e3)
    eos.internal_energy_from_entropy(rho, y)
    eos.pressure_from_temperature(rho, y)
    state(eos, {"rho": rho, "P": np.concatenate([np.full(63, 1e9), [1e30]])})


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    main(tuple(sys.argv[1:]) or ("float64", "float32"))
