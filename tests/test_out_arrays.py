"""``out=`` on the (rho, u) look-ups of every family: the results written into a given float64 or
float32 array (as SWIFT's C writes into its particles' arrays), the same numbers as a fresh result,
on the numpy path and the compiled one, and a clear error for an array that cannot take them."""

from __future__ import annotations

import contextlib
import importlib.util

import numpy as np
import pytest

import eostool
from eostool.eos.compiled import KERNELS_ENV
from eostool.errors import InputError

MODES = ["numpy"] + (["compiled"] if importlib.util.find_spec("numba") else [])


def _materials(real_table):
    found = [eostool.material("Til_iron"), eostool.material("idg_def")]
    for name, path in (("HM80_rock", "swift/HM80_rock.txt"), ("ANEOS_iron", "swift/ANEOS_iron_S20.txt.gz")):
        with contextlib.suppress(pytest.skip.Exception):  # a real table absent: the others still run
            found.append(eostool.material(name, table=real_table(path)))
    return found


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_results_written_into_out_are_those_of_a_fresh_call(real_table, monkeypatch, mode, dtype):
    monkeypatch.setenv(KERNELS_ENV, mode)
    rng = np.random.default_rng(5)
    rho = np.exp(rng.uniform(np.log(10.0), np.log(2e4), (50, 400))).astype(np.float32)
    u = np.exp(rng.uniform(np.log(1e4), np.log(1e8), (50, 400))).astype(np.float32)
    for eos in _materials(real_table):
        for name in ("pressure", "sound_speed"):
            look_up = getattr(eos, name)
            out = np.full(rho.shape, -1.0, dtype)
            assert look_up(rho, u, out=out) is out
            expected = look_up(rho, u).astype(dtype)
            np.testing.assert_array_equal(out, expected, err_msg=f"{eos.name} {name}")
            again = look_up(rho * 1.01, u, out=out)  # the same array, filled again
            np.testing.assert_array_equal(again, look_up(rho * 1.01, u).astype(dtype))


@pytest.mark.parametrize(
    "out",
    [np.empty(7), np.empty((3, 4), np.int64), np.empty((4, 3)).T, np.empty((3, 4), np.float16)],
    ids=["shape", "int", "strided", "float16"],
)
def test_an_out_that_cannot_take_the_results_is_refused(out):
    eos = eostool.material("Til_iron")
    with pytest.raises(InputError, match="out= must be a writable C-contiguous float64 or float32"):
        eos.pressure(np.full((3, 4), 7800.0), 1e6, out=out)


def test_a_read_only_out_is_refused():
    out = np.empty((3, 4))
    out.flags.writeable = False
    with pytest.raises(InputError, match="writable"):
        eostool.material("idg_def").pressure(np.ones((3, 4)), 1e6, out=out)
