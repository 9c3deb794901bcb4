"""Thermodynamic derivatives of tabulated (rho, T) equations of state.

Used to fill what a table lacks (a sound speed, an entropy) and to check a table against itself. The
tables are (num_rho, num_T) arrays indexed ``[i_rho, i_T]`` on strictly increasing, possibly non-uniform
grids; derivatives are second-order central differences inside and one-sided at the edges
(``numpy.gradient`` with coordinates).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from eostool.model import FloatArray


def grid_derivatives(rho: ArrayLike, T: ArrayLike, f: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """``(df/drho at fixed T, df/dT at fixed rho)`` of a tabulated f(rho, T).

    ``rho`` (kg/m^3, shape (num_rho,)) and ``T`` (K, shape (num_T,)) must be strictly increasing; ``f``
    has shape (num_rho, num_T). A grid with fewer than two nodes along an axis gives NaN derivatives
    along it. Results have f's shape and units of f per kg/m^3 and f per K.
    """
    rho = np.asarray(rho, dtype=np.float64)
    T = np.asarray(T, dtype=np.float64)
    f = np.asarray(f, dtype=np.float64)
    if f.shape != (rho.size, T.size):
        msg = f"f has shape {f.shape}, expected (num_rho, num_T) = ({rho.size}, {T.size})"
        raise ValueError(msg)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        df_drho = np.gradient(f, rho, axis=0) if rho.size > 1 else np.full(f.shape, np.nan)
        df_dT = np.gradient(f, T, axis=1) if T.size > 1 else np.full(f.shape, np.nan)
    return df_drho, df_dT


def thermodynamic_sound_speed(rho: ArrayLike, T: ArrayLike, P: ArrayLike, u: ArrayLike) -> FloatArray:
    """The adiabatic sound speed c (m/s) a (rho, T) table implies through its own P and u.

    c^2 = (dP/drho)_T + T (dP/dT)_rho^2 / (rho^2 (du/dT)_rho), from P in Pa and u in J/kg on the grid.
    NaN where c^2 <= 0, where (du/dT)_rho <= 0, or where a derivative is not finite.
    """
    rho = np.asarray(rho, dtype=np.float64)
    T = np.asarray(T, dtype=np.float64)
    dP_drho, dP_dT = grid_derivatives(rho, T, P)
    _, du_dT = grid_derivatives(rho, T, u)
    rho2 = rho[:, None] ** 2
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        c2 = dP_drho + T[None, :] * dP_dT**2 / (rho2 * du_dT)
        ok = np.isfinite(c2) & (c2 > 0) & (du_dT > 0)
        return np.where(ok, np.sqrt(np.where(ok, c2, 1.0)), np.nan)


def entropy_from_free_energy(T: ArrayLike, u: ArrayLike, A: ArrayLike) -> FloatArray:
    """Specific entropy s = (u - A) / T (J/K/kg) from u and the Helmholtz free energy A (J/kg).

    ``T`` (K) has shape (num_T,) and broadcasts along the last axis of ``u`` and ``A``; NaN where T <= 0.
    """
    T = np.asarray(T, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    A = np.asarray(A, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(T > 0, (u - A) / np.where(T > 0, T, 1.0), np.nan)
