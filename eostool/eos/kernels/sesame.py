"""Compiled (numba) look-ups of SESAME-style tables: P, c, T and s from (rho, u), u from (rho, s)
and P, u, s from (rho, T), in one pass over the points (read the two inputs, write the result), a
block of 64 points at a time.

They repeat the numpy path of :class:`eostool.eos.sesame.Sesame` operation for operation (SWIFT's
``sesame.h`` rules as it implements them: cells, weights, the lowest-T fall-back, non-positive
corners, c_tiny, u <= 0 -> 0, edge extrapolation), in the table's precision: every constant is of
the table's float type, so float32 tables compute in float32 as SWIFT's C does, and log and exp are
the float64 functions rounded to it, as :mod:`eostool.eos.bracket` does (in float32 through
:mod:`eostool.eos.kernels.exact32`, the same bits). The cells come from
:mod:`eostool.eos.kernels.search` (the same cells as SWIFT's bisection). Each stage (logs, density
cell, u buckets, u cells, corners, exp) runs over the whole block: the table reads of 64 points are
then in flight together instead of one after the other, and the logs and exps vectorise. The
kernels take float64 inputs, round them to the precision and write float64 outputs; they let go of
the GIL, so :mod:`eostool.eos.parallel`'s threads run them on every core.
"""

from __future__ import annotations

import threading
from typing import Any, NamedTuple

import numba
import numpy as np

from eostool.eos.bracket import log
from eostool.eos.kernels.exact32 import exp as _exp
from eostool.eos.kernels.exact32 import log as _log
from eostool.eos.kernels.search import RowIndex, bucket_nodes, cell_in, find_cell, frozen

#: Points located at a time: each stage of the search runs over a block, so that its reads of
#: the tables (independent from point to point) overlap instead of waiting one after the other.
BLOCK = 64
#: Buckets of the density grid's index (its spacing varies by 1000x on ANEOS tables).
GRID_BUCKETS = 1 << 15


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
    T_grid: Any  # (1, num_T): the temperature grid as a one-row table, and its index
    T_monotone: Any
    T_low: Any
    T_scale: Any
    T_top: Any
    T_start: Any
    log_P: Any  # (num_rho, num_T)
    P_falls: Any  # (num_rho, num_T - 1): P[i, j] > P[i, j + 1]
    P_nonpositive: Any  # (num_rho, num_T), or (1, 1) zeros when none is left
    any_P_nonpositive: bool
    log_c: Any  # ln c with c_tiny for non-positive c
    c_nonpositive: Any  # (num_rho, num_T), or (1, 1) zeros when none
    any_c_nonpositive: bool
    c_tiny: Any
    log_s: Any
    s_monotone: Any  # the index of the ln s rows (u from (rho, s))
    s_low: Any
    s_scale: Any
    s_top: Any
    s_start: Any


def tables(prepared: Any, log_c: np.ndarray) -> Tables:
    """The kernels' view of a :class:`~eostool.eos.sesame.PreparedTable`; ``log_c`` is ln c with
    c_tiny for the non-positive values (as the numpy path holds it)."""
    real = prepared.log_u.dtype.type
    rho = RowIndex(prepared.log_rho[None, :], buckets=GRID_BUCKETS)
    u = RowIndex(prepared.log_u)
    T = RowIndex(prepared.log_T[None, :], buckets=GRID_BUCKETS)
    s = RowIndex(prepared.log_s)
    P, c = prepared.P, prepared.c
    P_nonpositive, c_nonpositive = frozen(P <= 0, np.uint8), frozen(c <= 0, np.uint8)
    none = frozen(np.zeros((1, 1)), np.uint8)
    return Tables(
        *rho.arrays(),
        *u.arrays(),
        frozen(prepared.log_T),
        *T.arrays(),
        frozen(prepared.log_P),
        frozen(P[:, :-1] > P[:, 1:], np.uint8),
        P_nonpositive if P_nonpositive.any() else none,
        bool(P_nonpositive.any()),
        frozen(log_c),
        c_nonpositive if c_nonpositive.any() else none,
        bool(c_nonpositive.any()),
        real(prepared.c_tiny),
        *s.arrays(),
    )


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _weight(x, low, high):
    """SWIFT's (x - low) / (high - low), 1 where high == low."""
    if high != low:
        return (x - low) / (high - low)
    return type(x)(1.0)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _bilinear(one, a, w_1, w_2, v_1, v_2, v_3, v_4):
    """SWIFT's (1 - a)((1 - b1) v1 + b1 v2) + a((1 - b2) v3 + b2 v4), as Sesame._bilinear rounds it."""
    lower = (one - w_1) * v_1 + w_1 * v_2
    upper = (one - w_2) * v_3 + w_2 * v_4
    return (one - a) * lower + a * upper


class Cells(NamedTuple):
    """One block's cells and weights (scratch arrays of BLOCK points), as Sesame._locate finds them."""

    u: Any  # u rounded to the precision (u <= 0 gives 0)
    log_rho: Any
    log_u: Any
    i_rho: Any
    w_rho: Any
    i_1: Any
    w_1: Any
    i_2: Any
    w_2: Any
    first_1: Any  # the bucket's nodes of each row (see eostool.eos.kernels.search)
    stop_1: Any
    first_2: Any
    stop_2: Any
    value: Any  # the ln of the result, then the result
    fix: Any  # what replaces the result: FIX_NONE, FIX_ZERO or FIX_TINY


#: What replaces a point's result after the exp: nothing, 0 (u <= 0, non-positive P corners), c_tiny.
FIX_NONE, FIX_ZERO, FIX_TINY = 0, 1, 2


@numba.njit(nogil=True, cache=True, error_model="numpy")
def _scratch(real):
    """Empty :class:`Cells` of BLOCK points in the float type of ``real``."""
    f = type(real)
    return Cells(
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, np.int64),
        np.empty(BLOCK, f),
        np.empty(BLOCK, np.int64),
        np.empty(BLOCK, f),
        np.empty(BLOCK, np.int64),
        np.empty(BLOCK, f),
        np.empty(BLOCK, np.int64),
        np.empty(BLOCK, np.int64),
        np.empty(BLOCK, np.int64),
        np.empty(BLOCK, np.int64),
        np.empty(BLOCK, f),
        np.empty(BLOCK, np.int64),
    )


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _locate(t, rho, u, start, count, c):
    """Cells and weights of the (rho, u) points start .. start + count into ``c``."""
    _locate_in(
        t, t.log_u, t.u_monotone, t.u_low, t.u_scale, t.u_top, t.u_start, rho, u, start, count, c, True
    )


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _density_index(t):
    """The density grid and its bucket index out of ``t`` (ln rho, monotone, low, scale, top, start:
    :func:`eostool.eos.kernels.search.find_cell`'s arguments), to unpack before a kernel's loops."""
    return t.log_rho, t.rho_monotone, t.rho_low, t.rho_scale, t.rho_top, t.rho_start


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _locate_in(t, log_u, monotone, low, scale, top, u_start, rho, u, start, count, c, density):
    """Cells and weights of the points start .. start + count into ``c``, in the rows ``log_u``
    (ln u, or ln s for u(rho, s)) with their index; the density's cell too with ``density``, else
    the one ``c`` holds (the same rho looked up again). Each stage runs over the whole block, so that
    its table reads, independent from point to point, are in flight together. (The tables are taken
    out of ``t`` and ``c`` before the loops: passing a tuple of arrays to a function inside a loop
    costs a reference count per array and per point.)"""
    real = t.log_u.dtype.type
    grid, rho_monotone, rho_low, rho_scale, rho_top, rho_start = _density_index(t)
    u_of, log_rho_of, log_u_of, i_rho, w_rho = c.u, c.log_rho, c.log_u, c.i_rho, c.w_rho
    i_1_of, w_1_of, i_2_of, w_2_of = c.i_1, c.w_1, c.i_2, c.w_2
    first_1, stop_1, first_2, stop_2 = c.first_1, c.stop_1, c.first_2, c.stop_2
    for k in range(count):  # the logs (a loop the compiler vectorises in float32: exact32)
        e = real(u[start + k])
        u_of[k] = e
        log_u_of[k] = _log(e)
    if density:
        for k in range(count):
            log_rho_of[k] = _log(real(rho[start + k]))
        for k in range(count):  # the density cell (a small grid, in cache)
            log_rho = log_rho_of[k]
            i = find_cell(grid, 0, log_rho, rho_monotone, rho_low, rho_scale, rho_top, rho_start)
            i_rho[k] = i
            w_rho[k] = _weight(log_rho, grid[0, i], grid[0, i + 1])
    for k in range(count):  # the u buckets of both rows
        i = i_rho[k]
        x = log_u_of[k]
        first_1[k], stop_1[k] = bucket_nodes(i, x, monotone, low, scale, top, u_start)
        first_2[k], stop_2[k] = bucket_nodes(i + 1, x, monotone, low, scale, top, u_start)
    for k in range(count):  # the u cells and weights
        i = i_rho[k]
        x = log_u_of[k]
        i_1 = cell_in(log_u, i, x, first_1[k], stop_1[k])
        i_2 = cell_in(log_u, i + 1, x, first_2[k], stop_2[k])
        i_1_of[k] = i_1
        i_2_of[k] = i_2
        w_1_of[k] = _weight(x, log_u[i, i_1], log_u[i, i_1 + 1])
        w_2_of[k] = _weight(x, log_u[i + 1, i_2], log_u[i + 1, i_2 + 1])


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _finish(c, zero, tiny, start, count, out):
    """exp of a block's values (a loop of its own, which the compiler vectorises in float32), then
    what replaces them (0 or ``tiny``), into ``out``."""
    value, fix = c.value, c.fix
    for k in range(count):
        value[k] = _exp(value[k])
    for k in range(count):
        v = value[k]
        if fix[k] == FIX_ZERO:
            v = zero
        elif fix[k] == FIX_TINY:
            v = tiny
        out[start + k] = v


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _P_block(t, L, check_nonpositive, c, start, count, out):
    """ln P (or ln s: ``L``) bilinear with P's weights and fall-back, exp'd, for a located block;
    SWIFT's non-positive corner rule (where P_tiny is 0) with ``check_nonpositive``, and 0 for u <= 0."""
    real = t.log_u.dtype.type
    zero = real(0.0)
    one = real(1.0)
    falls, F = t.P_falls, t.P_nonpositive
    check = check_nonpositive and t.any_P_nonpositive
    u_of, i_rho, w_rho, i_1_of, w_1_of, i_2_of, w_2_of = c.u, c.i_rho, c.w_rho, c.i_1, c.w_1, c.i_2, c.w_2
    value, fix = c.value, c.fix
    for k in range(count):
        i, i_1, i_2 = i_rho[k], i_1_of[k], i_2_of[k]
        w_1, w_2 = w_1_of[k], w_2_of[k]
        if i > 0 and (w_1 < 0 or w_2 < 0 or falls[i, i_1] != 0 or falls[i + 1, i_2] != 0):
            w_1 = zero
            w_2 = zero
        value[k] = _bilinear(
            one, w_rho[k], w_1, w_2, L[i, i_1], L[i, i_1 + 1], L[i + 1, i_2], L[i + 1, i_2 + 1]
        )
        zeroed = check and (F[i, i_1] | F[i, i_1 + 1] | F[i + 1, i_2] | F[i + 1, i_2 + 1]) != 0
        fix[k] = FIX_ZERO if zeroed or u_of[k] <= zero else FIX_NONE
    _finish(c, zero, zero, start, count, out)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def pressure(t, rho, u, out):
    """P(rho, u) (Pa) of every point into ``out`` (float64)."""
    c = _scratch(t.c_tiny)
    for start in range(0, rho.size, BLOCK):
        count = min(BLOCK, rho.size - start)
        _locate(t, rho, u, start, count, c)
        _P_block(t, t.log_P, True, c, start, count, out)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def entropy(t, rho, u, out):
    """s(rho, u) (J/K/kg): ln s with P's cells and weights (fall-back included)."""
    c = _scratch(t.c_tiny)
    for start in range(0, rho.size, BLOCK):
        count = min(BLOCK, rho.size - start)
        _locate(t, rho, u, start, count, c)
        _P_block(t, t.log_s, False, c, start, count, out)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _c_block(t, c, start, count, out):
    """c of a located block: SWIFT's c_tiny rules, then ln c with the fall-back decided on the ln c
    values; 0 for u <= 0."""
    real = t.log_u.dtype.type
    zero = real(0.0)
    one = real(1.0)
    L, F, check = t.log_c, t.c_nonpositive, t.any_c_nonpositive
    u_of, i_rho, w_rho, i_1_of, w_1_of, i_2_of, w_2_of = c.u, c.i_rho, c.w_rho, c.i_1, c.w_1, c.i_2, c.w_2
    value, fix = c.value, c.fix
    for k in range(count):
        i, i_1, i_2 = i_rho[k], i_1_of[k], i_2_of[k]
        a, w_1, w_2 = w_rho[k], w_1_of[k], w_2_of[k]
        c_1, c_2 = L[i, i_1], L[i, i_1 + 1]
        c_3, c_4 = L[i + 1, i_2], L[i + 1, i_2 + 1]
        to_tiny = False
        if check:
            nonpositive = F[i, i_1] + F[i, i_1 + 1] + F[i + 1, i_2] + F[i + 1, i_2 + 1]
            extrapolating = a < 0 or w_1 < 0 or w_2 < 0
            to_tiny = nonpositive > 2 or (nonpositive > 0 and extrapolating)
        if i > 0 and (w_1 < 0 or w_2 < 0 or c_1 > c_2 or c_3 > c_4):
            w_1 = zero
            w_2 = zero
        value[k] = _bilinear(one, a, w_1, w_2, c_1, c_2, c_3, c_4)
        fix[k] = FIX_ZERO if u_of[k] <= zero else (FIX_TINY if to_tiny else FIX_NONE)
    _finish(c, zero, t.c_tiny, start, count, out)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def sound_speed(t, rho, u, out):
    """c(rho, u) (m/s) of every point into ``out``."""
    c = _scratch(t.c_tiny)
    for start in range(0, rho.size, BLOCK):
        count = min(BLOCK, rho.size - start)
        _locate(t, rho, u, start, count, c)
        _c_block(t, c, start, count, out)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _T_block(t, c, start, count, out):
    """T of a located block: ln T along each row's u cell, then the line through the two rows'
    (ln rho, ln T) points met at ln rho, as SWIFT writes it; 0 for u <= 0."""
    real = t.log_u.dtype.type
    zero = real(0.0)
    T, grid = t.log_T, t.log_rho
    u_of, log_rho_of, i_rho, i_1_of, w_1_of, i_2_of, w_2_of = (
        c.u,
        c.log_rho,
        c.i_rho,
        c.i_1,
        c.w_1,
        c.i_2,
        c.w_2,
    )
    value, fix = c.value, c.fix
    for k in range(count):
        i, i_1, i_2 = i_rho[k], i_1_of[k], i_2_of[k]
        log_T_1 = (T[i_1 + 1] - T[i_1]) * w_1_of[k] + T[i_1]
        log_T_2 = (T[i_2 + 1] - T[i_2]) * w_2_of[k] + T[i_2]
        log_rho_1 = grid[0, i]
        slope = (log_rho_1 - grid[0, i + 1]) / (log_T_1 - log_T_2)
        intercept = log_rho_1 - slope * log_T_1
        log_T = (log_rho_of[k] - intercept) / slope
        if log_T_1 == log_T_2:
            log_T = log_T_1
        value[k] = log_T
        fix[k] = FIX_ZERO if u_of[k] <= zero else FIX_NONE
    _finish(c, zero, zero, start, count, out)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def temperature(t, rho, u, out):
    """T(rho, u) (K) of every point into ``out``."""
    c = _scratch(t.c_tiny)
    for start in range(0, rho.size, BLOCK):
        count = min(BLOCK, rho.size - start)
        _locate(t, rho, u, start, count, c)
        _T_block(t, c, start, count, out)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _u_of_s_block(t, rho, s, start, count, c, out):
    """u(rho, s) of the points start .. start + count: SWIFT's SESAME_internal_energy_from_entropy
    as Sesame._internal_energy_from_entropy computes it (the ln s cells of both rows, the lowest-T
    fall-back decided on the ln u values, ln u bilinear, exp'd; 0 for s <= 0)."""
    _locate_in(
        t, t.log_s, t.s_monotone, t.s_low, t.s_scale, t.s_top, t.s_start, rho, s, start, count, c, True
    )
    real = t.log_u.dtype.type
    zero = real(0.0)
    one = real(1.0)
    L = t.log_u
    s_of, i_rho, w_rho, i_1_of, w_1_of, i_2_of, w_2_of = c.u, c.i_rho, c.w_rho, c.i_1, c.w_1, c.i_2, c.w_2
    value, fix = c.value, c.fix
    for k in range(count):
        i, i_1, i_2 = i_rho[k], i_1_of[k], i_2_of[k]
        w_1, w_2 = w_1_of[k], w_2_of[k]
        u_1, u_2 = L[i, i_1], L[i, i_1 + 1]
        u_3, u_4 = L[i + 1, i_2], L[i + 1, i_2 + 1]
        if i > 0 and (w_1 < 0 or w_2 < 0 or u_1 > u_2 or u_3 > u_4):
            w_1 = zero
            w_2 = zero
        value[k] = _bilinear(one, w_rho[k], w_1, w_2, u_1, u_2, u_3, u_4)
        fix[k] = FIX_ZERO if s_of[k] <= zero else FIX_NONE
    _finish(c, zero, zero, start, count, out)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def internal_energy_from_entropy(t, rho, s, out):
    """u(rho, s) (J/kg) of every point into ``out``."""
    c = _scratch(t.c_tiny)
    for start in range(0, rho.size, BLOCK):
        count = min(BLOCK, rho.size - start)
        _u_of_s_block(t, rho, s, start, count, c, out)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _from_T_block(t, L, rho, T, start, count, c, out):
    """ln of a (rho, T) quantity ``L`` (ln P, ln u or ln s of the prepared table) bilinear in (ln rho,
    ln T) at the points start .. start + count, exp'd, as Sesame._from_temperature computes it (no
    fall-back; 0 for T <= 0)."""
    real = t.log_u.dtype.type
    zero = real(0.0)
    one = real(1.0)
    grid, rho_monotone, rho_low, rho_scale, rho_top, rho_start = _density_index(t)
    T_grid, T_monotone, T_low, T_scale, T_top, T_start = (
        t.T_grid,
        t.T_monotone,
        t.T_low,
        t.T_scale,
        t.T_top,
        t.T_start,
    )
    T_of, log_rho_of, log_T_of, i_rho, w_rho, i_T_of, w_T_of = (
        c.u,
        c.log_rho,
        c.log_u,
        c.i_rho,
        c.w_rho,
        c.i_1,
        c.w_1,
    )
    value, fix = c.value, c.fix
    for k in range(count):
        e = real(T[start + k])
        T_of[k] = e
        log_rho_of[k] = _log(real(rho[start + k]))
        log_T_of[k] = _log(e)
    for k in range(count):
        log_rho = log_rho_of[k]
        i = find_cell(grid, 0, log_rho, rho_monotone, rho_low, rho_scale, rho_top, rho_start)
        i_rho[k] = i
        w_rho[k] = _weight(log_rho, grid[0, i], grid[0, i + 1])
        log_T = log_T_of[k]
        j = find_cell(T_grid, 0, log_T, T_monotone, T_low, T_scale, T_top, T_start)
        i_T_of[k] = j
        w_T_of[k] = _weight(log_T, T_grid[0, j], T_grid[0, j + 1])
    for k in range(count):
        i, j, w = i_rho[k], i_T_of[k], w_T_of[k]
        value[k] = _bilinear(one, w_rho[k], w, w, L[i, j], L[i, j + 1], L[i + 1, j], L[i + 1, j + 1])
        fix[k] = FIX_ZERO if T_of[k] <= zero else FIX_NONE
    _finish(c, zero, zero, start, count, out)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def from_temperature(t, L, rho, T, out):
    """The (rho, T) look-up of ``L`` (t.log_P, t.log_u or t.log_s) of every point into ``out``."""
    c = _scratch(t.c_tiny)
    for start in range(0, rho.size, BLOCK):
        count = min(BLOCK, rho.size - start)
        _from_T_block(t, L, rho, T, start, count, c, out)


def _pressure_from_temperature(t: Tables, rho: np.ndarray, T: np.ndarray, out: np.ndarray) -> None:
    from_temperature(t, t.log_P, rho, T, out)


def _internal_energy_from_temperature(t: Tables, rho: np.ndarray, T: np.ndarray, out: np.ndarray) -> None:
    from_temperature(t, t.log_u, rho, T, out)


def _entropy_from_temperature(t: Tables, rho: np.ndarray, T: np.ndarray, out: np.ndarray) -> None:
    from_temperature(t, t.log_s, rho, T, out)


KERNELS = {
    "pressure": pressure,
    "sound_speed": sound_speed,
    "temperature": temperature,
    "entropy": entropy,
    "internal_energy_from_entropy": internal_energy_from_entropy,
    "pressure_from_temperature": _pressure_from_temperature,
    "internal_energy_from_temperature": _internal_energy_from_temperature,
    "entropy_from_temperature": _entropy_from_temperature,
}
_LOCK = threading.Lock()


def _refrozen(value: Any) -> Any:
    return frozen(value) if isinstance(value, np.ndarray) else value


def tables_of(eos: Any) -> Tables:
    """The kernels' tables of a :class:`~eostool.eos.sesame.Sesame`, built once and kept on it."""
    found = eos.__dict__.get("_kernel_tables")
    if found is not None and found.log_u.flags.writeable:  # unpickled (a Dask worker's copy)
        found = eos.__dict__["_kernel_tables"] = Tables(*(_refrozen(v) for v in found))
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


def evaluate(
    eos: Any, name: str, rho: np.ndarray, u: np.ndarray, out: np.ndarray | None = None
) -> np.ndarray:
    """The look-up ``name`` (a key of :data:`KERNELS`) of a :class:`~eostool.eos.sesame.Sesame` at
    float64 arrays of one shape (rho and u, s or T): a float64 array, written into ``out``
    (contiguous float64 of that size) when given."""
    shape = np.shape(rho)
    rho_flat = frozen(np.reshape(rho, -1), np.float64)
    u_flat = frozen(np.reshape(u, -1), np.float64)
    flat = np.empty(rho_flat.size, dtype=np.float64) if out is None else out.reshape(-1)
    KERNELS[name](tables_of(eos), rho_flat, u_flat, flat)
    return flat.reshape(shape)
