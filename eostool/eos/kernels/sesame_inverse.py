"""Compiled (numba) inverse look-ups of SESAME-style tables: u from (rho, P), rho from (P, u), (P, T)
and (P, s), solved as the numpy path solves them.

:func:`settle` runs, point by point, what :func:`eostool.eos.inverse_grid.solve_on_grid` does: the cell
of the known input, the grid's root (:meth:`~eostool.eos.inverse_grid.NodeGrid.roots`: the node its
bisection on the running extremes finds, here found by counting, the node-by-node checks and counts, the
plateau rule), the polish by secant steps on the forward look-up (Newton's first for (P, s), on
:func:`_slopes_s`) with its acceptance rules, and the next crossings where the first is a jump of the
look-up (``next_root``); the points it leaves go to :func:`eostool.eos.kernels.sesame_scan.scan`
(:func:`eostool.eos.inverse.solve` compiled). Every step is the numpy path's, operation for operation,
with the compiled forward look-up of :mod:`eostool.eos.kernels.sesame` (the same bits as the numpy one):
P(rho, u) for (rho, P) and (P, u), P(rho, T) for (P, T), P(rho, u(rho, s)) for (P, s). Only the float64
``log`` and ``exp`` are libm's rather than numpy's (the same bits on almost every value), so the answers
and flags are the numpy path's at all but a few points in 1e5 (tests/test_kernels_inverse.py).

The points go :data:`SUPER` at a time through the grid, each stage of its search over all of them
without branches (their grid reads are then in flight together), then, in the order of their
density, through the polish: a window of 64 slots looked up together (their table reads overlap),
each point keeping its slot until it leaves and a new point taking it, so that a point's look-ups
follow each other closely. For (P, s) a slot keeps what the point's next look-up needs again
(:func:`_forward_s`). The polish's last look-up gives the state's u of (P, s) and (P, T) too. The
kernels let go of the GIL: :mod:`eostool.eos.parallel`'s threads run them on every core.
"""

from __future__ import annotations

import math
import threading
import weakref
from typing import Any, NamedTuple

import numba
import numpy as np

from eostool.eos.kernels.exact32 import exp as _exp
from eostool.eos.kernels.exact32 import log as _log
from eostool.eos.kernels.search import find_cell, frozen
from eostool.eos.kernels.sesame import (
    BLOCK,
    FIX_NONE,
    FIX_ZERO,
    _bilinear,
    _density_index,
    _finish,
    _scratch,
    _weight,
    from_temperature,
    internal_energy_from_entropy,
    tables_of,
)
from eostool.eos.kernels.sesame_scan import (
    KINDS,
    MULTIPLE_ROOTS,
    P_S,
    P_T,
    P_U,
    RHO_P,
    Rules,
    _density_cells,
    _forward,
    _forward_s,
    _row_cells,
    _scratch_f,
    _window,
    rules,
    scan,
)

#: Points that go through the grid before the polish (see :func:`settle`).
SUPER = 4096
#: The compact copies of the grid's running extremes before each node keep every SPAN_1-th node
#: (small enough to stay in cache) and every SPAN_2-th node (a span of SPAN_1 in a cache line).
SPAN_1 = 64
SPAN_2 = 8
#: The states of a point in the grid's search for its first root.
LOOKING, FOUND, MAYBE, NONE = -1, -2, -3, -4


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _cell(kind, grid, monotone, low, scale, top, first, nodes, known):
    """The line and weight of the grid the known input lies on, as inverse_grid.sesame_solve finds
    them (``known`` already rounded to the precision): the look-up's own density cell for (rho, P)
    (``grid`` .. ``first``: the density grid and its index), numpy's searchsorted cell of ln T for
    (P, T), the uniform cell of ln u or ln s otherwise (in ``nodes``)."""
    if kind == RHO_P:
        x = _log(grid.dtype.type(known))
        i = find_cell(grid, 0, x, monotone, low, scale, top, first)
        return i, np.float64(_weight(x, grid[0, i], grid[0, i + 1]))
    v = math.log(known)
    n = nodes.size
    if kind == P_T:  # searchsorted(nodes, v, "right") - 1, clipped (NaN sorts last)
        lo, hi = 0, n
        if v != v:
            lo = n
        else:
            while lo < hi:
                mid = (lo + hi) >> 1
                if nodes[mid] <= v:
                    lo = mid + 1
                else:
                    hi = mid
        i = min(max(lo - 1, 0), n - 2)
    else:  # floor((v - nodes[0]) / spacing), NaN -> 0, clipped
        spacing = (nodes[n - 1] - nodes[0]) / (n - 1)
        place = math.floor((v - nodes[0]) / spacing)
        if place != place:
            place = 0.0
        place = min(max(place, 0.0), n - 2.0)
        i = int(place)
    return i, (v - nodes[i]) / (nodes[i + 1] - nodes[i])


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _grid_point(kind, grid, monotone, low, scale, top, first, nodes, given, goal, float32):
    """Whether a point (its known input ``given``, its target P ``goal``) is solved on the grid (as
    inverse_grid.sesame_solve and solve_on_grid decide it), its line and weight (:func:`_cell`,
    whose arguments ``grid`` .. ``nodes`` are), and y = ln P."""
    rounded = np.float64(np.float32(given)) if float32 else given
    j, wk = _cell(kind, grid, monotone, low, scale, top, first, nodes, rounded)
    yk = math.log(goal) if goal > 0 else np.nan
    usable = math.isfinite(wk) and rounded > 0 and goal > 0 and math.isfinite(yk) and wk >= 0 and wk <= 1
    return usable, j, wk, yk


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _mix(table, j, m, one, w):
    """The weighted line (1 - w) V[j] + w V[j + 1] at node m, in float64 as numpy promotes it."""
    return one * table[j, m] + w * table[j + 1, m]


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _mix_of(table, side, j, m, one, w):
    """:func:`_mix` of a stacked pair of bounds (``side`` 0 or 1 of the running extremes)."""
    return one * table[side, j, m] + w * table[side, j + 1, m]


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _mix_at(table, side, j, m, c, one, w):
    """:func:`_mix_of` of a stacked pair of bounds held interleaved with another (``c`` 0 or 1)."""
    return one * table[side, j, m, c] + w * table[side, j + 1, m, c]


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _clip01(v):
    """np.clip(v, 0, 1) (NaN stays NaN)."""
    if v < 0.0:
        return 0.0
    if v > 1.0:
        return 1.0
    return v


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _below(flat, at, gap, one, w, signed_y, stop):
    """How many of the entries ``at + 1 .. at + stop - 1`` of the running extremes (or of a copy at
    every few nodes; the next line's ``gap`` further on) lie below y, weighted as the line."""
    n = 0
    for a in range(1, stop):
        n += one * flat[at + a] + w * flat[at + a + gap] < signed_y
    return n


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _roots(g, top, use, n_use, line, weight, y, plateau, last, side, root, slope, node, count, clear, work):
    """NodeGrid.roots for the points ``use[:n_use]``: root ln x, slope, node past it and the number
    of roots (root NaN and node 0 where none), and ``clear`` 1 where one root was found at once and
    the widened extremes after its node rule out a return within the grid's error (NodeGrid.clear_past).

    The last node before the weighted bound reaches y is the one the numpy path's bisection finds,
    found here by counting: the weighted running extreme never falls (rounding keeps the order of
    sums of non-decreasing terms), so the nodes below y are a prefix of the line, and counting them
    among every SPAN_1-th node, then every SPAN_2-th node of that span, then the nodes of that one
    gives the same node in three short runs of reads (the first in a copy small enough for the
    cache), each over all the points."""
    signed_y, one, base, base_1 = work
    values, before, after, nodes, by_1, by_2 = g  # after: [..., 0] the extremes, [..., 1] widened
    widened = after.shape[3] == 2
    lines, stride = values.shape
    width_1, width_2 = by_1.shape[2], by_2.shape[2]
    flat, flat_1, flat_2 = before.ravel(), by_1.ravel(), by_2.ravel()
    for q in range(n_use):  # the start's side of y (node 0's bound on side 0 is its value): its
        # running extremes are the bounds
        k = use[q]
        w, j = weight[k], line[k]
        side[k] = 1 if _mix_of(by_1, 0, j, 0, 1.0 - w, w) > y[k] else 0
        signed_y[q] = (1.0 - 2.0 * side[k]) * y[k]
        base[q] = (side[k] * lines + j) * stride  # where the point's bounds start in ``flat``
        base_1[q] = (side[k] * lines + j) * width_1
        one[q] = 1.0 - w
    for q in range(n_use):  # every SPAN_1-th node
        k = use[q]
        last[k] = SPAN_1 * _below(flat_1, base_1[q], width_1, one[q], weight[k], signed_y[q], width_1)
    for q in range(n_use):  # every SPAN_2-th node of that span (those up to the last node)
        k = use[q]
        at = (side[k] * lines + line[k]) * width_2 + last[k] // SPAN_2
        stop = min(SPAN_1 // SPAN_2, (stride - 1 - last[k]) // SPAN_2 + 1)
        last[k] += SPAN_2 * _below(flat_2, at, width_2, one[q], weight[k], signed_y[q], stop)
    for q in range(n_use):  # the nodes of that one
        k = use[q]
        stop = min(SPAN_2, stride - last[k])
        last[k] += _below(flat, base[q] + last[k], stride, one[q], weight[k], signed_y[q], stop)
    # the first node where the line reaches y, among the next STEPS: each check over all points
    for q in range(n_use):
        k = use[q]
        node[k] = last[k] + 1
        count[k] = LOOKING if node[k] < stride else NONE
    for _ in range(3):  # inverse_grid.STEPS
        for q in range(n_use):
            k = use[q]
            if count[k] == LOOKING:
                w, sign = weight[k], 1.0 - 2.0 * side[k]
                if sign * _mix(values, line[k], node[k], 1.0 - w, w) >= sign * y[k]:
                    count[k] = FOUND
                else:
                    node[k] += 1
                    if node[k] >= stride:
                        count[k] = NONE
    # another root: the line back across y, or back within tol of it, past the first root's segment,
    # ruled out where the extremes after it say so
    # (and whether the widened extremes rule out a return within the grid's error: ``clear``)
    for q in range(n_use):
        k = use[q]
        clear[k] = 0
        if count[k] == FOUND and node[k] + 1 < stride:
            w, sign = weight[k], 1.0 - 2.0 * side[k]
            back_y = sign * y[k] + plateau * max(1.0, abs(y[k]))
            if not _mix_at(after, side[k], line[k], node[k] + 1, 0, 1.0 - w, w) > back_y:
                count[k] = MAYBE
            elif widened:
                clear[k] = _mix_at(after, side[k], line[k], node[k] + 1, 1, 1.0 - w, w) > back_y
        elif count[k] == FOUND:
            clear[k] = 1
    for q in range(n_use):
        k = use[q]
        j, w, yk = line[k], weight[k], y[k]
        one = 1.0 - w
        sign = 1.0 - 2.0 * side[k]
        signed_y = sign * yk
        m = node[k]
        tol = plateau * max(1.0, abs(yk))
        back_y = signed_y + tol
        settled = count[k] == FOUND or count[k] == MAYBE
        uncertain = count[k] == LOOKING
        # no crossing, but the bound over the whole line lets v come within tol of y: a touch
        touch = count[k] == NONE and _mix_of(before, side[k], j, stride - 1, one, w) >= signed_y - tol
        crossings = 0
        if settled:
            crossings = 1
            b = side[k]
            if count[k] == MAYBE:  # the last node where the extremes do not rule it out
                at = m
                step = top
                while step:
                    candidate = at + step
                    if candidate < stride and _mix_at(after, b, j, candidate, 0, one, w) <= back_y:
                        at = candidate
                    step >>= 1
                if sign * _mix(values, j, at, one, w) <= back_y:
                    crossings = 3
                else:
                    uncertain = True
        if uncertain or touch:  # counted node by node, with the nodes past the first crossing's
            # segment (all of them where there is none) within tol of y
            crossings = 0
            first = 0
            near = False
            was_above = _mix(values, j, 0, one, w) > yk
            if abs(_mix(values, j, 0, one, w) - yk) <= tol:
                near = True
            for a in range(1, stride):
                v = _mix(values, j, a, one, w)
                now = v > yk
                if now != was_above:
                    if crossings == 0:
                        first = a
                        near = False  # only the nodes past it count
                    crossings += 1
                was_above = now
                if abs(v - yk) <= tol and (crossings == 0 or a > first):
                    near = True
            m = first
            settled = crossings > 0
            if near:
                crossings += 2
        if not settled:
            root[k] = np.nan
            slope[k] = np.nan
            node[k] = 0
            count[k] = crossings  # a touch: 2
            continue
        # a touch before the root (the bound up to there lets v come within tol of y): its first
        # node is the preferred root, and the line has several
        touch = -1
        if m >= 2 and _mix_of(before, side[k], j, m - 2, one, w) >= signed_y - tol:
            for a in range(m - 1):
                if abs(_mix(values, j, a, one, w) - yk) <= tol:
                    touch = a
                    break
        if touch >= 0:
            crossings += 2
            m = max(touch, 1)
        va = _mix(values, j, m - 1, one, w)
        vb = _mix(values, j, m, one, w)
        xa, xb = nodes[m - 1], nodes[m]
        root[k] = xa + _clip01((yk - va) / (vb - va)) * (xb - xa)
        if touch >= 0:
            root[k] = nodes[touch]
        slope[k] = (vb - va) / (xb - xa)
        node[k] = m
        count[k] = crossings


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _next_root(g, j, w, y, start):
    """NodeGrid.next_root for one point: the root, slope and node past it of the first crossing of
    y after the one that ends at node ``start`` (NaN, NaN, 0 where none)."""
    values, nodes = g[0], g[3]
    stride = values.shape[1]
    one = 1.0 - w
    va = _mix(values, j, start, one, w)
    for m in range(start + 1, stride):
        vb = _mix(values, j, m, one, w)
        if (vb > y) != (va > y):
            xa, xb = nodes[m - 1], nodes[m]
            return xa + _clip01((y - va) / (vb - va)) * (xb - xa), (vb - va) / (xb - xa), m
        va = vb
    return np.nan, np.nan, 0


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _u_of_T_at(t, c, b):
    """u(rho, T) (float64) at point b of a block whose P(rho, T) ``c`` holds the cells of: the look-up
    of :func:`eostool.eos.kernels.sesame.from_temperature` on ln u, with the same cells and weights."""
    real = t.log_u.dtype.type
    L = t.log_u
    i, j, w = c.i_rho[b], c.i_1[b], c.w_1[b]
    one = real(1.0)
    v = _exp(_bilinear(one, c.w_rho[b], w, w, L[i, j], L[i, j + 1], L[i + 1, j], L[i + 1, j + 1]))
    if c.u[b] <= real(0.0):
        v = real(0.0)
    return np.float64(v)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _slopes_s(t, c, q, n, steps, out):
    """Sesame._pressure_along_entropy's slope d ln P / d ln rho at fixed s, operation for operation
    in float64, into ``out`` at the slots of a window just looked up by :func:`_forward_s` that are
    at their first look-up (``steps`` 0): P's cells in ``c``, u(rho, s)'s weights and ln u corners
    in the slots ``q``."""
    L, P, falls, log_rho = t.log_u, t.log_P, t.P_falls, t.log_rho
    i_rho, w_rho, i_1_of, i_2_of, w_1_of, w_2_of = c.i_rho, c.w_rho, c.i_1, c.i_2, c.w_1, c.w_2
    s_1, s_2, u_1, u_2, u_3, u_4 = q.w_1, q.w_2, q.u_1, q.u_2, q.u_3, q.u_4
    zero = L.dtype.type(0.0)
    f = np.float64
    for b in range(n):
        if steps[b] != 0:
            continue
        i, i_1, i_2 = i_rho[b], i_1_of[b], i_2_of[b]
        w_1, w_2 = w_1_of[b], w_2_of[b]
        fire = i > 0 and (w_1 < 0 or w_2 < 0 or falls[i, i_1] != 0 or falls[i + 1, i_2] != 0)
        g_1, g_2 = 0.0, 0.0
        if fire:
            w_1 = w_2 = zero
        else:
            g_1 = (f(P[i, i_1 + 1]) - f(P[i, i_1])) / (f(L[i, i_1 + 1]) - f(L[i, i_1]))
            g_2 = (f(P[i + 1, i_2 + 1]) - f(P[i + 1, i_2])) / (f(L[i + 1, i_2 + 1]) - f(L[i + 1, i_2]))
        a = _between(s_1[b], u_1[b], u_2[b])
        bb = _between(s_2[b], u_3[b], u_4[b])
        cc = _between(w_1, P[i, i_1], P[i, i_1 + 1])
        d = _between(w_2, P[i + 1, i_2], P[i + 1, i_2 + 1])
        w = f(w_rho[b])
        width = f(log_rho[0, i + 1]) - f(log_rho[0, i])
        out[b] = ((d - cc) + ((1.0 - w) * g_1 + w * g_2) * (bb - a)) / width


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _between(w, v_1, v_2):
    """(1 - w) v1 + w v2 in float64 (sesame._between)."""
    w = np.float64(w)
    return (1.0 - w) * np.float64(v_1) + w * np.float64(v_2)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def _forward_fixed(t, kind, c, w, n, q):
    """sesame_scan._forward of (P, u) or (P, T) at the window's n slots (w.x, w.known) into w.f: the
    same operations on the same values, hence the same bits, with what depends on the known input
    and the density cell only kept in the point's slot ``q`` while that cell stays: ln u's cells in
    the cell's two rows (ln T's cell), the weights (after the lowest-T fall-back), the ln P corners
    and what replaces P (0 for a non-positive corner or u <= 0, T <= 0). For (P, T) ``c`` then holds
    the cells as sesame._from_T_block leaves them (for :func:`_u_of_T_at`)."""
    real = t.log_u.dtype.type
    zero = real(0.0)
    one = real(1.0)
    L = t.log_u
    T_grid, T_monotone, T_low, T_scale, T_top, T_start = (
        t.T_grid,
        t.T_monotone,
        t.T_low,
        t.T_scale,
        t.T_top,
        t.T_start,
    )
    P, falls, F = t.log_P, t.P_falls, t.P_nonpositive
    check = t.any_P_nonpositive
    u_of, log_rho_of, i_rho, w_rho = c.u, c.log_rho, c.i_rho, c.w_rho
    i_1_of, w_1_of = c.i_1, c.w_1
    value, fix = c.value, c.fix
    q_rho, q_i1, q_i2, q_w1, q_w2 = q.i_rho, q.i_1, q.i_2, q.w_1, q.w_2
    q_v1, q_v2, q_v3, q_v4, q_fix = q.u_1, q.u_2, q.u_3, q.u_4, q.j_1
    known_value, known_log, fresh = q.s_value, q.log_s, q.todo
    n_fresh = _density_cells(t, w.x, n, q_rho, q_i1, log_rho_of, i_rho, w_rho, fresh)
    if kind == P_T:  # sesame._from_T_block: ln T's cell, the corners at the density cell
        for f in range(n_fresh):
            k = fresh[f]
            i = i_rho[k]
            x = known_log[k]
            j = find_cell(T_grid, 0, x, T_monotone, T_low, T_scale, T_top, T_start)
            wt = _weight(x, T_grid[0, j], T_grid[0, j + 1])
            q_i1[k], q_i2[k], q_w1[k], q_w2[k] = j, j, wt, wt
            q_v1[k], q_v2[k], q_v3[k], q_v4[k] = P[i, j], P[i, j + 1], P[i + 1, j], P[i + 1, j + 1]
            q_fix[k] = FIX_ZERO if known_value[k] <= zero else FIX_NONE
        for k in range(n):
            u_of[k] = known_value[k]
            i_1_of[k] = q_i1[k]
            w_1_of[k] = q_w1[k]
    else:  # sesame._locate_in's ln u cells and _P_block's rules at the density cell
        u_index = (L, t.u_monotone, t.u_low, t.u_scale, t.u_top, t.u_start)
        _row_cells(u_index, i_rho, known_log, fresh, n_fresh, c, q_i1, q_i2)
        for f in range(n_fresh):
            k = fresh[f]
            i = i_rho[k]
            x = known_log[k]
            i_1, i_2 = q_i1[k], q_i2[k]
            w_1 = _weight(x, L[i, i_1], L[i, i_1 + 1])
            w_2 = _weight(x, L[i + 1, i_2], L[i + 1, i_2 + 1])
            if i > 0 and (w_1 < 0 or w_2 < 0 or falls[i, i_1] != 0 or falls[i + 1, i_2] != 0):
                w_1 = zero
                w_2 = zero
            q_i1[k], q_i2[k], q_w1[k], q_w2[k] = i_1, i_2, w_1, w_2
            q_v1[k], q_v2[k], q_v3[k], q_v4[k] = P[i, i_1], P[i, i_1 + 1], P[i + 1, i_2], P[i + 1, i_2 + 1]
            zeroed = check and (F[i, i_1] | F[i, i_1 + 1] | F[i + 1, i_2] | F[i + 1, i_2 + 1]) != 0
            q_fix[k] = FIX_ZERO if zeroed or known_value[k] <= zero else FIX_NONE
    for k in range(n):
        value[k] = _bilinear(one, w_rho[k], q_w1[k], q_w2[k], q_v1[k], q_v2[k], q_v3[k], q_v4[k])
        fix[k] = q_fix[k]
    _finish(c, zero, zero, 0, n, w.f)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def _polish(
    t,
    kind,
    c,
    w,
    p,
    r,
    float32,
    nodes,
    todo,
    n_todo,
    known,
    line,
    weight,
    y,
    root,
    slope,
    node,
    x_out,
    u_out,
    ok,
):
    """inverse_grid.polish for the points ``todo[:n_todo]`` from their grid root, slope and node:
    x_out (and u_out, the state's u of (P, s) and (P, T) at x) and ok where a point converged (ok
    False elsewhere). Each point's steps are the numpy path's; the points go through a window of
    BLOCK slots looked up together (their table reads overlap), a point taking the slot of each
    one that leaves, so that a point's look-ups follow each other closely (its table lines are
    still in cache) and keeps in the slot what its next look-up needs again (:func:`_forward_s`,
    :func:`_forward_fixed`)."""
    stride = nodes.size
    rel = r.rel
    max_polish = r.max_polish
    real = t.log_u.dtype.type
    # the arrays out of the tuples before the loops (a tuple's arrays are counted each time it is used)
    point, t_of, s_of, s0_of, t_prev, g_prev, below_of, above_of, lo, hi, near, noise, steps = (
        p.point,
        p.t,
        p.s,
        p.s0,
        p.t_prev,
        p.g_prev,
        p.below,
        p.above,
        p.lo,
        p.hi,
        p.near,
        p.noise,
        p.steps,
    )
    q_rho, q_i1, q_i2, q_w1, q_w2, q_j1, q_j2 = p.i_rho, p.i_1, p.i_2, p.w_1, p.w_2, p.j_1, p.j_2
    q_u1, q_u2, q_u3, q_u4, s_value, s_log = p.u_1, p.u_2, p.u_3, p.u_4, p.s_value, p.log_s
    xs, ks, fs, lines, weights, us = w.x, w.known, w.f, w.line, w.weight, w.u
    own_slope = np.empty(BLOCK)  # (P, s): the look-up's own slope at a point's first look-up
    n = 0  # the slots in use
    q = 0  # the next point of ``todo`` to take in
    while True:
        while n < BLOCK and q < n_todo:
            k = todo[q]
            q += 1
            ok[k] = False
            t0, s0 = root[k], slope[k]
            if not (math.isfinite(t0) and math.isfinite(s0) and max_polish > 0):  # s0 0: a touch
                continue
            m = node[k]
            end_1, end_2 = nodes[max(m - 5, 0)], nodes[min(m + 4, stride - 1)]
            lo[n], hi[n] = min(end_1, end_2), max(end_1, end_2)
            ulp = r.unit * max(1.0, abs(y[k]))
            near[n] = 3 * ulp
            noise[n] = r.noise_ulps * r.unit * max(r.noise_scale, abs(y[k]))
            point[n], t_of[n], s_of[n], s0_of[n] = k, t0, s0, s0
            below_of[n] = np.nan
            above_of[n] = np.nan
            steps[n] = 0
            if kind != RHO_P:  # nothing kept yet but the known input; the density cell of the grid's
                # segment (its nodes are the table's densities from the highest) is checked first
                q_rho[n] = stride - 1 - m
                q_i1[n], q_i2[n], q_j1[n], q_j2[n] = -1, -1, -1, -1
                e = real(known[k])
                s_value[n] = e
                s_log[n] = _log(e)
            n += 1
        if n == 0:
            break
        for b in range(n):
            x = math.exp(t_of[b])
            if float32:  # the look-up rounds its inputs to float32: step on those values only
                x = np.float64(np.float32(x))
                t_of[b] = math.log(x)
            xs[b] = x
            k = point[b]
            ks[b] = known[k]
            lines[b] = line[k]
            weights[b] = weight[k]
        if kind == P_S:
            _forward_s(t, c, w, n, p)
            _slopes_s(t, c, p, n, steps, own_slope)
        elif kind == RHO_P:
            _forward(t, kind, c, w, n, True)
        else:
            _forward_fixed(t, kind, c, w, n, p)
        kept = 0
        for b in range(n):
            k = point[b]
            it = steps[b]
            tk, s, s0, below, above = t_of[b], s_of[b], s0_of[b], below_of[b], above_of[b]
            near_k, noise_k, lo_k, hi_k = near[b], noise[b], lo[b], hi[b]
            g = math.log(fs[b]) - y[k]
            if it > 0:
                secant = (g - g_prev[b]) / (tk - t_prev[b])
                if math.isfinite(secant) and secant != 0:
                    s = secant
            elif kind == P_S:  # a Newton step on the look-up's own slope (inverse_grid.polish's first)
                own = own_slope[b]
                if math.isfinite(own) and own != 0:
                    s = own
            step = g / s
            if g < 0:
                below = tk
            if g > 0:
                above = tk
            t_next = tk - step
            size_g = abs(g)
            done = size_g <= near_k or abs(step) <= rel
            if it == 0:  # no step yet to see a jump across: the grid's slope only
                close = size_g <= noise_k or size_g <= 4 * rel * abs(s)
            else:
                width = abs(above - below)  # NaN until both sides are seen
                if not ((t_next - below) * (t_next - above) < 0) and width >= 0:
                    t_next = 0.5 * (below + above)
                done = done or width <= rel
                # within f's own noise (16 ulps of ln f) and no closer than half the last miss:
                # further steps chase noise
                settled = r.noise_ulps * (r.unit * max(1.0, abs(y[k])))
                done = done or (size_g <= settled and size_g >= 0.5 * abs(g_prev[b]))
                # a jump of the look-up: f changed across the last step by more than the grid's
                # slope and f's noise allow
                change = abs(g - g_prev[b])
                jump = change > r.steeper * abs(s0 * (tk - t_prev[b])) and change > noise_k
                close = size_g <= noise_k or (size_g <= 4 * rel * abs(s) and not jump)
            if done and close and size_g <= r.accept:
                x_out[k] = xs[b]
                ok[k] = True
                if kind == P_S:  # the state's u: u(rho, s) of this look-up
                    u_out[k] = us[b]
                elif kind == P_T:
                    u_out[k] = _u_of_T_at(t, c, b)
            more = it + 1 < max_polish
            if more and not done and math.isfinite(t_next) and t_next >= lo_k and t_next <= hi_k:
                point[kept], t_of[kept], s_of[kept], s0_of[kept] = k, t_next, s, s0
                t_prev[kept], g_prev[kept], below_of[kept], above_of[kept] = tk, g, below, above
                near[kept], noise[kept], lo[kept], hi[kept] = near_k, noise_k, lo_k, hi_k
                steps[kept] = it + 1
                if kind != RHO_P:
                    q_rho[kept], q_i1[kept], q_i2[kept] = q_rho[b], q_i1[b], q_i2[b]
                    q_w1[kept], q_w2[kept] = q_w1[b], q_w2[b]
                    q_u1[kept], q_u2[kept], q_u3[kept], q_u4[kept] = q_u1[b], q_u2[b], q_u3[b], q_u4[b]
                    q_j1[kept], q_j2[kept] = q_j1[b], q_j2[b]
                    s_value[kept], s_log[kept] = s_value[b], s_log[b]
                kept += 1
        n = kept


@numba.njit(nogil=True, cache=True, error_model="numpy")
def settle(t, g, checks, kind, cell_nodes, known, target, r, float32, x_out, u_out, flags_out, settled_out):
    """The points the grid settles (inverse_grid.solve_on_grid): x (u for (rho, P), else rho) with
    the pair's forward look-up at (x, known) equal to ``target`` (P, Pa), and 1 in ``settled_out``
    (2 where :func:`check_past` must look past the answer: the grid's error, ``checks``, does not
    rule out a return); elsewhere x NaN and settled 0 (those points are left to :func:`scan`);
    MULTIPLE_ROOTS in ``flags_out`` wherever the grid counts several roots, settled or not; u_out is
    the state's u of (P, s) and (P, T) where settled. The points go SUPER at a time through the
    grid, then through the polish: the grid and the tables then take turns in the cache."""
    error, unknown = checks
    has_error = error.shape[0] > 0
    values, nodes = g[0], g[3]
    stride = values.shape[1]
    top = 1
    while 2 * top <= stride - 1:
        top *= 2
    c = _scratch(t.c_tiny)
    w = _scratch_f()
    p = _window(t.c_tiny)
    use, line, last = np.empty(SUPER, np.int64), np.empty(SUPER, np.int64), np.empty(SUPER, np.int64)
    side, node, count = np.empty(SUPER, np.int64), np.empty(SUPER, np.int64), np.empty(SUPER, np.int64)
    todo, key, order = np.empty(SUPER, np.int64), np.empty(SUPER, np.int64), np.empty(SUPER, np.int64)
    bins = np.empty(max(stride, values.shape[0]) + 1, np.int64)
    weight, y, known_b = np.empty(SUPER), np.empty(SUPER), np.empty(SUPER)
    root, slope, x_b, u_b = np.empty(SUPER), np.empty(SUPER), np.empty(SUPER), np.empty(SUPER)
    ok = np.zeros(SUPER, np.bool_)
    clear = np.zeros(SUPER, np.uint8)
    work = (np.empty(SUPER), np.empty(SUPER), np.empty(SUPER, np.int64), np.empty(SUPER, np.int64))
    # the tables out of ``t`` before the loops (a tuple's arrays are counted each time it is used)
    grid, monotone, low, scale, grid_top, first = _density_index(t)  # unpacked before the loops
    for start in range(0, target.size, SUPER):
        size = min(SUPER, target.size - start)
        n_use = 0
        for k in range(size):
            at = start + k
            x_out[at] = np.nan
            u_out[at] = np.nan
            flags_out[at] = 0
            settled_out[at] = 0
            given = known[at]
            usable, j, wk, yk = _grid_point(
                kind, grid, monotone, low, scale, grid_top, first, cell_nodes, given, target[at], float32
            )
            if usable:
                use[n_use] = k
                n_use += 1
                line[k], weight[k], y[k], known_b[k] = j, wk, yk, given
            ok[k] = False
        _roots(
            g, top, use, n_use, line, weight, y, r.plateau, last, side, root, slope, node, count, clear, work
        )
        # the polish in the order of the density (each point's answer is its own whatever the
        # order): points looked up one after the other then read nearby rows of the tables
        bins[:] = 0
        for q in range(n_use):  # a counting sort
            k = use[q]
            key[q] = line[k] if kind == RHO_P else node[k]
            bins[key[q] + 1] += 1
        for b in range(1, bins.size):
            bins[b] += bins[b - 1]
        for q in range(n_use):
            order[bins[key[q]]] = use[q]
            bins[key[q]] += 1
        _polish(
            t,
            kind,
            c,
            w,
            p,
            r,
            float32,
            nodes,
            order,
            n_use,
            known_b,
            line,
            weight,
            y,
            root,
            slope,
            node,
            x_b,
            u_b,
            ok,
        )
        for _ in range(r.grid_brackets - 1):  # a jump of the look-up: the next crossings in turn
            n_todo = 0
            for q in range(n_use):
                k = use[q]
                if not ok[k] and count[k] > 1 and math.isfinite(root[k]):
                    root[k], slope[k], node[k] = _next_root(g, line[k], weight[k], y[k], node[k])
                    todo[n_todo] = k
                    n_todo += 1
            if n_todo == 0:
                break
            _polish(
                t,
                kind,
                c,
                w,
                p,
                r,
                float32,
                nodes,
                todo,
                n_todo,
                known_b,
                line,
                weight,
                y,
                root,
                slope,
                node,
                x_b,
                u_b,
                ok,
            )
        for q in range(n_use):
            k = use[q]
            flags_out[start + k] = MULTIPLE_ROOTS if count[k] > 1 else 0
            if ok[k]:
                x_out[start + k] = x_b[k]
                u_out[start + k] = u_b[k]
                settled_out[start + k] = 1
                if has_error and count[k] == 1 and not (clear[k] and _at_or_past(unknown, node[k], x_b[k])):
                    settled_out[start + k] = 2


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _at_or_past(unknown, m, x):
    """Whether the answer ``x`` is at or past node m - 1 (the start of the grid root's segment):
    then :func:`check_past` looks from node m + 1 on at the most, where the widened extremes of
    :func:`_roots` (``clear``) already rule a return out (no later bound is closer, and past one
    root the far side is the side opposite the start)."""
    if unknown[0] > unknown[unknown.size - 1]:
        return unknown[m - 1] >= x
    return unknown[m - 1] <= x


@numba.njit(nogil=True, cache=True, error_model="numpy")
def check_past(t, g, checks, kind, cell_nodes, known, target, r, float32, x, flags, settled):
    """The last step of inverse_grid.solve_on_grid: MULTIPLE_ROOTS in ``flags`` at the answered
    points ``x`` (finite, not flagged yet) where the look-up itself comes back to within the plateau
    of y, or across it, at a node past the answer's segment that the grid's error cannot rule out
    (NodeGrid.past_checks: up to r.checks such nodes, the furthest back first in units of that
    allowance).
    ``checks`` is the grid's (error, unknown); nothing to do where it has no error, nor
    at the points :func:`settle` settled with 1 in ``settled`` (it ruled the nodes out)."""
    error, unknown = checks
    if error.shape[0] == 0:
        return
    values, wide = g[0], g[2]  # wide[..., 1]: the widened extremes after each node
    stride = values.shape[1]
    decreasing = unknown[0] > unknown[stride - 1]
    c = _scratch(t.c_tiny)
    w = _scratch_f()
    owner = np.empty(BLOCK, np.int64)
    y_of, far_of, tol_of = np.empty(BLOCK), np.empty(BLOCK), np.empty(BLOCK)
    best_ratio, best_node = np.empty(r.checks), np.empty(r.checks, np.int64)
    grid, monotone, low, scale, grid_top, first = _density_index(t)  # unpacked before the loops
    n_block = 0
    for k in range(target.size + 1):
        if k < target.size:  # the point's nodes to look at, if any
            xk = x[k]
            if settled[k] == 1 or not math.isfinite(xk) or flags[k] & MULTIPLE_ROOTS:
                continue
            given = known[k]
            usable, j, wk, yk = _grid_point(
                kind, grid, monotone, low, scale, grid_top, first, cell_nodes, given, target[k], float32
            )
            if not usable:
                continue
            one = 1.0 - wk
            tol = r.plateau * max(1.0, abs(yk))
            lo, hi = 0, stride  # how many nodes are at or before the answer
            while lo < hi:
                mid = (lo + hi) >> 1
                if (unknown[mid] >= xk) if decreasing else (unknown[mid] <= xk):
                    lo = mid + 1
                else:
                    hi = mid
            past = lo
            if past == 0 or past + 1 >= stride:
                continue
            # the far side: v's at the node past the answer where the grid's error leaves no doubt,
            # else the side opposite the line's start
            gap = _mix(values, j, past, one, wk) - yk
            below = _mix(values, j, 0, one, wk) > yk
            if abs(gap) > tol + error[j, past]:
                below = gap < 0
            far = -1.0 if below else 1.0
            side, back_y = (1 if below else 0), far * yk + tol
            if _mix_at(wide, side, j, past + 1, 1, one, wk) > back_y:
                continue
            found = 0
            for m in range(past + 1, stride):  # the furthest back first, the earlier on a tie
                # none from here on where the widened extremes after m keep the line away
                if (m - past) % 16 == 0 and _mix_at(wide, side, j, m, 1, one, wk) > back_y:
                    break
                ratio = far * (_mix(values, j, m, one, wk) - yk) / (tol + error[j, m])
                if not ratio <= 1.0:
                    continue
                at = found
                while at > 0 and ratio < best_ratio[at - 1]:
                    at -= 1
                if at >= r.checks:
                    continue
                for b in range(min(found, r.checks - 1), at, -1):
                    best_ratio[b], best_node[b] = best_ratio[b - 1], best_node[b - 1]
                best_ratio[at], best_node[at] = ratio, m
                found = min(found + 1, r.checks)
            if n_block + found > BLOCK:  # no room: the block's look-ups first
                _check_block(t, kind, c, w, n_block, owner, y_of, far_of, tol_of, flags)
                n_block = 0
            for b in range(found):
                w.x[n_block], w.known[n_block] = unknown[best_node[b]], given
                owner[n_block], y_of[n_block], far_of[n_block], tol_of[n_block] = k, yk, far, tol
                n_block += 1
        elif n_block:
            _check_block(t, kind, c, w, n_block, owner, y_of, far_of, tol_of, flags)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _check_block(t, kind, c, w, n, owner, y_of, far_of, tol_of, flags):
    """The look-ups of :func:`check_past`'s block: MULTIPLE_ROOTS where one is back near y."""
    _forward(t, kind, c, w, n, False)
    for b in range(n):
        f = w.f[b]
        got = math.log(f) if f > 0 else (-np.inf if f == 0 else np.nan)
        if far_of[b] * (got - y_of[b]) <= tol_of[b]:
            flags[owner[b]] |= MULTIPLE_ROOTS


_GRID_LOCK = threading.Lock()
_KERNEL_GRIDS: weakref.WeakKeyDictionary[Any, tuple] = weakref.WeakKeyDictionary()


def grid_arrays(grid: Any) -> tuple:
    """The kernels' view of an :class:`~eostool.eos.inverse_grid.NodeGrid`: (values, before, after
    (with the widened extremes interleaved on a last axis where the grid has an error), x, the
    running extremes before each node at every SPAN_1-th and every SPAN_2-th node), made once per
    grid."""
    found = _KERNEL_GRIDS.get(grid)
    if found is None:
        with _GRID_LOCK:
            found = _KERNEL_GRIDS.get(grid)
            if found is None:
                # the extremes after each node interleaved with the widened ones (one cache line)
                after = grid.after[..., None]
                if grid.wide_after is not None:
                    after = np.stack([grid.after, grid.wide_after], axis=-1)
                found = (
                    *(frozen(a) for a in (grid.values, grid.before, after)),
                    frozen(grid.x, np.float64),
                )
                spans = (frozen(grid.before[:, :, ::SPAN_1]), frozen(grid.before[:, :, ::SPAN_2]))
                found = _KERNEL_GRIDS[grid] = (*found, *spans)
    return found


class Prepared(NamedTuple):
    """What :func:`solve` reads for one pair of one table, made once (:func:`prepare`)."""

    grid: tuple  # grid_arrays of the pair's NodeGrid
    checks: tuple  # its (error, unknown), empty where it has no error (check_past)
    cell_nodes: np.ndarray  # the nodes the known input's cell is found in
    scan_grid: np.ndarray  # the scan's values of the unknown (inverse.SCAN_POINTS over the limits)
    limits: tuple[float, float]
    rules: Rules


_PREPARED: weakref.WeakKeyDictionary[Any, dict] = weakref.WeakKeyDictionary()
_PREPARED_LOCK = threading.Lock()


def prepare(eos: Any, pair: tuple[str, str], limits: tuple[float, float] | None = None) -> Prepared:
    """What :func:`solve` reads for ``pair`` of ``eos`` (the tables, the grid, the known input's
    nodes, the scan's values of the unknown over ``limits``, the rules), made once per table and
    pair: called before threads start, the threads then only read it."""
    from eostool.eos import inverse, inverse_grid

    if limits is None:
        limits = inverse.bounds(eos)["u" if pair == ("rho", "P") else "rho"]
    limits = (float(limits[0]), float(limits[1]))
    kept = _PREPARED.get(eos)
    found = None if kept is None else kept.get((pair, limits))
    if found is not None:
        return found
    with _PREPARED_LOCK:
        tables_of(eos)
        lo, hi = limits
        grid = inverse_grid.grid_of(eos, pair)
        found = Prepared(
            grid_arrays(grid),
            _checks_of(grid),
            _cell_nodes(eos, pair),
            frozen(np.exp(np.linspace(np.log(lo), np.log(hi), inverse.SCAN_POINTS))),
            limits,
            rules(eos.precision == "float32", inverse_grid.noise_scale(eos)),
        )
        _PREPARED.setdefault(eos, {})[(pair, limits)] = found
    return found


def _checks_of(grid: Any) -> tuple:
    """The grid's (error, unknown) for :func:`check_past`: empty where it has no error."""
    if grid.error is None:
        return frozen(np.zeros((0, 0), grid.values.dtype)), frozen(np.zeros(0))
    return frozen(grid.error), frozen(grid.unknown, np.float64)


def _cell_nodes(eos: Any, pair: tuple[str, str]) -> np.ndarray:
    """The nodes the known input's cell is found in (unused for (rho, P): the look-up's own)."""
    from eostool.eos import inverse_grid

    if pair == ("P", "T"):
        return frozen(eos.prepared.log_T, np.float64)
    if pair == ("P", "s"):
        return frozen(inverse_grid._s_samples(eos))
    if pair == ("P", "u"):
        return frozen(inverse_grid._u_samples(eos))
    return frozen(np.zeros(2))


def solve(
    eos: Any,
    pair: tuple[str, str],
    known: np.ndarray,
    target: np.ndarray,
    limits: tuple[float, float],
    highest: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x (u for (rho, P), else rho; float64) with the pair's forward look-up at (x, ``known``) equal
    to ``target`` (P, Pa), the Flag ints, and the state's u (J/kg) as eostool.eos.inverse.state
    gives it (u(rho, s) at the answer for (P, s), u(rho, T) for (P, T), NaN where no answer), for a
    :class:`~eostool.eos.sesame.Sesame`: the grid of :mod:`eostool.eos.inverse_grid`, then the scan
    of :func:`eostool.eos.inverse.solve` for the points it leaves, as the numpy path solves them.
    The grid's polish gives the state's u of the points it settles (the u(rho, s) or u(rho, T) of
    its last look-up); the points left to the scan are looked up after it."""
    prepared = prepare(eos, pair, limits)
    float32 = eos.precision == "float32"
    kind = KINDS[pair]
    t = tables_of(eos)
    r = prepared.rules
    known = frozen(np.reshape(known, -1), np.float64)
    target = frozen(np.reshape(target, -1), np.float64)
    x = np.empty(target.size)
    u = np.empty(target.size)
    flags = np.empty(target.size, np.int64)
    settled = np.empty(target.size, np.uint8)
    checks, nodes = prepared.checks, prepared.cell_nodes
    settle(t, prepared.grid, checks, kind, nodes, known, target, r, float32, x, u, flags, settled)
    rest = np.flatnonzero(settled == 0)
    if rest.size:
        x_rest = np.empty(rest.size)
        flags_rest = np.empty(rest.size, np.int64)
        known_rest = frozen(known[rest])
        hi = prepared.limits[1]
        scan(
            t,
            kind,
            known_rest,
            frozen(target[rest]),
            prepared.scan_grid,
            hi,
            highest,
            float32,
            r,
            x_rest,
            flags_rest,
        )
        # where the grid counted several roots, so many there are, whichever the scan settles on
        several = (flags[rest] & MULTIPLE_ROOTS) * np.isfinite(x_rest)
        x[rest], flags[rest] = x_rest, flags_rest | several
        if kind in (P_S, P_T):
            u_rest = np.empty(rest.size)
            if kind == P_S:
                internal_energy_from_entropy(t, frozen(x_rest), known_rest, u_rest)
            else:
                solved = np.isfinite(x_rest)
                from_temperature(t, t.log_u, frozen(np.where(solved, x_rest, 1.0)), known_rest, u_rest)
                u_rest[~solved] = np.nan
            u[rest] = u_rest
    # the answers of one root: checked past them on the look-up, where the grid is not exact
    check_past(t, prepared.grid, checks, kind, nodes, known, target, r, float32, x, flags, settled)
    if kind == RHO_P:
        return x, flags, x
    if kind == P_U:
        return x, flags, known
    return x, flags, u
