"""Compiled (numba) companions of the (rho, u) look-ups of SESAME-style tables: the look-up's flags
and the partial derivatives of its interpolant, each in one pass over the points.

They locate a block of points with the forward kernels' own code (:mod:`eostool.eos.kernels.sesame`)
and then repeat, operation for operation, the numpy paths :meth:`eostool.eos.sesame.Sesame._flags`
and :func:`eostool.eos.derivatives.sesame_partials`: the cell arithmetic in the table's precision,
the derivatives in float64 from the table's values, as those do (tests/test_kernels_state.py checks
them bit for bit).
"""

from __future__ import annotations

import threading
from typing import Any, NamedTuple

import numba
import numpy as np

from eostool.eos.base import Flag
from eostool.eos.kernels.search import frozen
from eostool.eos.kernels.sesame import BLOCK, _locate, _P_block, _scratch, _T_block, tables_of

_RHO_BELOW, _RHO_ABOVE = int(Flag.RHO_BELOW), int(Flag.RHO_ABOVE)
_Y_BELOW, _Y_ABOVE = int(Flag.Y_BELOW), int(Flag.Y_ABOVE)
_FALLBACK, _FLOOR = int(Flag.LOWEST_T_FALLBACK), int(Flag.FLOOR)


class Trust(NamedTuple):
    """The trust flags of a table's nodes as the flags kernel reads them."""

    node_flags: Any  # (num_rho, num_T) int32 Flag bits, or (1, 1) zeros when every node is trusted
    any_flags: bool


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _falls_back(falls, i, i_1, i_2, w_1, w_2):
    """SWIFT's lowest-T fall-back of P's weights (away from the first density cell)."""
    return i > 0 and (w_1 < 0 or w_2 < 0 or falls[i, i_1] != 0 or falls[i + 1, i_2] != 0)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _maximum(a, b):
    """numpy's maximum: NaN where either is NaN."""
    if a != a or b != b:
        return a + b
    return a if a >= b else b


@numba.njit(nogil=True, cache=True, error_model="numpy")
def flags(t, trust, rho, u, out):
    """The Flag bits of the (rho, u) look-ups of every point into ``out`` (int64)."""
    real = t.log_u.dtype.type
    zero = real(0.0)
    one = real(1.0)
    grid, log_u, falls = t.log_rho, t.log_u, t.P_falls
    last_rho, last_T = grid.shape[1] - 1, log_u.shape[1] - 1
    nodes, check = trust.node_flags, trust.any_flags
    c = _scratch(t.c_tiny)
    u_of, log_rho_of, log_u_of, i_rho, w_rho = c.u, c.log_rho, c.log_u, c.i_rho, c.w_rho
    i_1_of, w_1_of, i_2_of, w_2_of = c.i_1, c.w_1, c.i_2, c.w_2
    for start in range(0, rho.size, BLOCK):
        count = min(BLOCK, rho.size - start)
        _locate(t, rho, u, start, count, c)
        for k in range(count):
            i, i_1, i_2 = i_rho[k], i_1_of[k], i_2_of[k]
            a, w_1, w_2 = w_rho[k], w_1_of[k], w_2_of[k]
            x, y = log_rho_of[k], log_u_of[k]
            bits = 0
            if x < grid[0, 0]:
                bits |= _RHO_BELOW
            if x > grid[0, last_rho]:
                bits |= _RHO_ABOVE
            if u_of[k] <= zero:
                out[start + k] = bits | _FLOOR
                continue
            if y < log_u[i, 0] or y < log_u[i + 1, 0]:
                bits |= _Y_BELOW
            if y > log_u[i, last_T] or y > log_u[i + 1, last_T]:
                bits |= _Y_ABOVE
            fire = _falls_back(falls, i, i_1, i_2, w_1, w_2)
            if fire:
                bits |= _FALLBACK
            if check:  # a corner read by P (after the fall-back) or T (without it) with non-zero weight
                p_1 = zero if fire else w_1
                p_2 = zero if fire else w_2
                if (one - a) * _maximum(abs(one - p_1), abs(one - w_1)) != zero:
                    bits |= nodes[i, i_1]
                if (one - a) * w_1 != zero:
                    bits |= nodes[i, i_1 + 1]
                if a * _maximum(abs(one - p_2), abs(one - w_2)) != zero:
                    bits |= nodes[i + 1, i_2]
                if a * w_2 != zero:
                    bits |= nodes[i + 1, i_2 + 1]
            out[start + k] = bits


@numba.njit(nogil=True, cache=True, error_model="numpy")
def partials(t, rho, u, with_T, P, P_rho, P_u, T, T_rho, T_u):
    """P (Pa), rho (dP/drho)_u and u (dP/du)_rho (Pa) of the look-up's interpolant inside its cell,
    and with ``with_T`` T (K), rho (dT/drho)_u and u (dT/du)_rho (K): float64 arrays; NaN for u <= 0."""
    real = t.log_u.dtype.type
    zero = real(0.0)
    nan = np.nan
    grid, log_u, log_P, log_T, falls = t.log_rho, t.log_u, t.log_P, t.log_T, t.P_falls
    c = _scratch(t.c_tiny)
    u_of, i_rho, w_rho = c.u, c.i_rho, c.w_rho
    i_1_of, w_1_of, i_2_of, w_2_of = c.i_1, c.w_1, c.i_2, c.w_2
    for start in range(0, rho.size, BLOCK):
        count = min(BLOCK, rho.size - start)
        _locate(t, rho, u, start, count, c)
        _P_block(t, log_P, True, c, start, count, P)
        if with_T:
            _T_block(t, c, start, count, T)
        for k in range(count):
            n = start + k
            if u_of[k] <= zero:
                P[n] = P_rho[n] = P_u[n] = nan
                if with_T:
                    T[n] = T_rho[n] = T_u[n] = nan
                continue
            i, i_1, i_2 = i_rho[k], i_1_of[k], i_2_of[k]
            w_1, w_2 = w_1_of[k], w_2_of[k]
            fire = _falls_back(falls, i, i_1, i_2, w_1, w_2)
            a = np.float64(w_rho[k])
            d_log_rho = np.float64(grid[0, i + 1]) - np.float64(grid[0, i])
            # d(weight)/d(ln u) in each row: 0 where SWIFT's duplicate rule fixes the weight
            span_1 = np.float64(log_u[i, i_1 + 1]) - np.float64(log_u[i, i_1])
            span_2 = np.float64(log_u[i + 1, i_2 + 1]) - np.float64(log_u[i + 1, i_2])
            dw_1 = 1.0 / span_1 if span_1 > 0 else 0.0
            dw_2 = 1.0 / span_2 if span_2 > 0 else 0.0
            p_1, q_1 = log_P[i, i_1], log_P[i, i_1 + 1]
            p_2, q_2 = log_P[i + 1, i_2], log_P[i + 1, i_2 + 1]
            v_1 = 0.0 if fire else np.float64(w_1)
            v_2 = 0.0 if fire else np.float64(w_2)
            lower = (1 - v_1) * np.float64(p_1) + v_1 * np.float64(q_1)
            upper = (1 - v_2) * np.float64(p_2) + v_2 * np.float64(q_2)
            pressure = P[n]
            P_rho[n] = pressure * ((upper - lower) / d_log_rho)
            # the steps along T in the table's precision, as the numpy path takes them
            slope = (1 - a) * np.float64(q_1 - p_1) * dw_1 + a * np.float64(q_2 - p_2) * dw_2
            P_u[n] = pressure * (0.0 if fire else slope)
            if with_T:
                low_1, low_2 = np.float64(log_T[i_1]), np.float64(log_T[i_2])
                dT_1 = np.float64(log_T[i_1 + 1]) - low_1
                dT_2 = np.float64(log_T[i_2 + 1]) - low_2
                log_T_1 = low_1 + np.float64(w_1) * dT_1
                log_T_2 = low_2 + np.float64(w_2) * dT_2
                temperature = T[n]
                T_rho[n] = temperature * ((log_T_2 - log_T_1) / d_log_rho)
                T_u[n] = temperature * ((1 - a) * dT_1 * dw_1 + a * dT_2 * dw_2)


_LOCK = threading.Lock()


def trust_of(eos: Any) -> Trust:
    """The kernels' trust flags of a :class:`~eostool.eos.sesame.Sesame`, built once and kept on it."""
    found = eos.__dict__.get("_kernel_trust")
    if found is not None and found.node_flags.flags.writeable:  # unpickled (a Dask worker's copy)
        found = eos.__dict__["_kernel_trust"] = Trust(frozen(found.node_flags, np.int32), found.any_flags)
    if found is None:
        with _LOCK:
            found = eos.__dict__.get("_kernel_trust")
            if found is None:
                node_flags = eos._trust_flags
                if node_flags is None:
                    found = Trust(frozen(np.zeros((1, 1)), np.int32), False)
                else:
                    shape = (eos.prepared.rho.size, eos.num_T)
                    found = Trust(frozen(node_flags.reshape(shape), np.int32), True)
                eos.__dict__["_kernel_trust"] = found
    return found


def _flat(values: Any) -> np.ndarray:
    return frozen(np.reshape(values, -1), np.float64)


def flags_of(eos: Any, rho: np.ndarray, u: np.ndarray) -> np.ndarray:
    """:meth:`~eostool.eos.sesame.Sesame.flags` at float64 (rho, u) arrays of one shape (int64)."""
    rho_flat, u_flat = _flat(rho), _flat(u)
    out = np.empty(rho_flat.size, dtype=np.int64)
    flags(tables_of(eos), trust_of(eos), rho_flat, u_flat, out)
    return out.reshape(np.shape(rho))


def partials_of(eos: Any, rho: np.ndarray, u: np.ndarray, with_T: bool) -> tuple[np.ndarray, ...]:
    """:func:`~eostool.eos.derivatives.sesame_partials`' arrays at float64 (rho, u) arrays of one
    shape: P, rho dP/drho, u dP/du and, ``with_T``, T, rho dT/drho, u dT/du."""
    rho_flat, u_flat = _flat(rho), _flat(u)
    n = rho_flat.size
    outs = [np.empty(n) for _ in range(6 if with_T else 3)]
    spare = np.empty(0)
    T_outs = outs[3:] if with_T else [spare, spare, spare]
    partials(tables_of(eos), rho_flat, u_flat, with_T, *outs[:3], *T_outs)
    return tuple(o.reshape(np.shape(rho)) for o in outs)
