"""Compiled (numba) pieces of the inverse look-ups of SESAME-style tables shared by the grid's solve
(:mod:`eostool.eos.kernels.sesame_inverse`): the forward look-up each pair inverts, evaluated on a
block's scratch arrays by the block functions of :mod:`eostool.eos.kernels.sesame` (the same bits
as the numpy look-up), the numpy path's rules, and :func:`scan`: :func:`eostool.eos.inverse.solve`
for the points the grid leaves (the 24-value scan, the brackets in order of preference, the Illinois
steps in ln x, the residual and continuity checks), operation for operation. (P, s)'s look-ups of
a point that steps by little (the polish, the Illinois steps) go through :func:`_forward_s`, which
keeps what the point's next look-up needs again: the same operations on the same values.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numba
import numpy as np

from eostool.eos.kernels.exact32 import log as _log
from eostool.eos.kernels.search import bucket_nodes, cell_in, find_cell
from eostool.eos.kernels.sesame import (
    BLOCK,
    FIX_NONE,
    FIX_ZERO,
    _bilinear,
    _finish,
    _from_T_block,
    _locate_in,
    _P_block,
    _scratch,
    _u_of_s_block,
    _weight,
)

#: The forward look-up each pair inverts (and the cell of its known input).
RHO_P, P_U, P_T, P_S = 0, 1, 2, 3
KINDS = {("rho", "P"): RHO_P, ("P", "u"): P_U, ("P", "T"): P_T, ("P", "s"): P_S}
#: The Flag bits (eostool.eos.base.Flag; tests/test_kernels_inverse.py checks they agree).
NO_ROOT = 64
MULTIPLE_ROOTS = 8192


class Rules(NamedTuple):
    """The numpy path's constants, passed to the kernels as arguments (numba's cache keys on this
    file only: a constant imported from elsewhere would stay compiled in after it changed)."""

    plateau: float  # inverse_grid.PLATEAU_ULPS in the precision's ulps
    rel: float  # the polish's and the Illinois steps' relative step to stop at
    unit: float  # the ulp of ln f (2^-23 or 2^-52)
    max_polish: int
    noise_ulps: float
    steeper: float
    accept: float  # inverse_grid.ACCEPT
    grid_brackets: int  # inverse_grid.MAX_BRACKETS
    max_steps: int  # inverse.MAX_STEPS
    scan_brackets: int  # inverse.MAX_BRACKETS
    scan_accept: float  # inverse.ACCEPT
    noise_scale: float  # inverse_grid.noise_scale of the table
    checks: int  # inverse_grid.CHECKS


def rules(float32: bool, noise_scale: float = 1.0) -> Rules:
    """The rules of the numpy path for a model computing in float32 or float64 (``noise_scale``: the
    table's, :func:`eostool.eos.inverse_grid.noise_scale`)."""
    from eostool.eos import inverse, inverse_grid

    unit = 2.0**-23 if float32 else 2.0**-52
    return Rules(
        inverse_grid.PLATEAU_ULPS * unit,
        2.0**-22 if float32 else 4 * 2.0**-52,
        unit,
        inverse_grid.MAX_POLISH,
        float(inverse_grid.NOISE_ULPS),
        float(inverse_grid.STEEPER),
        inverse_grid.ACCEPT,
        inverse_grid.MAX_BRACKETS,
        inverse.MAX_STEPS,
        inverse.MAX_BRACKETS,
        inverse.ACCEPT,
        noise_scale,
        inverse_grid.CHECKS,
    )


class Scratch(NamedTuple):
    """The forward look-up's inputs and output for a block (BLOCK points each)."""

    x: Any  # the unknown
    known: Any  # the pair's other input
    u: Any  # u(rho, s) for (P, s)
    f: Any  # the look-up
    line: Any  # for (rho, P): the known density's cell and weight, when the caller found them
    weight: Any


@numba.njit(nogil=True, cache=True, error_model="numpy")
def _scratch_f():
    return Scratch(
        np.empty(BLOCK),
        np.empty(BLOCK),
        np.empty(BLOCK),
        np.empty(BLOCK),
        np.empty(BLOCK, np.int64),
        np.empty(BLOCK),
    )


@numba.njit(nogil=True, cache=True, error_model="numpy")
def _forward(t, kind, c, w, count, cells_known):
    """The pair's forward look-up at the ``count`` points (w.x, w.known) into w.f: P(known, x) for
    (rho, P), P(x, known) for (P, u), P(rho=x, T=known) for (P, T), P(x, u(x, known)) for (P, s).
    For (rho, P) with ``cells_known`` the density cells are w.line and w.weight (the grid's lines:
    the same cells as the look-up's own search). (Not inlined: both kernels call it, and it is
    compiled once.)"""
    if kind == P_T:
        _from_T_block(t, t.log_P, w.x, w.known, 0, count, c, w.f)
        return
    if kind == P_S:  # u(rho, s), then P at the same density: its cell is the one u's look-up found
        _u_of_s_block(t, w.x, w.known, 0, count, c, w.u)
        rho, u = w.x, w.u
    elif kind == RHO_P:
        rho, u = w.known, w.x
    else:
        rho, u = w.x, w.known
    density = kind != P_S
    if kind == RHO_P and cells_known:
        real = t.log_u.dtype.type
        i_rho, w_rho, line, weight = c.i_rho, c.w_rho, w.line, w.weight
        for k in range(count):
            i_rho[k] = line[k]
            w_rho[k] = real(weight[k])
        density = False
    monotone, low, scale, top, first = t.u_monotone, t.u_low, t.u_scale, t.u_top, t.u_start
    _locate_in(t, t.log_u, monotone, low, scale, top, first, rho, u, 0, count, c, density)
    _P_block(t, t.log_P, True, c, 0, count, w.f)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _holds(table, r, x, j, n):
    """Whether cell j (any int) is the clamped SWIFT cell of x in row r of ``table`` (a row that is
    non-decreasing and holds no NaN, n nodes): every node up to j is <= x (or j is 0) and every node
    after it is > x (or j is the last cell). Without branches (both nodes are read at j clipped)."""
    at = min(max(j, 0), n - 2)
    return (j == at) & ((at == 0) | (table[r, at] <= x)) & ((at == n - 2) | (x < table[r, at + 1]))


class Window(NamedTuple):
    """What each point in the polish's window carries (BLOCK slots: a point keeps its slot, moved
    down as the points before it leave, until it leaves itself)."""

    point: Any  # which point (int64)
    t: Any  # ln x to look up next
    s: Any  # the secant's slope
    s0: Any  # the grid's slope
    t_prev: Any
    g_prev: Any
    below: Any  # the last ln x looked up with f under y, and over it
    above: Any
    lo: Any  # the range of ln x the steps may reach
    hi: Any
    near: Any
    noise: Any
    steps: Any  # the look-ups made (int64)
    # what the point's previous look-up found, kept while its density cell stays (not for (rho, P))
    i_rho: Any  # its density cell (-1: none), and the cells of the known input in its two rows
    i_1: Any  # (ln s for (P, s), ln u for (P, u), ln T for (P, T); -1: none)
    i_2: Any
    w_1: Any  # their weights in the bilinear (0 where the lowest-T fall-back applies)
    w_2: Any
    u_1: Any  # the corners: ln u for (P, s), ln P for (P, u) and (P, T)
    u_2: Any
    u_3: Any
    u_4: Any
    j_1: Any  # (P, s): the ln u cells of P's look-up in the two rows (-1: none); else the FIX of P
    j_2: Any
    s_value: Any  # the known input in the table's precision, and its ln
    log_s: Any
    todo: Any  # scratch: the slots whose cells are searched afresh (int64)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def _window(real):
    """An empty :class:`Window` (the known input and the corners in the float type of ``real``)."""
    f = np.float64
    i = np.int64
    r = type(real)
    return Window(
        np.empty(BLOCK, i),
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, f),
        np.empty(BLOCK, i),
        np.empty(BLOCK, i),
        np.empty(BLOCK, i),
        np.empty(BLOCK, i),
        np.empty(BLOCK, r),
        np.empty(BLOCK, r),
        np.empty(BLOCK, r),
        np.empty(BLOCK, r),
        np.empty(BLOCK, r),
        np.empty(BLOCK, r),
        np.empty(BLOCK, i),
        np.empty(BLOCK, i),
        np.empty(BLOCK, r),
        np.empty(BLOCK, r),
        np.empty(BLOCK, i),
    )


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _density_cells(t, xs, n, q_rho, q_i1, log_rho_of, i_rho, w_rho, fresh):
    """ln rho, the density cell and its weight of each of a window's n points (densities ``xs``): the
    slot's previous cell ``q_rho`` where it still holds, else searched (sesame._locate_in). The slots
    whose other cells must be found anew (a new density cell, or none yet: ``q_i1`` < 0) are listed
    in ``fresh``; returns how many."""
    real = t.log_u.dtype.type
    grid, rho_monotone = t.log_rho, t.rho_monotone
    n_rho = grid.shape[1]
    rho_sorted = rho_monotone[0] != 0
    for k in range(n):
        log_rho_of[k] = _log(real(xs[k]))
    n_fresh = 0
    for k in range(n):
        x = log_rho_of[k]
        i = q_rho[k]
        held = rho_sorted and _holds(grid, 0, x, i, n_rho)
        if not held:
            i = find_cell(grid, 0, x, rho_monotone, t.rho_low, t.rho_scale, t.rho_top, t.rho_start)
            q_rho[k] = i
        if not held or q_i1[k] < 0:
            fresh[n_fresh] = k
            n_fresh += 1
        i_rho[k] = i
        w_rho[k] = _weight(x, grid[0, i], grid[0, i + 1])
    return n_fresh


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _row_cells(index, rows, xs, fresh, n_fresh, c, out_1, out_2):
    """The clamped cells of xs[k] in rows rows[k] and rows[k] + 1 of a table, for the slots
    k = fresh[:n_fresh], into out_1[k] and out_2[k] (sesame._locate_in's search): every slot's
    buckets first, then the searches, so that the slots' reads overlap. ``index`` is the table and
    its bucket index: (table, monotone, low, scale, top, start)."""
    table, monotone, low, scale, top, start = index
    first_1, stop_1, first_2, stop_2 = c.first_1, c.stop_1, c.first_2, c.stop_2
    for f in range(n_fresh):
        k = fresh[f]
        i, x = rows[k], xs[k]
        first_1[f], stop_1[f] = bucket_nodes(i, x, monotone, low, scale, top, start)
        first_2[f], stop_2[f] = bucket_nodes(i + 1, x, monotone, low, scale, top, start)
    for f in range(n_fresh):
        k = fresh[f]
        i, x = rows[k], xs[k]
        out_1[k] = cell_in(table, i, x, first_1[f], stop_1[f])
        out_2[k] = cell_in(table, i + 1, x, first_2[f], stop_2[f])


@numba.njit(nogil=True, cache=True, error_model="numpy")
def _forward_s(t, c, w, n, q):
    """sesame_scan._forward of (P, s) at the window's n slots (w.x, w.known) into w.f, u(rho, s) into
    w.u: the same operations on the same values, hence the same bits, with what does not change
    between a point's look-ups kept in its slot ``q``: ln s, and u's cells, weights and ln u corners
    while the density cell stays (they depend on that cell and s only); and P's ln u cells checked
    first where the previous look-up (or u's ln s cells, at the first) found them (in a row that
    never decreases the cell is a function of ln u, whichever search finds it)."""
    real = t.log_u.dtype.type
    zero = real(0.0)
    one = real(1.0)
    log_s, L, u_mono = t.log_s, t.log_u, t.u_monotone
    s_index = (log_s, t.s_monotone, t.s_low, t.s_scale, t.s_top, t.s_start)
    u_index = (L, u_mono, t.u_low, t.u_scale, t.u_top, t.u_start)
    u_of, log_rho_of, log_u_of, i_rho, w_rho = c.u, c.log_rho, c.log_u, c.i_rho, c.w_rho
    i_1_of, w_1_of, i_2_of, w_2_of = c.i_1, c.w_1, c.i_2, c.w_2
    value, fix = c.value, c.fix
    q_rho, q_i1, q_i2, q_w1, q_w2 = q.i_rho, q.i_1, q.i_2, q.w_1, q.w_2
    q_u1, q_u2, q_u3, q_u4, q_j1, q_j2 = q.u_1, q.u_2, q.u_3, q.u_4, q.j_1, q.j_2
    s_value, s_log, fresh = q.s_value, q.log_s, q.todo
    us = w.u
    n_T = L.shape[1]
    n_fresh = _density_cells(t, w.x, n, q_rho, q_i1, log_rho_of, i_rho, w_rho, fresh)
    # a new density cell: u's ln s cells, weights and ln u corners (sesame._u_of_s_block), in stages
    _row_cells(s_index, i_rho, s_log, fresh, n_fresh, c, q_i1, q_i2)
    for f in range(n_fresh):
        k = fresh[f]
        i = i_rho[k]
        x = s_log[k]
        i_1, i_2 = q_i1[k], q_i2[k]
        w_1 = _weight(x, log_s[i, i_1], log_s[i, i_1 + 1])
        w_2 = _weight(x, log_s[i + 1, i_2], log_s[i + 1, i_2 + 1])
        u_1, u_2 = L[i, i_1], L[i, i_1 + 1]
        u_3, u_4 = L[i + 1, i_2], L[i + 1, i_2 + 1]
        if i > 0 and (w_1 < 0 or w_2 < 0 or u_1 > u_2 or u_3 > u_4):
            w_1 = zero
            w_2 = zero
        q_w1[k], q_w2[k] = w_1, w_2
        q_u1[k], q_u2[k], q_u3[k], q_u4[k] = u_1, u_2, u_3, u_4
        if q_j1[k] < 0:  # a first look-up: P's ln u cells are near u's ln s cells
            q_j1[k] = i_1
            q_j2[k] = i_2
    # u(rho, s)
    for k in range(n):
        value[k] = _bilinear(one, w_rho[k], q_w1[k], q_w2[k], q_u1[k], q_u2[k], q_u3[k], q_u4[k])
        fix[k] = FIX_ZERO if s_value[k] <= zero else FIX_NONE
    _finish(c, zero, zero, 0, n, us)
    # P at (rho, u): u's cells in the two rows, the previous ones where they still hold
    for k in range(n):
        e = real(us[k])
        u_of[k] = e
        log_u_of[k] = _log(e)
    n_fresh = 0
    for k in range(n):
        i = i_rho[k]
        x = log_u_of[k]
        j_1, j_2 = q_j1[k], q_j2[k]
        held = (u_mono[i] != 0) & (u_mono[i + 1] != 0)
        held = held & _holds(L, i, x, j_1, n_T) & _holds(L, i + 1, x, j_2, n_T)
        if held:
            i_1_of[k] = j_1
            i_2_of[k] = j_2
        else:
            fresh[n_fresh] = k
            n_fresh += 1
    _row_cells(u_index, i_rho, log_u_of, fresh, n_fresh, c, i_1_of, i_2_of)
    for f in range(n_fresh):
        k = fresh[f]
        q_j1[k] = i_1_of[k]
        q_j2[k] = i_2_of[k]
    for k in range(n):
        i = i_rho[k]
        x = log_u_of[k]
        i_1, i_2 = i_1_of[k], i_2_of[k]
        w_1_of[k] = _weight(x, L[i, i_1], L[i, i_1 + 1])
        w_2_of[k] = _weight(x, L[i + 1, i_2], L[i + 1, i_2 + 1])
    _P_block(t, t.log_P, True, c, 0, n, w.f)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _sign(v):
    """np.sign: -1, 0 or 1, NaN for NaN."""
    if v > 0:
        return 1.0
    if v < 0:
        return -1.0
    if v == 0:
        return 0.0
    return np.nan


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _look_up(t, kind, c, w, known, order, n, x):
    """The forward look-up at x[order[i]] for the points order[:n] of the block (into w.f[i])."""
    xs, ks = w.x, w.known
    for i in range(n):
        k = order[i]
        xs[i] = x[k]
        ks[i] = known[k]
    _forward(t, kind, c, w, n, False)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _look_up_kept(t, kind, c, w, known, order, n, x, q, qw):
    """:func:`_look_up`, for (P, s) by :func:`_forward_s` with what each point's previous look-up
    found kept in ``q`` (by the point's place in the block; ``qw`` holds it in the order looked up)."""
    if kind != P_S:
        _look_up(t, kind, c, w, known, order, n, x)
        return
    xs, ks = w.x, w.known
    for i in range(n):
        k = order[i]
        xs[i] = x[k]
        ks[i] = known[k]
        qw.i_rho[i], qw.i_1[i], qw.i_2[i], qw.w_1[i], qw.w_2[i] = (
            q.i_rho[k],
            q.i_1[k],
            q.i_2[k],
            q.w_1[k],
            q.w_2[k],
        )
        qw.u_1[i], qw.u_2[i], qw.u_3[i], qw.u_4[i] = q.u_1[k], q.u_2[k], q.u_3[k], q.u_4[k]
        qw.j_1[i], qw.j_2[i], qw.s_value[i], qw.log_s[i] = q.j_1[k], q.j_2[k], q.s_value[k], q.log_s[k]
    _forward_s(t, c, w, n, qw)
    for i in range(n):
        k = order[i]
        q.i_rho[k], q.i_1[k], q.i_2[k], q.w_1[k], q.w_2[k] = (
            qw.i_rho[i],
            qw.i_1[i],
            qw.i_2[i],
            qw.w_1[i],
            qw.w_2[i],
        )
        q.u_1[k], q.u_2[k], q.u_3[k], q.u_4[k] = qw.u_1[i], qw.u_2[i], qw.u_3[i], qw.u_4[i]
        q.j_1[k], q.j_2[k] = qw.j_1[i], qw.j_2[i]


@numba.njit(nogil=True, cache=True, error_model="numpy")
def scan(t, kind, known, target, grid, hi, highest, float32, r, x_out, flags_out):
    """inverse.solve for the pair's forward look-up: x in the range of ``grid`` (the scan's values of
    the unknown, ``hi`` its upper end) with the look-up at (x, known) equal to ``target`` (lowest
    root, or highest with ``highest``), and the Flag ints (NO_ROOT, MULTIPLE_ROOTS)."""
    num = grid.size
    c = _scratch(t.c_tiny)
    w = _scratch_f()
    samples = np.empty((BLOCK, num))
    tries = np.empty((BLOCK, r.scan_brackets), np.int64)
    n_tries = np.empty(BLOCK, np.int64)
    resolved = np.zeros(BLOCK, np.bool_)
    order, active = np.empty(BLOCK, np.int64), np.empty(BLOCK, np.int64)
    known_b, goal, x = np.empty(BLOCK), np.empty(BLOCK), np.empty(BLOCK)
    la, lb, fa, fb = np.empty(BLOCK), np.empty(BLOCK), np.empty(BLOCK), np.empty(BLOCK)
    side = np.empty(BLOCK, np.int64)
    residual, at, spread = np.empty(BLOCK), np.empty(BLOCK), np.empty((4, BLOCK))
    shifted = np.empty(BLOCK)
    attempts = min(r.scan_brackets, num - 1)
    rel = r.rel
    fs = w.f
    real = t.log_u.dtype.type
    q, qw = _window(t.c_tiny), _window(t.c_tiny)  # (P, s): what each point's last look-up found
    for start in range(0, target.size, BLOCK):
        size = min(BLOCK, target.size - start)
        for k in range(size):
            known_b[k] = known[start + k]
            goal[k] = target[start + k]
            order[k] = k
            q.i_rho[k], q.i_1[k], q.i_2[k], q.j_1[k], q.j_2[k] = -1, -1, -1, -1, -1
            e = real(known_b[k])
            q.s_value[k] = e
            q.log_s[k] = _log(e)
        for gi in range(num):  # the scan: every point at each value of the grid
            for k in range(size):
                x[k] = grid[gi]
            _look_up(t, kind, c, w, known_b, order, size, x)
            for k in range(size):
                samples[k, gi] = fs[k] - goal[k]
        for k in range(size):
            flags = 0
            changes = 0
            n_tries[k] = 0
            for b in range(num - 1):
                e = b if not highest else num - 2 - b  # the brackets in order of preference
                v, v_next = samples[k, e], samples[k, e + 1]
                if _sign(v) * _sign(v_next) < 0 or v == 0:
                    changes += 1
                    if n_tries[k] < attempts:
                        tries[k, n_tries[k]] = e
                        n_tries[k] += 1
            end_exact = samples[k, num - 1] == 0
            crossings = changes + (1 if end_exact else 0)
            if crossings > 1:
                flags |= MULTIPLE_ROOTS
            if crossings == 0:
                flags |= NO_ROOT
            x_out[start + k] = hi if changes == 0 and end_exact else np.nan
            flags_out[start + k] = flags
            resolved[k] = n_tries[k] == 0
        for attempt in range(attempts):
            n = 0
            for k in range(size):
                if not resolved[k] and attempt < n_tries[k]:
                    order[n] = k
                    n += 1
            if n == 0:
                break
            # Illinois steps in ln x on each point's bracket (eostool.eos.inverse._illinois)
            n_active = 0
            for i in range(n):
                k = order[i]
                e = tries[k, attempt]
                a, b = grid[e], grid[e + 1]
                fa[k], fb[k] = samples[k, e], samples[k, e + 1]
                x[k] = a if fa[k] == 0 else b
                la[k], lb[k] = math.log(a), math.log(b)
                side[k] = 0
                if fa[k] != 0 and fb[k] != 0:
                    active[n_active] = k
                    n_active += 1
            for _ in range(r.max_steps):
                if n_active == 0:
                    break
                for i in range(n_active):
                    k = active[i]
                    ya, yb, ga, gb = la[k], lb[k], fa[k], fb[k]
                    yv = (ya * gb - yb * ga) / (gb - ga)
                    if not math.isfinite(yv) or yv <= min(ya, yb) or yv >= max(ya, yb):
                        yv = 0.5 * (ya + yb)
                    xv = math.exp(yv)
                    if float32:  # the look-up rounds its inputs to float32: step on those values only
                        xv = np.float64(np.float32(xv))
                        yv = math.log(xv)
                    x[k] = xv
                    shifted[k] = yv
                _look_up_kept(t, kind, c, w, known_b, active, n_active, x, q, qw)
                kept = 0
                for i in range(n_active):
                    k = active[i]
                    yv, xv = shifted[k], x[k]
                    fy = fs[i] - goal[k]
                    ya, yb, ga, gb = la[k], lb[k], fa[k], fb[k]
                    left = _sign(fy) == _sign(ga)  # the root is in [y, b]
                    kept_side = side[k]
                    if left:
                        la[k] = yv
                        fa[k] = fy
                        fb[k] = 0.5 * gb if kept_side == 1 else gb
                        side[k] = 1
                    else:
                        lb[k] = yv
                        fa[k] = 0.5 * ga if kept_side == -1 else ga
                        fb[k] = fy
                        side[k] = -1
                    width = abs(math.exp(lb[k]) - math.exp(la[k]))
                    if not (fy == 0 or not math.isfinite(fy) or width <= rel * abs(xv)):
                        active[kept] = k
                        kept += 1
                n_active = kept
            # a root where the look-up is near the target, or continuous there (not a jump)
            _look_up_kept(t, kind, c, w, known_b, order, n, x, q, qw)
            n_steep = 0
            for i in range(n):
                k = order[i]
                at[k] = fs[i]
                residual[k] = abs(fs[i] - goal[k]) / abs(goal[k])
                if residual[k] <= r.scan_accept:
                    resolved[k] = True
                    x_out[start + k] = x[k]
                elif math.isfinite(x[k]):
                    active[n_steep] = k
                    n_steep += 1
            if n_steep == 0:
                continue
            for side_i in range(4):  # x (1 + e d) for d in 1e-5, 1e-4 and e in 1, -1
                d = 1e-5 if side_i < 2 else 1e-4
                e = 1.0 if side_i % 2 == 0 else -1.0
                for i in range(n_steep):
                    k = active[i]
                    shifted[k] = x[k] * (1 + e * d)
                _look_up_kept(t, kind, c, w, known_b, active, n_steep, shifted, q, qw)
                for i in range(n_steep):
                    k = active[i]
                    spread[side_i, k] = abs(fs[i] - at[k])
            for i in range(n_steep):
                k = active[i]
                noise = 1e-6 * abs(at[k])
                up = spread[0, k] <= spread[2, k] / 3 + noise
                down = spread[1, k] <= spread[3, k] / 3 + noise
                widest = spread[0, k] if spread[0, k] >= spread[1, k] else spread[1, k]
                if spread[0, k] != spread[0, k] or spread[1, k] != spread[1, k]:
                    widest = np.nan
                if up and down and residual[k] * abs(goal[k]) <= widest:
                    resolved[k] = True
                    x_out[start + k] = x[k]
        for k in range(size):
            if not resolved[k]:  # every sign change tried was a jump
                flags_out[start + k] = (flags_out[start + k] | NO_ROOT) & ~MULTIPLE_ROOTS
