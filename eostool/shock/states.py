"""What Hugoniots and isentropes share: the model, the states on it, and why a state is flagged.

A SESAME-style table is tabulated on (rho, T), so its states are solved for T at each density, with
its (rho, T) look-ups (u, P and s bilinear in logs, no fall-back), between the table's temperature
nodes; every other model (Tillotson, HM80, the ideal gas) is evaluated from (rho, u), so its states are
solved for u. SI units throughout: rho kg/m^3, T K, u J/kg, P Pa, s J/K/kg.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from eostool.eos.base import EoS, Flag
from eostool.errors import InputError, UnsupportedError
from eostool.model import FloatArray
from eostool.shock import roots

#: Flags of SWIFT's P(rho, u) that matter at a state solved on (rho, T): where a simulation reading
#: the same table would get another pressure.
RHO_U_RULES = Flag.LOWEST_T_FALLBACK | Flag.FLOOR


def as_eos(material: EoS | str | int | Path) -> EoS:
    """The EoS to work on: an EoS object as given, else ``eostool.material(material)`` in float64
    (shock curves are smooth curves, not SWIFT's float32 look-ups; pass an EoS built with
    ``precision="float32"`` to follow those)."""
    if isinstance(material, EoS):
        return material
    from eostool.api import material as load_material

    return load_material(material, precision="float64")


def solves_in_T(eos: EoS) -> bool:
    """Whether the model's states are found on (rho, T): SESAME-style tables, tabulated on it."""
    from eostool.eos.sesame import Sesame

    return isinstance(eos, Sesame)


def T_nodes(eos: Any) -> FloatArray:
    """A (rho, T) table's temperature nodes (K), as the look-ups use them."""
    return np.asarray(eos.prepared.T, dtype=np.float64)


def positive(name: str, value: float | None) -> float | None:
    """``value`` as a float, or an InputError naming ``name`` unless it is finite and > 0."""
    if value is None:
        return None
    value = float(value)
    if not (np.isfinite(value) and value > 0):
        msg = f"{name}={value:g} is not a positive finite number (SI units)"
        raise InputError(msg, argument=name)
    return value


@dataclass(frozen=True)
class State:
    """One thermodynamic state: rho (kg/m^3), u (J/kg), P (Pa), T (K, NaN if none), s (J/K/kg, NaN)."""

    rho: float
    u: float
    P: float
    T: float = float("nan")
    s: float = float("nan")

    def as_dict(self) -> dict[str, float]:
        return {"rho": self.rho, "T": self.T, "P": self.P, "u": self.u, "s": self.s}


#: A residual on many rows: ``func(rho, y)`` gives (f, scale), broadcasting rho against y.
RowResidual = Callable[[FloatArray, FloatArray], tuple[FloatArray, FloatArray]]

#: Candidates evaluated at a time in the scan for brackets (rows x candidates).
SCAN_BLOCK = 1 << 20


def solve(
    func: RowResidual, rho: FloatArray, candidates: FloatArray, *, rtol: float = 1e-12
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """For each density, the root y of ``func(rho, y)`` in the first bracket f < 0 <= f found among
    increasing ``candidates`` (shape (m,) shared, or (n, m) per density), and whether one was found
    (else NaN). The scan and the refinement are vectorised over all densities."""
    n = rho.size
    y = np.full(n, np.nan)
    found = np.zeros(n, dtype=bool)
    m = candidates.shape[-1]
    block = max(1, SCAN_BLOCK // m)
    for start in range(0, n, block):
        r = rho[start : start + block]
        c = candidates if candidates.ndim == 1 else candidates[start : start + block]
        grid = np.broadcast_to(c, (r.size, m))
        with np.errstate(all="ignore"):
            f, _ = func(r[:, None], grid)
        first, ok = roots.first_sign_change(np.asarray(f, dtype=np.float64))
        rows = np.flatnonzero(ok)
        if not rows.size:
            continue
        j = first[rows]
        at_rows = r[rows]

        def residual(idx: NDArray[np.intp], x: FloatArray, at_rows: FloatArray = at_rows) -> Any:
            with np.errstate(all="ignore"):
                return func(at_rows[idx], x)

        root, _ = roots.refine(
            residual, grid[rows, j], grid[rows, j + 1], f[rows, j], f[rows, j + 1], rtol=rtol
        )
        y[start + rows] = root
        found[start + rows] = True
    return y, found


def state(
    eos: EoS,
    rho: float,
    *,
    T: float | None = None,
    u: float | None = None,
    names: tuple[str, str, str] = ("rho", "T", "u"),
) -> State:
    """The state at density rho (kg/m^3) and temperature T (K) or internal energy u (J/kg); ``names``
    are the caller's names of the three, for messages."""
    if (T is None) == (u is None):
        msg = f"give exactly one of {names[1]}= and {names[2]}="
        raise InputError(msg, argument=names[1:])
    rho = positive(names[0], rho)  # type: ignore[assignment]
    for name, value in ((names[1], T), (names[2], u)):
        if value is not None and not (np.isfinite(value) and (name == names[2] or value >= 0)):
            what = "a finite temperature >= 0 K" if name == names[1] else "finite (J/kg)"
            msg = f"{name}={value:g} is not {what}"
            raise InputError(msg, argument=name)
    r = np.array([rho])
    if solves_in_T(eos):
        if T is None:
            T = _table_temperature(eos, rho, float(u))  # type: ignore[arg-type]
        t = np.array([float(T)])
        u = float(eos.internal_energy_from_temperature(r, t)[0])
        P = float(eos.pressure_from_temperature(r, t)[0])
    else:
        if u is None:
            u = internal_energy_at(eos, rho, float(T))  # type: ignore[arg-type]
        P = float(eos.pressure(r, np.array([float(u)]))[0])
        if T is None and "T" in eos.quantities_rho_u:
            T = float(eos.temperature(r, np.array([float(u)]))[0])
    s = entropy(eos, r, np.array([float(u)]), np.array([np.nan if T is None else float(T)]))
    return State(rho, float(u), P, np.nan if T is None else float(T), float(s[0]))


def entropy(eos: EoS, rho: FloatArray, u: FloatArray, T: FloatArray) -> FloatArray:
    """s (J/K/kg) at states given by (rho, T) on (rho, T) tables, else by (rho, u); NaN where the
    model has none."""
    if solves_in_T(eos):
        if "s" in eos.quantities_rho_T:
            return np.asarray(eos.entropy_from_temperature(rho, T), dtype=np.float64)
    elif "s" in eos.quantities_rho_u:
        return np.asarray(eos.entropy(rho, u), dtype=np.float64)
    return np.full(rho.shape, np.nan)


def _table_temperature(eos: EoS, rho: float, u: float) -> float:
    """T (K) with u(rho, T) = u on a (rho, T) table, between its temperature nodes."""

    def residual(r: FloatArray, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        return eos.internal_energy_from_temperature(r, t) - u, np.full(np.shape(t), abs(u))

    T, found = solve(residual, np.array([rho]), T_nodes(eos))
    if not found[0]:
        msg = f"{eos.name}: no temperature in the table gives u = {u:g} J/kg at a density of {rho:g} kg/m^3"
        raise InputError(msg)
    return float(T[0])


def internal_energy_at(eos: EoS, rho: float, T: float) -> float:
    """u (J/kg) at (rho, T): the model's u(rho, T), else the root of its T(rho, u) = T (HM80)."""
    if "u" in eos.quantities_rho_T:
        return float(eos.internal_energy_from_temperature(rho, T))
    if "T" not in eos.quantities_rho_u:
        msg = f"{eos.name} has no temperature; give the state as (rho, u) instead of (rho, T)"
        raise UnsupportedError(msg)

    def residual(r: FloatArray, e: FloatArray) -> tuple[FloatArray, FloatArray]:
        return eos.temperature(r + 0 * e, e) - T, np.full(np.shape(e), max(T, 1.0))

    guesses = np.concatenate(([0.0], np.geomspace(1e-3, 1e13, 129)))
    u, found = solve(residual, np.array([rho]), guesses)
    if not found[0]:
        msg = f"{eos.name} reaches no T = {T:g} K at rho = {rho:g} kg/m^3 for u in 0..1e13 J/kg"
        raise InputError(msg)
    return float(u[0])


def row_flags(
    eos: EoS,
    rho: FloatArray,
    u: FloatArray,
    T: FloatArray,
    found: NDArray[np.bool_],
    on: str | None = None,
) -> Any:
    """:class:`Flag` bits of solved states: those of the look-ups the states were solved with, on
    ``on`` = ``"T"`` ((rho, T) tables; default for them) or ``"u"``; on (rho, T) also SWIFT's P(rho, u)
    fall-back and floors. On tables the look-up flags carry the shared classification of the nodes
    (:mod:`eostool.eos.trust`): FLOOR where the state's cell has a floor or placeholder corner (the
    1e-21 Pa of "no tension" tables), TENSION where one has P < 0. NO_ROOT where no state was found."""
    flags = np.full(rho.shape, int(Flag.NO_ROOT), dtype=np.int64)
    if not found.any():
        return flags
    r, e = rho[found], u[found]
    on = on or ("T" if solves_in_T(eos) else "u")
    if on == "T":
        bits = np.asarray(eos.flags_rho_T(r, T[found]), dtype=np.int64)
        bits |= np.asarray(eos.flags(r, e), dtype=np.int64) & int(RHO_U_RULES)
    else:
        bits = np.asarray(eos.flags(r, e), dtype=np.int64)
    flags[found] = bits
    return flags
