"""Which Hugoniot states a single steady shock reaches, and the shock module's own row flags.

A steady shock into material at rest must be supersonic with respect to the state ahead of it,
U_s >= c_0 (the sound speed of the start state), or an acoustic (elastic) precursor at c_0 runs ahead
of it; and its Rayleigh line, the chord from the start state to the final one in the P-V plane, must
not cut below the Hugoniot between them, or the wave splits into two (first to the state where the
chord cuts, then a slower second shock), as iron's at its alpha-epsilon transition near 13 GPa
(Barker & Hollenbach 1974, J. Appl. Phys. 45, 4872; Forbes 2012, *Shock Wave Compression of
Condensed Matter*, sec. 3.5 and 6.2). The Rayleigh line's slope is (P - P0)/(V0 - V) = (U_s/V0)^2, and
c_0^2/V0^2 is the slope of the Hugoniot at the start, so both conditions are one: a row's U_s is at
least c_0 and at least the U_s of every state before it on the Hugoniot. Rows that fail it are
NOT_SINGLE_SHOCK. SI units: m/s.
"""

from __future__ import annotations

import enum

import numpy as np
from numpy.typing import NDArray

from eostool.eos.base import EoS, Flag
from eostool.model import FloatArray

#: A row is a single stable shock when its U_s is at least (1 - this) times c_0 and every U_s before
#: it: the weak-shock limit U_s -> c_0 itself, and a table's interpolation (its c and its P are
#: tabulated apart, so c_0 and the U_s of the first rows differ by up to about a per cent), pass.
RELATIVE_TOLERANCE = 0.02

#: Rows whose values are not the model's (no state, or a floor): they neither pass nor set the bar.
NOT_THE_MODEL = Flag.NO_ROOT | Flag.FLOOR


class ShockFlag(enum.IntFlag):
    """Row flags of Hugoniots beyond the look-up :class:`~eostool.eos.base.Flag` bits (a high bit,
    clear of them), in the same ``eos_flags`` field."""

    #: U_s below c_0 or below the U_s of a state before it: no single steady shock reaches the state
    #: (an acoustic precursor runs ahead, or the wave splits in two at a phase transition)
    NOT_SINGLE_SHOCK = 1 << 30


def describe(value: int, y: str = "u") -> str:
    """The names of the :class:`Flag` and :class:`ShockFlag` bits set in ``value``, ``|``-joined."""
    names = [Flag.describe(int(value) & ~int(ShockFlag.NOT_SINGLE_SHOCK), y)]
    names += [flag.name.lower() for flag in ShockFlag if int(value) & flag]  # type: ignore[union-attr]
    return "|".join(filter(None, names))


def start_sound_speed(eos: EoS, rho0: float, u0: float) -> float:
    """c_0 (m/s): the model's sound speed at the start state (rho0 kg/m^3, u0 J/kg); NaN without one."""
    if "c" not in eos.quantities_rho_u:
        return float("nan")
    with np.errstate(all="ignore"):
        return float(np.asarray(eos.sound_speed(np.array([rho0]), np.array([u0])), dtype=np.float64)[0])


def not_single_shock(
    rho: FloatArray, U_s: FloatArray, c0: float, flags: NDArray[np.int64], rtol: float = RELATIVE_TOLERANCE
) -> NDArray[np.bool_]:
    """The rows that no single steady shock reaches: U_s (m/s) below (1 - rtol) times the larger of
    c_0 (m/s; ignored when NaN) and the largest U_s of the model's rows at lower densities rho."""
    order = np.argsort(rho, kind="stable")
    speed = np.asarray(U_s, dtype=np.float64)[order]
    model = np.isfinite(speed) & ((np.asarray(flags)[order] & int(NOT_THE_MODEL)) == 0)
    earlier = np.maximum.accumulate(np.where(model, speed, -np.inf))
    earlier = np.concatenate(([-np.inf], earlier[:-1]))
    bar = np.maximum(earlier, c0 if np.isfinite(c0) else -np.inf)
    with np.errstate(invalid="ignore"):
        below = np.isfinite(speed) & (speed < (1.0 - rtol) * bar)
    out = np.zeros(speed.shape, dtype=bool)
    out[order] = below
    return out
