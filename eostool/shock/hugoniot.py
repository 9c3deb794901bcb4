"""Principal Hugoniots: the states a single shock reaches from a state at rest.

At each density rho the state on the Hugoniot satisfies the Rankine-Hugoniot energy equation

    u - u0 = (P + P0) (1/rho0 - 1/rho) / 2

(e.g. Forbes 2012, *Shock Wave Compression of Condensed Matter*, eq. 3.9), solved for T on (rho, T)
tables and for u on every other model (see :mod:`eostool.shock.states`). The first root above the
lowest candidate is taken: the table's temperature nodes, or u0 + du for du from 2^-40 to 2^60 times
the first guess (P(rho, u0) + P0)(1/rho0 - 1/rho) / 2. Then the particle and shock velocities follow
from the mass and momentum equations: u_p = sqrt((P - P0)(1/rho0 - 1/rho)), U_s = u_p / (1 - rho0/rho).
Rows that no single steady shock reaches (U_s below the start state's sound speed c_0, or below the
U_s of a state before them: see :mod:`eostool.shock.stability`) carry NOT_SINGLE_SHOCK.
SI units: rho kg/m^3, T K, u J/kg, P Pa, s J/K/kg, u_p and U_s m/s.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from eostool.eos.base import EoS
from eostool.errors import InputError
from eostool.model import FloatArray
from eostool.shock import roots, stability
from eostool.shock.curve import ShockCurve, check_states
from eostool.shock.states import (
    State,
    T_nodes,
    as_eos,
    entropy,
    positive,
    row_flags,
    solve,
    solves_in_T,
    state,
)

#: Without rho_max or P_max the Hugoniot runs to this compression (or the table's highest density).
DEFAULT_COMPRESSION = 2.0
#: Densities tried at once when looking for the density where the Hugoniot reaches P_max.
P_MAX_CANDIDATES = 64
#: Scans of narrowing density ranges in that search.
LIMIT_SEARCHES = 8
#: Powers of two that scale the first guess of u - u0 on (rho, u) models.
U_STEPS = np.arange(-40, 61, dtype=np.float64)


def hugoniot(
    material: EoS | str | int | Path,
    *,
    rho0: float,
    T0: float | None = None,
    u0: float | None = None,
    rho_max: float | None = None,
    P_max: float | None = None,
    n: int = 100,
) -> ShockCurve:
    """The principal Hugoniot of ``material`` from the state at rest (rho0, T0) or (rho0, u0).

    ``n`` densities from just above rho0 (kg/m^3) to ``rho_max`` (kg/m^3), or to where the Hugoniot
    reaches the pressure ``P_max`` (Pa), geometrically spaced; the default end is 2 rho0, or the
    table's highest density if that is lower. ``material`` is an EoS (``eostool.material(...)``) or a
    name, ID or table file, loaded in float64. Rows where the energy equation has no root among the
    candidates (for tables: within the table's temperatures) carry the NO_ROOT flag and NaN values;
    rows no single steady shock reaches (U_s < c_0, or below an earlier row's U_s) carry
    NOT_SINGLE_SHOCK (:mod:`eostool.shock.stability`). ``initial`` holds the start state with its
    sound speed ``c`` (m/s).
    """
    eos = as_eos(material)
    rho0 = positive("rho0", rho0)  # type: ignore[assignment]
    if (T0 is None) == (u0 is None):
        raise InputError("give exactly one of T0= and u0= for the initial state", argument=("T0", "u0"))
    if rho_max is not None and P_max is not None:
        raise InputError("give rho_max= or P_max=, not both", argument=("rho_max", "P_max"))
    check_states(n)
    start = state(eos, rho0, T=T0, u=u0, names=("rho0", "T0", "u0"))
    if P_max is not None:
        P_max = positive("P_max", P_max)
        rho_max = density_at_pressure(eos, start, P_max)
    elif rho_max is None:
        rho_max = min(DEFAULT_COMPRESSION * rho0, _highest_density(eos))
    rho_max = positive("rho_max", rho_max)  # type: ignore[assignment]
    if not rho_max > rho0:  # type: ignore[operator]
        msg = f"rho_max={rho_max:g} is not above rho0={rho0:g} kg/m^3 (a shock compresses)"
        raise InputError(msg, argument=("rho_max", "rho0"))
    rho = rho0 * (rho_max / rho0) ** (np.arange(1, int(n) + 1) / int(n))
    if P_max is not None:
        rho[-1] = rho_max  # exactly the density found, without rounding in the power
    return curve(eos, start, rho)


def curve(eos: EoS, start: State, rho: FloatArray) -> ShockCurve:
    """The Hugoniot states from ``start`` at the densities ``rho`` (kg/m^3, above start.rho)."""
    rho = np.asarray(rho, dtype=np.float64)
    y_name = "T" if solves_in_T(eos) else "u"
    y, found = _solve(eos, start, rho)
    T = y if y_name == "T" else np.full(rho.shape, np.nan)
    u = np.full(rho.shape, np.nan)
    P = np.full(rho.shape, np.nan)
    r = rho[found]
    if y_name == "T":
        u[found] = eos.internal_energy_from_temperature(r, y[found])
        P[found] = eos.pressure_from_temperature(r, y[found])
    else:
        u[found] = y[found]
        P[found] = eos.pressure(r, y[found])
        if "T" in eos.quantities_rho_u:
            T[found] = eos.temperature(r, y[found])
    s = np.full(rho.shape, np.nan)
    s[found] = entropy(eos, r, u[found], T[found])
    strain = 1.0 / start.rho - 1.0 / rho
    with np.errstate(invalid="ignore"):
        u_p = np.sqrt((P - start.P) * strain)
        U_s = u_p / (1.0 - start.rho / rho)
    columns = {"rho": rho, "T": T, "P": P, "u": u, "s": s, "u_p": u_p, "U_s": U_s}
    columns = _available(eos, columns)
    flags = row_flags(eos, rho, u, T, found)
    c0 = stability.start_sound_speed(eos, start.rho, start.u)
    flags[stability.not_single_shock(rho, U_s, c0, flags)] |= int(stability.ShockFlag.NOT_SINGLE_SHOCK)
    method = f"Rankine-Hugoniot energy equation solved for {y_name} at each density"
    initial = {**start.as_dict(), "c": c0}  # c0: the sound speed a single shock must exceed
    return ShockCurve("hugoniot", eos.name, columns, flags, y_name, initial, method)


def _available(eos: EoS, columns: dict[str, FloatArray]) -> dict[str, FloatArray]:
    """Drop T and s where the model has none."""
    has_T = solves_in_T(eos) or "T" in eos.quantities_rho_u
    has_s = "s" in (eos.quantities_rho_T if solves_in_T(eos) else eos.quantities_rho_u)
    return {k: v for k, v in columns.items() if (k != "T" or has_T) and (k != "s" or has_s)}


def _solve(eos: EoS, start: State, rho: FloatArray) -> tuple[FloatArray, Any]:
    """T (on (rho, T) tables) or u of the Hugoniot state at each density, and whether it was found."""
    rho0, u0, P0 = start.rho, start.u, start.P

    if solves_in_T(eos):

        def residual_T(r: FloatArray, T: FloatArray) -> tuple[FloatArray, FloatArray]:
            u = eos.internal_energy_from_temperature(r, T)
            P = eos.pressure_from_temperature(r, T)
            return u - u0 - 0.5 * (P + P0) * (1.0 / rho0 - 1.0 / r), np.abs(u - u0)

        return solve(residual_T, rho, T_nodes(eos))

    def residual_u(r: FloatArray, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        P = eos.pressure(r, u)
        return u - u0 - 0.5 * (P + P0) * (1.0 / rho0 - 1.0 / r), np.abs(u - u0)

    strain = 1.0 / rho0 - 1.0 / rho
    with np.errstate(all="ignore"):
        guess = 0.5 * np.abs(np.asarray(eos.pressure(rho, np.full(rho.shape, u0))) + P0) * strain
    guess = np.where(np.isfinite(guess) & (guess > 0), guess, max(abs(u0), 1.0))
    steps = guess[:, None] * 2.0 ** U_STEPS[None, :]
    candidates = np.concatenate([np.full((rho.size, 1), u0), u0 + steps], axis=1)
    return solve(residual_u, rho, candidates)


def _highest_density(eos: EoS) -> float:
    """The highest density (kg/m^3) of a table's grid; inf for analytic models."""
    from eostool.eos.hm80 import HM80

    if solves_in_T(eos):
        return float(eos.prepared.rho[-1])  # type: ignore[attr-defined]
    if isinstance(eos, HM80):
        return float(np.exp(eos.table.log_rho_max))
    return float("inf")


def density_at_pressure(eos: EoS, start: State, P_max: float) -> float:
    """The density (kg/m^3) where the Hugoniot from ``start`` reaches the pressure P_max (Pa).

    Searched up to the table's highest density, or 50 rho0 for analytic models: a scan of
    P_MAX_CANDIDATES densities, narrowed towards the last solved one where the Hugoniot stops having
    states before it reaches P_max (as at the ideal gas's compression limit), then refined. An
    InputError names P_max when the Hugoniot does not reach it.
    """
    if not P_max > start.P:
        msg = f"P_max={P_max:g} Pa is not above the initial pressure {start.P:g} Pa"
        raise InputError(msg, argument="P_max")
    top = min(_highest_density(eos), 50.0 * start.rho)
    lo, f_lo, hi = start.rho, start.P - P_max, top
    for _ in range(LIMIT_SEARCHES):
        rho = lo * (hi / lo) ** (np.arange(1, P_MAX_CANDIDATES + 1) / P_MAX_CANDIDATES)
        grid = np.concatenate(([lo], rho))
        f = np.concatenate(([f_lo], curve(eos, start, rho).P - P_max))
        first, ok = roots.first_sign_change(f[None, :])
        if ok[0]:
            break
        solved = np.flatnonzero(np.isfinite(f))
        if solved[-1] == f.size - 1:  # solved to the end, and still below P_max
            solved = np.array([], dtype=np.intp)
        if not solved.size:
            break
        lo, f_lo, hi = grid[solved[-1]], f[solved[-1]], grid[solved[-1] + 1]
    if not ok[0]:
        msg = (
            f"the Hugoniot from rho0={start.rho:g} kg/m^3 does not reach P_max={P_max:g} Pa "
            f"below a density of {top:g} kg/m^3"
        )
        raise InputError(msg, argument=("rho0", "P_max"))
    j = int(first[0])

    def residual(rows: Any, r: FloatArray) -> tuple[FloatArray, FloatArray]:
        return curve(eos, start, r).P - P_max, np.full(r.shape, P_max)

    found, _ = roots.refine(residual, grid[[j]], grid[[j + 1]], f[[j]], f[[j + 1]], rtol=1e-10)
    return float(found[0])
