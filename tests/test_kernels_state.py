"""The compiled flags and partial derivatives of SESAME-style look-ups
(eostool.eos.kernels.sesame_state) against the numpy path, bit for bit: both precisions, the
real tables and the hand-made table of tests/test_kernels_sesame.py (NaN rows, equal u, P falling
with T, non-positive corners), over and beyond the grids and at the edge cases of each rule."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba", reason="the compiled kernels need numba (the fast extra)")

from test_kernels_sesame import TABLES, _hand_made, _read, _states

from eostool.eos.base import Flag
from eostool.eos.compiled import KERNELS_ENV
from eostool.eos.derivatives import derivatives
from eostool.eos.sesame import Sesame

PARTIALS = ("P", "dP_dlnrho", "dP_dlnu", "T", "dT_dlnrho", "dT_dlnu")
TRUST_BITS = Flag.HELD | Flag.P_FALLS_WITH_T | Flag.TENSION | Flag.BELOW_COLD_CURVE | Flag.PHASE_EDGE


def _same_bits(expected: np.ndarray, got: np.ndarray, what: str) -> None:
    differ = (expected.view(np.int64) != got.view(np.int64)) & ~(np.isnan(expected) & np.isnan(got))
    assert not differ.any(), f"{what}: {differ.sum()} of {differ.size} differ"


def _both(eos: Sesame, rho, u, monkeypatch):
    monkeypatch.setenv(KERNELS_ENV, "numpy")
    expected = eos.flags(rho, u), eos.partials(rho, u, True)
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    return expected, (eos.flags(rho, u), eos.partials(rho, u, True))


@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("name", TABLES)
def test_compiled_flags_and_partials_equal_the_numpy_path_on_real_tables(
    real_table, monkeypatch, name, precision
):
    eos = Sesame(_read(real_table(name)), precision=precision)
    rho, u = _states(eos, 60_000 if "ANEOS" in name else 20_000)
    (flags, partials), (flags_c, partials_c) = _both(eos, rho, u, monkeypatch)
    np.testing.assert_array_equal(flags_c, flags)
    for key in PARTIALS:
        _same_bits(partials[key], partials_c[key], f"{name} {precision} {key}")
    assert "_kernel_trust" in eos.__dict__  # the compiled path did run
    if "ANEOS" in name:  # the trust bits are among what is compared
        assert (flags & TRUST_BITS).any()


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_compiled_flags_and_partials_follow_every_rule_on_a_hand_made_table(monkeypatch, precision):
    eos = Sesame(_hand_made(), precision=precision)
    rng = np.random.default_rng(5)
    prep = eos.prepared
    grid_rho = np.concatenate([prep.rho.astype(float), [5.0, 50.0, 500.0, 5000.0]])
    grid_u = np.concatenate([prep.u[np.isfinite(prep.u)].astype(float), [0.0, 10.0, 1.5e3, 5e3, 1e5]])
    rho = np.concatenate([np.exp(rng.uniform(-1, 8, 20_000)), np.repeat(grid_rho, grid_u.size)])
    u = np.concatenate([np.exp(rng.uniform(5, 12, 20_000)), np.tile(grid_u, grid_rho.size)])
    (flags, partials), (flags_c, partials_c) = _both(eos, rho, u, monkeypatch)
    np.testing.assert_array_equal(flags_c, flags)
    for rule in (Flag.LOWEST_T_FALLBACK, Flag.FLOOR, Flag.Y_BELOW, Flag.RHO_ABOVE):
        assert (flags & rule).any(), rule  # each rule is exercised
    for key in PARTIALS:
        _same_bits(partials[key], partials_c[key], f"hand-made {precision} {key}")


def test_compiled_derivatives_match_a_centred_difference_of_the_look_up(real_table, monkeypatch):
    """Inside a cell the compiled (dP/du)_rho is the slope of the look-up itself (float64 table,
    liquid iron at 10 GPa-scale states away from nodes)."""
    eos = Sesame(_read(real_table("swift/ANEOS_iron_S20.txt.gz")), precision="float64")
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    rho = np.linspace(9000.0, 9100.0, 5000)
    u = np.full_like(rho, 3e6)
    d = derivatives(eos, rho, u, ["dPdu_rho", "dPdrho_u"])
    h = 1e-7
    slope_u = (eos.pressure(rho, u * (1 + h)) - eos.pressure(rho, u * (1 - h))) / (2 * h * u)
    slope_rho = (eos.pressure(rho * (1 + h), u) - eos.pressure(rho * (1 - h), u)) / (2 * h * rho)
    # all but the few differences that straddle a node of a row (a kink of the interpolant)
    assert (np.abs(slope_u / d["dPdu_rho"] - 1) < 1e-5).mean() > 0.95
    assert (np.abs(slope_rho / d["dPdrho_u"] - 1) < 1e-5).mean() > 0.95


def test_a_pickled_table_keeps_its_compiled_flags(real_table, monkeypatch):
    """A Dask worker's copy (pickled after the kernels ran) gives the same flags, from read-only
    arrays again (the type the kernel was compiled for, not a second compilation)."""
    import pickle

    eos = Sesame(_read(real_table("swift/ANEOS_forsterite_S19.txt.gz")))
    rho, u = _states(eos, 5000)
    monkeypatch.setenv(KERNELS_ENV, "compiled")
    expected = eos.flags(rho, u)
    copy = pickle.loads(pickle.dumps(eos))
    np.testing.assert_array_equal(copy.flags(rho, u), expected)
    assert not copy.__dict__["_kernel_trust"].node_flags.flags.writeable
