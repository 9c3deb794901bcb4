"""SWIFT's preparation of a SESAME-style table (``load_table_SESAME`` and ``prepare_table_SESAME``
of SWIFT v2026.04 ``src/equation_of_state/planetary/sesame.h``), in float64 or SWIFT's float32: the
rules are listed in :mod:`eostool.eos.sesame`'s notes. Split out of that module; its names are
re-exported there."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from eostool.eos.bracket import log
from eostool.errors import FormatError
from eostool.model import FloatArray, SesameTable

#: SWIFT starts its search for the smallest positive values from FLT_MAX (v2026.04 sesame.h,
#: prepare_table_SESAME: ``mat->u_tiny = FLT_MAX``, ...).
FLT_MAX = float(np.finfo(np.float32).max)
#: The tiny values are this fraction of the smallest positive table value (prepare_table_SESAME:
#: ``mat->u_tiny *= 1e-3f``, likewise P, c, s).
TINY_FRACTION = 1e-3
#: A zero first rho or T becomes this fraction of the second one (load_table_SESAME:
#: ``table_log_rho[0] = table_log_rho[1] * 1e-5``).
FIRST_ZERO_FRACTION = 1e-5


def _smallest_positive(values: FloatArray) -> float:
    """1e-3 times the smallest positive value of every T column but the first, as SWIFT finds it
    (in the values' precision: SWIFT's ``*= 1e-3f`` in float32)."""
    inner = values[:, 1:]
    positive = inner[inner > 0]
    smallest = float(positive.min()) if positive.size else FLT_MAX
    real = values.dtype.type
    return float(real(min(smallest, FLT_MAX)) * real(TINY_FRACTION))


# ---------------------------------------------------------------------------------------------
# The prepared table
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PreparedTable:
    """A SESAME-style table as SWIFT holds it after ``prepare_table_SESAME`` (SI units), in float64
    or float32.

    ``rho`` and ``T`` have a zero first entry replaced; ``u`` is non-decreasing in T with u_tiny
    for non-positive values, ``P`` has P_tiny for non-positive values, ``s`` s_tiny; ``c`` is as
    read. ``log_*`` are natural logs. ``u_fixed`` counts the u values the monotonic fix changed.
    The tiny values are Python floats equal to values of the table's precision.
    """

    rho: FloatArray
    T: FloatArray
    u: FloatArray
    P: FloatArray
    c: FloatArray
    s: FloatArray
    log_rho: FloatArray
    log_T: FloatArray
    log_u: FloatArray
    log_P: FloatArray
    log_s: FloatArray
    u_tiny: float
    P_tiny: float
    c_tiny: float
    s_tiny: float
    u_fixed: int
    has_entropy: bool  # whether any s of the table is positive

    def to_arrays(self) -> dict[str, NDArray[Any]]:
        """The prepared table as named arrays (its numbers in one float64 array), to be kept."""
        arrays = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name not in _NUMBERS}
        arrays["numbers"] = np.array([getattr(self, name) for name in _NUMBERS], dtype=np.float64)
        return arrays

    @classmethod
    def from_arrays(cls, arrays: dict[str, NDArray[Any]]) -> PreparedTable:
        """The prepared table of :meth:`to_arrays`."""
        numbers = dict(zip(_NUMBERS, np.asarray(arrays["numbers"]).tolist(), strict=True))
        numbers["u_fixed"], numbers["has_entropy"] = int(numbers["u_fixed"]), bool(numbers["has_entropy"])
        names = [f.name for f in dataclasses.fields(cls) if f.name not in _NUMBERS]
        return cls(**{name: arrays[name] for name in names}, **numbers)


#: The numbers of a prepared table (the rest are arrays).
_NUMBERS = ("u_tiny", "P_tiny", "c_tiny", "s_tiny", "u_fixed", "has_entropy")
#: The version of :func:`prepare_table`'s output: bumped when it changes, so kept copies are not used.
PREPARED_LAYOUT = 1


def _as_precision(values: ArrayLike, dtype: Any) -> FloatArray:
    """A copy of ``values`` in ``dtype``: float32 rounds to nearest as ``fscanf("%f")`` does, with
    values beyond its range becoming inf."""
    with np.errstate(over="ignore"):  # (one copy, in the precision's own size)
        return np.asarray(values, dtype=np.float64).astype(dtype, copy=True)


def prepare_table(table: SesameTable, dtype: Any = np.float64) -> PreparedTable:
    """Apply SWIFT's loader and ``prepare_table_SESAME`` rules to a table (see the module notes),
    in float64 or, with ``dtype=np.float32``, in SWIFT's own float32."""
    rho = _as_precision(table.rho, dtype)
    T = _as_precision(table.T, dtype)
    shape = (rho.size, T.size)
    if rho.size < 2 or T.size < 2:
        msg = f"a SESAME-style table needs at least 2 densities and 2 temperatures, not {shape}"
        raise FormatError(msg)
    arrays = {}
    for name in ("u", "P", "c", "s"):
        arrays[name] = _as_precision(getattr(table, name), dtype)
        if arrays[name].shape != shape:
            msg = f"{name} has shape {arrays[name].shape}, the grids need {shape}"
            raise FormatError(msg)
    u, P, c, s = arrays["u"], arrays["P"], arrays["c"], arrays["s"]
    has_entropy = bool((s > 0).any())
    # SWIFT multiplies by the double 1e-5, then stores the product as float
    if rho[0] == 0:
        rho[0] = float(rho[1]) * FIRST_ZERO_FRACTION
    if T[0] == 0:
        T[0] = float(T[1]) * FIRST_ZERO_FRACTION
    original = u.copy()
    for i_T in range(T.size - 1, 0, -1):  # copy a lower u downward, from the highest T down
        lower = u[:, i_T] < u[:, i_T - 1]
        u[lower, i_T - 1] = u[lower, i_T]
    u_fixed = int(np.count_nonzero(~((u == original) | (np.isnan(u) & np.isnan(original)))))
    u_tiny, P_tiny = _smallest_positive(u), _smallest_positive(P)
    c_tiny, s_tiny = _smallest_positive(c), _smallest_positive(s)
    u[u <= 0] = u_tiny
    s[s <= 0] = s_tiny
    P[P <= 0] = P_tiny
    with np.errstate(divide="ignore", invalid="ignore"):
        logs = [log(a) for a in (rho, T, u, P, s)]
    tiny = {"u_tiny": u_tiny, "P_tiny": P_tiny, "c_tiny": c_tiny, "s_tiny": s_tiny}
    return PreparedTable(rho, T, u, P, c, s, *logs, **tiny, u_fixed=u_fixed, has_entropy=has_entropy)
