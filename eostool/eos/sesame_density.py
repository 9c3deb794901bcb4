"""Density from pressure and internal energy for SESAME-style and ANEOS tables, as SWIFT finds it.

Transcribed from SWIFT v2026.04 ``src/equation_of_state/planetary/sesame.h``,
``SESAME_density_from_pressure_and_internal_energy(P, u, rho_ref, rho_sph)``, vectorised over points
and in the table's precision (float32, as SWIFT, unless float64 is asked for):

- u <= 0 or P <= 0: rho_sph, with no search (:attr:`Flag.INPUT_EDGE`).
- The search range is one decade either side of rho_ref (ln rho_ref +- ln 10), as table rows from
  ``find_value_in_monot_incr_array``. At each density cell (rows i and i + 1), ln P is interpolated
  along each row in ln u with the cell weights, the fall-back to the lowest-T values and the
  non-positive-P rule of ``SESAME_pressure_from_internal_energy`` (which ends that direction of
  search); a root is where P(row) - P changes sign, interpolated linearly in ln P over ln rho. Also
  where the sign changes between the ends of two neighbouring cells (the row values are not exactly
  continuous), the row density is the root.
- First upward from rho_ref's cell (a root in that cell is returned at once), then downward, only as
  far below as the root above is above, keeping the root nearer rho_ref in ln rho (a root found
  at a row boundary downward replaces the upper one unconditionally, as SWIFT's code does).
- No root: rho_sph (:attr:`Flag.NO_ROOT`).

Where SWIFT's loops would read a density row that the table does not have (rho_ref below the first
density or at or above the last one, or a search range reaching past an end, so that the cell's
upper row is row num_rho), SWIFT reads past its array; eostool ends that direction of search there
and flags the point :attr:`Flag.BEYOND_TABLE`. SI units: P in Pa, u in J/kg, densities in kg/m^3.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from eostool.eos.base import Flag
from eostool.eos.bracket import clamp_cell, exp, log, swift_find, weight
from eostool.model import FloatArray


def _row_pressures(
    prep: Any, idx: np.ndarray, log_u: FloatArray
) -> tuple[FloatArray, FloatArray, np.ndarray]:
    """ln P along rows idx and idx + 1 at log_u (SWIFT's P_1_2 and P_3_4) and where a non-positive
    table P ends the search (the ``break`` of SWIFT's loops)."""
    _num_rho, num_T = prep.log_u.shape
    flat_u, flat_P = prep.log_u.ravel(), prep.P.ravel()
    real = prep.log_u.dtype.type
    i_1 = clamp_cell(swift_find(flat_u, idx * num_T, 1, num_T, log_u), num_T)
    i_2 = clamp_cell(swift_find(flat_u, (idx + 1) * num_T, 1, num_T, log_u), num_T)
    c_1, c_2 = idx * num_T + i_1, (idx + 1) * num_T + i_2
    w_1 = weight(log_u, flat_u[c_1], flat_u[c_1 + 1])
    w_2 = weight(log_u, flat_u[c_2], flat_u[c_2 + 1])
    P_1, P_2, P_3, P_4 = flat_P[c_1], flat_P[c_1 + 1], flat_P[c_2], flat_P[c_2 + 1]
    low = (idx > 0) & ((w_1 < 0) | (w_2 < 0) | (P_1 > P_2) | (P_3 > P_4))
    w_1 = np.where(low, real(0), w_1)
    w_2 = np.where(low, real(0), w_2)
    corners = [P_1, P_2, P_3, P_4]
    non_pos = sum((c <= 0).astype(int) for c in corners)
    stop = (non_pos > 0) & ((non_pos > 2) | (prep.P_tiny == 0) | (w_1 < 0) | (w_2 < 0))
    tiny = real(prep.P_tiny)
    with np.errstate(divide="ignore", invalid="ignore"):
        L = [log(np.where(c <= 0, tiny, c)) for c in corners]
    one = real(1)
    return (one - w_1) * L[0] + w_1 * L[1], (one - w_2) * L[2] + w_2 * L[3], stop


def _inside(idx: np.ndarray, num_rho: int) -> np.ndarray:
    return (idx >= 0) & (idx <= num_rho - 2)


def _upward(
    prep: Any, P: FloatArray, log_u: FloatArray, log_P: FloatArray, ref: np.ndarray, top: np.ndarray
) -> Any:
    """SWIFT's first loop. Returns (closest_root, returned_at_once, beyond)."""
    num_rho = prep.log_rho.size
    real = prep.log_rho.dtype.type
    root = np.full(P.size, real(-1))
    at_once = np.zeros(P.size, dtype=bool)
    beyond = np.zeros(P.size, dtype=bool)
    upper = np.zeros(P.size, dtype=prep.log_rho.dtype)
    idx = ref.copy()
    live = np.flatnonzero(idx <= top)
    while live.size:
        out = ~_inside(idx[live], num_rho)
        beyond[live[out]] = True
        live = live[~out]
        i = idx[live]
        P_12, P_34, stop = _row_pressures(prep, i, log_u[live])
        live, i, P_12, P_34 = live[~stop], i[~stop], P_12[~stop], P_34[~stop]
        target = P[live]
        lower = exp(P_12)
        seam = (i != ref[live]) & ((lower - target) * (upper[live] - target) <= 0)
        root[live[seam]] = exp(prep.log_rho[i[seam]])
        keep = ~seam
        live, i, P_12, P_34, lower, target = (a[keep] for a in (live, i, P_12, P_34, lower, target))
        upper[live] = hi = exp(P_34)
        crossing = (lower - target) * (hi - target) <= 0
        c = live[crossing]
        ic = i[crossing]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (log_P[c] - P_12[crossing]) / (P_34[crossing] - P_12[crossing])
        root[c] = exp(prep.log_rho[ic] + t * (prep.log_rho[ic + 1] - prep.log_rho[ic]))
        at_once[c] = ic == ref[c]
        live = live[~crossing]
        idx[live] += 1
        live = live[idx[live] <= top[live]]
    return root, at_once, beyond


def _nearer(below: FloatArray, above: FloatArray, log_ref: FloatArray) -> FloatArray:
    """SWIFT's choice between the root below and the one above: the one nearer rho_ref in ln rho
    (the lower one only when strictly nearer)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        nearer = np.abs(log(below) - log_ref) < np.abs(log(above) - log_ref)
    return np.where(nearer, below, above)


def _downward(
    prep: Any,
    P: FloatArray,
    log_u: FloatArray,
    log_P: FloatArray,
    log_ref: FloatArray,
    ref: Any,
    bottom: Any,
    root: Any,
) -> Any:
    """SWIFT's second loop, updating ``root`` (closest_root) in place. Returns where it went beyond
    the table."""
    num_rho = prep.log_rho.size
    beyond = np.zeros(P.size, dtype=bool)
    lower = np.zeros(P.size, dtype=prep.log_rho.dtype)
    idx = ref.copy()
    live = np.flatnonzero(idx >= bottom)
    while live.size:
        out = ~_inside(idx[live], num_rho)
        beyond[live[out]] = True
        live = live[~out]
        i = idx[live]
        P_12, P_34, stop = _row_pressures(prep, i, log_u[live])
        live, i, P_12, P_34 = live[~stop], i[~stop], P_12[~stop], P_34[~stop]
        target = P[live]
        hi = exp(P_34)
        seam = (i != ref[live]) & ((lower[live] - target) * (hi - target) <= 0)
        root[live[seam]] = exp(prep.log_rho[i[seam] + 1])
        keep = ~seam
        live, i, P_12, P_34, hi, target = (a[keep] for a in (live, i, P_12, P_34, hi, target))
        lower[live] = lo = exp(P_12)
        crossing = (lo - target) * (hi - target) <= 0
        c, ic = live[crossing], i[crossing]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (log_P[c] - P_12[crossing]) / (P_34[crossing] - P_12[crossing])
        below = exp(prep.log_rho[ic] + t * (prep.log_rho[ic + 1] - prep.log_rho[ic]))
        root[c] = np.where(root[c] > 0, _nearer(below, root[c], log_ref[c]), below)
        live = live[~crossing]
        idx[live] -= 1
        live = live[idx[live] >= bottom[live]]
    return beyond


def sesame_density_search(
    prep: Any, P: FloatArray, u: FloatArray, rho_ref: FloatArray, rho_sph: FloatArray
) -> tuple[FloatArray, np.ndarray]:
    """rho (kg/m^3) with P(rho, u) = P (Pa) on the prepared table ``prep`` (see
    :func:`eostool.eos.sesame.prepare_table`), searched from rho_ref as SWIFT does, and the flags
    per point (1-D float64 inputs of one size). Computes in the table's precision; returns float64."""
    real = prep.log_rho.dtype.type
    num_rho = prep.log_rho.size
    P_, u_, ref_, sph = (np.asarray(v, dtype=np.float64).astype(real) for v in (P, u, rho_ref, rho_sph))
    flags = np.zeros(P_.size, dtype=np.int64)
    edge = (u_ <= 0) | (P_ <= 0)
    flags[edge] = int(Flag.INPUT_EDGE)
    result = sph.astype(np.float64)
    go = np.flatnonzero(~edge)
    P_, u_, ref_ = P_[go], u_[go], ref_[go]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        log_u, log_P, log_ref = log(u_), log(P_), log(ref_)
        decade = log(np.array([10.0], dtype=real))[0]
        find = lambda x: swift_find(prep.log_rho, 0, 1, num_rho, x)  # noqa: E731
        ref = find(log_ref)
        top = np.minimum(find(log_ref + decade), num_rho - 1)
        bottom = np.maximum(find(log_ref - decade), 0)
        root, at_once, beyond_up = _upward(prep, P_, log_u, log_P, ref, top)
        found_above = root > 0
        # only as far below as the root above is above: SWIFT's new log_rho_min, unclamped
        mirror = log_ref - (log(np.where(found_above, root, real(1))) - log_ref)
        bottom = np.where(found_above, find(mirror), bottom)
        rest = ~at_once
        beyond_down = np.zeros(go.size, dtype=bool)
        r = np.flatnonzero(rest)
        sub_root = root[r]
        beyond_down[r] = _downward(prep, P_[r], log_u[r], log_P[r], log_ref[r], ref[r], bottom[r], sub_root)
        root[r] = sub_root
    ok = (root > 0) | at_once  # a root in rho_ref's cell is returned as it is, NaN included
    result[go[ok]] = root[ok].astype(np.float64)
    flags[go[~ok]] |= int(Flag.NO_ROOT)
    flags[go[beyond_up | beyond_down]] |= int(Flag.BEYOND_TABLE)
    return result, flags
