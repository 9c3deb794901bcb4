"""Compiled (numba) (rho, u) look-ups of SESAME-style tables: P, c, T and s, one loop over the points.

They repeat the numpy path of :class:`eostool.eos.sesame.Sesame` operation for operation (SWIFT's
``sesame.h`` rules as it implements them: cells, weights, the lowest-T fall-back, non-positive
corners, c_tiny, u <= 0 -> 0, edge extrapolation), in the table's precision: every constant is of
the table's float type, so float32 tables compute in float32 as SWIFT's C does, and log and exp are
the float64 functions rounded to it, as :mod:`eostool.eos.bracket` does. The cells come from
:mod:`eostool.eos.kernels.search` (the same cells as SWIFT's bisection). The kernels take float64
inputs, round them to the precision and write float64 outputs; they let go of the GIL.
"""

from __future__ import annotations

import math
import threading
from typing import Any, NamedTuple

import numba
import numpy as np

from eostool.eos.bracket import log
from eostool.eos.kernels.search import RowIndex, find_cell


class Tables(NamedTuple):
    """A prepared table as the kernels read it (all of one float type; flags uint8)."""

    log_rho: Any  # (1, num_rho): the density grid as a one-row table
    rho_monotone: Any
    rho_low: Any
    rho_scale: Any
    rho_top: Any
    rho_start: Any
    log_u: Any  # (num_rho, num_T)
    u_monotone: Any
    u_low: Any
    u_scale: Any
    u_top: Any
    u_start: Any
    log_T: Any  # (num_T,)
    log_P: Any  # (num_rho, num_T)
    P_falls: Any  # (num_rho, num_T - 1): P[i, j] > P[i, j + 1]
    P_nonpositive: Any  # (num_rho, num_T), or (1, 1) zeros when none is left
    any_P_nonpositive: bool
    log_c: Any  # ln c with c_tiny for non-positive c
    c_nonpositive: Any  # (num_rho, num_T), or (1, 1) zeros when none
    any_c_nonpositive: bool
    c_tiny: Any
    log_s: Any


def tables(prepared: Any, log_c: np.ndarray) -> Tables:
    """The kernels' view of a :class:`~eostool.eos.sesame.PreparedTable`; ``log_c`` is ln c with
    c_tiny for the non-positive values (as the numpy path holds it)."""
    real = prepared.log_u.dtype.type
    rho = RowIndex(prepared.log_rho[None, :], buckets_per_node=2)
    u = RowIndex(prepared.log_u)
    P, c = prepared.P, prepared.c
    P_nonpositive, c_nonpositive = (P <= 0).astype(np.uint8), (c <= 0).astype(np.uint8)
    none = np.zeros((1, 1), dtype=np.uint8)
    return Tables(
        *rho.arrays(),
        *u.arrays(),
        np.ascontiguousarray(prepared.log_T),
        np.ascontiguousarray(prepared.log_P),
        np.ascontiguousarray(P[:, :-1] > P[:, 1:]).astype(np.uint8),
        P_nonpositive if P_nonpositive.any() else none,
        bool(P_nonpositive.any()),
        np.ascontiguousarray(log_c),
        c_nonpositive if c_nonpositive.any() else none,
        bool(c_nonpositive.any()),
        real(prepared.c_tiny),
        np.ascontiguousarray(prepared.log_s),
    )


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _log(x):
    """ln x in x's type: the float64 log, rounded to float32 for float32 x."""
    return type(x)(math.log(np.float64(x)))


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _exp(x):
    return type(x)(math.exp(np.float64(x)))


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _weight(x, low, high):
    """SWIFT's (x - low) / (high - low), 1 where high == low."""
    if high != low:
        return (x - low) / (high - low)
    return type(x)(1.0)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _locate(t, rho, u):
    """(log_rho, i_rho, w_rho, i_u_1, w_u_1, i_u_2, w_u_2) of one (rho, u) point, as Sesame._locate."""
    log_rho = _log(rho)
    log_u = _log(u)
    i_rho = find_cell(t.log_rho, 0, log_rho, t.rho_monotone, t.rho_low, t.rho_scale, t.rho_top, t.rho_start)
    w_rho = _weight(log_rho, t.log_rho[0, i_rho], t.log_rho[0, i_rho + 1])
    i_1 = find_cell(t.log_u, i_rho, log_u, t.u_monotone, t.u_low, t.u_scale, t.u_top, t.u_start)
    i_2 = find_cell(t.log_u, i_rho + 1, log_u, t.u_monotone, t.u_low, t.u_scale, t.u_top, t.u_start)
    w_1 = _weight(log_u, t.log_u[i_rho, i_1], t.log_u[i_rho, i_1 + 1])
    w_2 = _weight(log_u, t.log_u[i_rho + 1, i_2], t.log_u[i_rho + 1, i_2 + 1])
    return log_rho, i_rho, w_rho, i_1, w_1, i_2, w_2


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _bilinear(one, a, w_1, w_2, v_1, v_2, v_3, v_4):
    """SWIFT's (1 - a)((1 - b1) v1 + b1 v2) + a((1 - b2) v3 + b2 v4), as Sesame._bilinear rounds it."""
    lower = (one - w_1) * v_1 + w_1 * v_2
    upper = (one - w_2) * v_3 + w_2 * v_4
    return (one - a) * lower + a * upper


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _P_fire(t, i_rho, i_1, w_1, i_2, w_2):
    """Whether P's lowest-T fall-back fires (away from the first density cell)."""
    falls = t.P_falls[i_rho, i_1] != 0 or t.P_falls[i_rho + 1, i_2] != 0
    return i_rho > 0 and (w_1 < 0 or w_2 < 0 or falls)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def pressure(t, rho, u, out):
    """P(rho, u) (Pa) of every point into ``out`` (float64)."""
    real = t.log_u.dtype.type
    one = real(1.0)
    zero = real(0.0)
    for k in range(rho.size):
        r = real(rho[k])
        e = real(u[k])
        _, i_rho, a, i_1, w_1, i_2, w_2 = _locate(t, r, e)
        if _P_fire(t, i_rho, i_1, w_1, i_2, w_2):
            w_1 = zero
            w_2 = zero
        L = t.log_P
        value = _exp(
            _bilinear(
                one, a, w_1, w_2, L[i_rho, i_1], L[i_rho, i_1 + 1], L[i_rho + 1, i_2], L[i_rho + 1, i_2 + 1]
            )
        )
        if t.any_P_nonpositive:
            F = t.P_nonpositive
            if F[i_rho, i_1] | F[i_rho, i_1 + 1] | F[i_rho + 1, i_2] | F[i_rho + 1, i_2 + 1]:
                value = zero
        if e <= zero:
            value = zero
        out[k] = value


@numba.njit(nogil=True, cache=True, error_model="numpy")
def entropy(t, rho, u, out):
    """s(rho, u) (J/K/kg): ln s with P's cells and weights (fall-back included)."""
    real = t.log_u.dtype.type
    one = real(1.0)
    zero = real(0.0)
    for k in range(rho.size):
        r = real(rho[k])
        e = real(u[k])
        _, i_rho, a, i_1, w_1, i_2, w_2 = _locate(t, r, e)
        if _P_fire(t, i_rho, i_1, w_1, i_2, w_2):
            w_1 = zero
            w_2 = zero
        L = t.log_s
        value = _exp(
            _bilinear(
                one, a, w_1, w_2, L[i_rho, i_1], L[i_rho, i_1 + 1], L[i_rho + 1, i_2], L[i_rho + 1, i_2 + 1]
            )
        )
        if e <= zero:
            value = zero
        out[k] = value


@numba.njit(nogil=True, cache=True, error_model="numpy")
def sound_speed(t, rho, u, out):
    """c(rho, u) (m/s): SWIFT's c_tiny rules for non-positive corners, then ln c with the fall-back
    decided on the ln c values."""
    real = t.log_u.dtype.type
    one = real(1.0)
    zero = real(0.0)
    for k in range(rho.size):
        r = real(rho[k])
        e = real(u[k])
        _, i_rho, a, i_1, w_1, i_2, w_2 = _locate(t, r, e)
        L = t.log_c
        c_1, c_2 = L[i_rho, i_1], L[i_rho, i_1 + 1]
        c_3, c_4 = L[i_rho + 1, i_2], L[i_rho + 1, i_2 + 1]
        to_tiny = False
        if t.any_c_nonpositive:
            F = t.c_nonpositive
            count = F[i_rho, i_1] + F[i_rho, i_1 + 1] + F[i_rho + 1, i_2] + F[i_rho + 1, i_2 + 1]
            extrapolating = a < 0 or w_1 < 0 or w_2 < 0
            to_tiny = count > 2 or (count > 0 and extrapolating)
        if i_rho > 0 and (w_1 < 0 or w_2 < 0 or c_1 > c_2 or c_3 > c_4):
            w_1 = zero
            w_2 = zero
        value = _exp(_bilinear(one, a, w_1, w_2, c_1, c_2, c_3, c_4))
        if to_tiny:
            value = t.c_tiny
        if e <= zero:
            value = zero
        out[k] = value


@numba.njit(nogil=True, cache=True, error_model="numpy")
def temperature(t, rho, u, out):
    """T(rho, u) (K): ln T along each row's u cell, then the line through the two rows' (ln rho,
    ln T) points met at ln rho, as SWIFT writes it."""
    real = t.log_u.dtype.type
    zero = real(0.0)
    T = t.log_T
    for k in range(rho.size):
        r = real(rho[k])
        e = real(u[k])
        log_rho, i_rho, _, i_1, w_1, i_2, w_2 = _locate(t, r, e)
        log_T_1 = (T[i_1 + 1] - T[i_1]) * w_1 + T[i_1]
        log_T_2 = (T[i_2 + 1] - T[i_2]) * w_2 + T[i_2]
        log_rho_1 = t.log_rho[0, i_rho]
        slope = (log_rho_1 - t.log_rho[0, i_rho + 1]) / (log_T_1 - log_T_2)
        intercept = log_rho_1 - slope * log_T_1
        log_T = (log_rho - intercept) / slope
        if log_T_1 == log_T_2:
            log_T = log_T_1
        value = _exp(log_T)
        if e <= zero:
            value = zero
        out[k] = value


KERNELS = {"pressure": pressure, "sound_speed": sound_speed, "temperature": temperature, "entropy": entropy}
_LOCK = threading.Lock()


def tables_of(eos: Any) -> Tables:
    """The kernels' tables of a :class:`~eostool.eos.sesame.Sesame`, built once and kept on it."""
    found = eos.__dict__.get("_kernel_tables")
    if found is None:
        with _LOCK:
            found = eos.__dict__.get("_kernel_tables")
            if found is None:
                prep = eos.prepared
                c = prep.c
                with np.errstate(divide="ignore", invalid="ignore"):
                    log_c = log(np.where(c <= 0, c.dtype.type(prep.c_tiny), c))
                found = eos.__dict__["_kernel_tables"] = tables(prep, log_c)
    return found


def evaluate(eos: Any, name: str, rho: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The look-up ``name`` (``pressure``, ``sound_speed``, ``temperature`` or ``entropy``) of a
    :class:`~eostool.eos.sesame.Sesame` at float64 (rho, u) arrays of one shape: a float64 array."""
    shape = np.shape(rho)
    rho_flat = np.ascontiguousarray(rho, dtype=np.float64).reshape(-1)
    u_flat = np.ascontiguousarray(u, dtype=np.float64).reshape(-1)
    out = np.empty(rho_flat.size, dtype=np.float64)
    KERNELS[name](tables_of(eos), rho_flat, u_flat, out)
    return out.reshape(shape)
