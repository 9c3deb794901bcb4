"""The inverse look-ups of SESAME-style tables solved on the table's own structure (issue 21).

:func:`eostool.eos.inverse.solve` scans 24 values of the unknown per point; this module finds the
roots from a grid of the forward look-up's values instead, so that a solve costs a few forward
look-ups per point:

- a :class:`NodeGrid` holds ln f at nodes (lines j x nodes m, the unknown's ln x at the nodes); a point
  lies between lines j and j + 1 with weight w, where f is taken as (1 - w) V[j] + w V[j + 1], linear
  in ln x between nodes. For (P, T) the grid is the table itself (ln P at the (rho, T) nodes, lines the
  T nodes, w the T weight of the look-up), which is exactly the look-up's interpolant. For (rho, P) and
  (P, u) it is ln P(rho_i, u_k) at the density nodes and :data:`SAMPLES` values of u spaced evenly in
  ln u over the table's range (lines rho_i for (rho, P), u_k for (P, u)); for (P, s), ln P(rho_i,
  u(rho_i, s_k)) at as many values of s;
- the first node from the search's end (the lowest unknown for (rho, P), the highest density for the
  others) where the weighted line reaches the target is found by bisection on the running extremes of
  the two lines (weighted alike they bound the weighted line and never turn back), then checked node
  by node; whether the line comes back across the target after it, or back within
  :data:`PLATEAU_ULPS` of it, from the extremes after it (and, where they cannot rule it out, the last
  node where they do not). Several crossings, a node past the root's segment or before it within
  PLATEAU_ULPS of the target (a plateau, or a touch: the look-up's round-off cannot tell its roots
  apart), or a line that never crosses the target but touches it so, set ``MULTIPLE_ROOTS``, also
  where the scan then settles the point; a touch before the crossing is the preferred root (its
  first node is the polish's start);
- the grid's root is then polished on the forward look-up itself by secant steps in (ln x, ln f) (the
  first with the grid's slope, or a Newton step on the look-up's own slope where the caller gives it:
  (P, s), whose grid's guess misses by 4e-4 of ln P at the median, as its look-ups kink between the
  grid's nodes along an isentrope; bisection inside the bracket once both sides are seen) until f is
  within 3 of its ulps of the target, or within :data:`NOISE_ULPS` of them and no closer than half the
  last miss (a step then only chases f's round-off), or a step or the bracket is below two float32
  ulps of x (4 double ulps for float64 models), at most :data:`MAX_POLISH` look-ups; beyond f's
  round-off the point is a root only where f is continuous there (see :data:`NOISE_ULPS`). The answer
  is the last point looked up.

Where the grid's lines sample the known input ((P, u) and (P, s): 2048 values of u or s, while each
row's look-up is linear between its own T nodes, in ln u or ln s), the grid keeps how far the look-up
may stray from its lines (``NodeGrid.error``: at the row's T nodes between two lines; 0 in the
cells that hold none). An answer of one root is then checked past its segment: at up to
:data:`CHECKS` nodes where the grid, within that error, may come back to within PLATEAU_ULPS of the
target (the nearest first), the look-up itself is looked at; back across the target or that close
to it, the point has another root (two-phase plateaus, which the grid's lines smear by up to 1e-2
of ln P) and ``MULTIPLE_ROOTS`` is set. A second root between two density nodes whose look-ups both
stay on the far side (the look-up of (P, s) bends between nodes) is not seen.

Points the grid cannot answer (inputs outside its lines, a non-positive or non-finite target, no
root on the grid, a polish that leaves the grid segment by more than four segments, does not
converge or ends at a jump of the look-up) go to :func:`eostool.eos.inverse.solve`, which decides
them as before. Roots closer together than the grid's nodes are not told apart.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from eostool.eos.bracket import log
from eostool.model import FloatArray

IntArray = NDArray[np.intp]
#: The Flag bit of several roots (eostool.eos.base.Flag.MULTIPLE_ROOTS; not imported, as
#: :mod:`eostool.eos.inverse` imports this module; tests/test_inverse_grid.py checks they agree).
MULTIPLE_ROOTS = 8192
#: Values of u (or s) per density node in the grids of (rho, P), (P, u) and (P, s).
SAMPLES = 2048
#: Points solved on the grid at a time: small enough for the temporaries to stay in cache.
BLOCK = 1 << 15
#: Crossings of the grid tried in turn when the preferred one is a jump of the look-up (as
#: :data:`eostool.eos.inverse.MAX_BRACKETS`).
MAX_BRACKETS = 4
#: The version of the grids kept in a table's store: bumped when what they hold changes.
GRID_LAYOUT = 1
#: Forward look-ups at most per point in the polish.
MAX_POLISH = 16
#: A converged polish is a root where f is within its noise (NOISE_ULPS ulps of the larger of ln f
#: and the largest abs(ln P) of the table: the look-up interpolates terms that size), or within
#: what x's round-off allows at the secant's slope where f did not jump across the last step (by
#: more than its noise and STEEPER times the grid's slope predicts); and always within ACCEPT
#: (relative, as :data:`eostool.eos.inverse.ACCEPT`, the scan's own limit) of the target.
NOISE_ULPS = 16
STEEPER = 16
ACCEPT = 1e-3
#: A node beyond the root's segment this many ulps (of ln f in the model's precision) from the
#: target makes a plateau: several roots.
PLATEAU_ULPS = 8
#: Grids per model, kept as long as the model lives (keyed by the model object).
_GRIDS: weakref.WeakKeyDictionary[Any, dict[str, NodeGrid]] = weakref.WeakKeyDictionary()


@dataclass(frozen=True, eq=False)
class NodeGrid:
    """ln f at nodes: ``values[j, m]`` on line j at node m, whose unknown is ``x[m]`` (its ln; the nodes
    run from the end the preferred root is searched from, so ``x`` falls for the highest root), and
    the running extremes of each line: ``before_max[j, m]`` = max of values[j, :m + 1], ``before_min``,
    and ``after_max[j, m]`` = max of values[j, m:], ``after_min``."""

    values: FloatArray
    x: FloatArray
    before: FloatArray  # [running max, -running min] of values[j, :m + 1], stacked
    after: FloatArray  # [running min, -running max] of values[j, m:], stacked
    #: How far the look-up at node m may stray from the grid's line between lines j and j + 1
    #: (``error[j, m]``, ln f), where the lines sample the known input (None: the grid is exact there).
    error: FloatArray | None = None
    #: As ``after``, of each line widened by the error of the cells beside it: bounds of v -/+ error.
    wide_after: FloatArray | None = None
    #: The unknown itself (not its ln) at the nodes: where the look-up checks the grid.
    unknown: FloatArray | None = None

    @classmethod
    def build(
        cls,
        values: FloatArray,
        x: FloatArray,
        *,
        from_high: bool = False,
        dtype: Any = np.float64,
        error: FloatArray | None = None,
    ) -> NodeGrid:
        """The grid of ``values`` (lines x nodes, finite) at nodes ``x`` (increasing), searched from
        the highest node down when ``from_high``, held in ``dtype`` (a float32 model's grid in float32:
        half the memory, and its running extremes are those of the values held); ``error`` (cells
        between lines x nodes, ln f) bounds how far the look-up strays from the grid's lines."""
        values = np.asarray(values, dtype=dtype)
        x = np.asarray(x, np.float64)
        if from_high:
            values, x = values[:, ::-1], x[::-1]
            error = None if error is None else np.asarray(error)[:, ::-1]
        values = np.ascontiguousarray(values)
        before, after = _running(values, values)
        wide = None
        if error is not None:
            error = np.ascontiguousarray(error, dtype=dtype)
            beside = np.maximum(np.vstack([error[:1], error]), np.vstack([error, error[-1:]]))
            wide = _running(values - beside, values + beside)[1]
        return cls(values, x, before, after, error, wide, np.exp(x))

    def roots(
        self, line: IntArray, w: FloatArray, y: FloatArray, plateau: float = 0.0
    ) -> tuple[FloatArray, FloatArray, IntArray, IntArray]:
        """Per point (between lines ``line`` and ``line + 1`` with weight ``w`` in [0, 1], target ln f
        ``y``): the grid's first root ln x from the search end, the slope d ln f / d ln x there, the node
        after it, and how many roots the grid has (NaN root where none crosses; the crossings, and 2
        more where v is within ``plateau`` (relative to max(1, abs(y))) of y at a node past the root's
        segment or before it, or, where v never crosses y, at any node: a plateau or a touch of y,
        which the look-up's round-off may cross more than once). A touch before the crossing is the
        root returned: its first node, with the slope of the segment that ends there (0 on a
        plateau).

        The weighted line is v = (1 - w) V[j] + w V[j + 1]. From the first node's side of y, the first
        node m where v reaches y is found by bisection on the running extreme of the two lines (weighted
        alike it bounds v and never turns back), then checked at m and the next :data:`STEPS` nodes;
        a further root needs v back across y, or back within ``plateau`` of it, past m, which the
        weighted extremes after m rule out for most points. The rest are counted node by node."""
        n = line.size
        stride = self.values.shape[1]
        # within ``tol`` of y the look-up's round-off cannot tell a node from a root
        tol = plateau * np.maximum(1.0, np.abs(y))
        base = line * stride
        one = 1.0 - w
        flat = self.values.ravel()
        above = one * flat[base] + w * flat[base + stride] > y  # the start's side of y
        sign = np.where(above, -1.0, 1.0)
        signed_y = sign * y  # the bounds of the points above y are stored negated
        block = base + above * self.values.size

        def mix(table: FloatArray, node: IntArray, at: Any = None) -> FloatArray:
            if at is None:
                k = block + node
                return one * table[k] + w * table[k + stride]
            k = block[at] + node
            return one[at] * table[k] + w[at] * table[k + stride]

        # the last node before the bound reaches y (node 0, the start, never does): steps of 2^k
        before = self.before.ravel()
        last = np.zeros(n, dtype=np.intp)
        step = 1 << int(np.log2(stride - 1))
        while step:
            candidate = last + step
            ahead = np.minimum(candidate, stride - 1)
            last += step * ((mix(before, ahead) < signed_y) & (candidate < stride))
            step >>= 1
        node = last + 1
        count = np.zeros(n, dtype=np.intp)
        settled = np.zeros(n, dtype=bool)
        looking = np.flatnonzero(node < stride)
        for _ in range(STEPS):
            k = base[looking] + node[looking]
            hit = (
                sign[looking] * (one[looking] * flat[k] + w[looking] * flat[k + stride]) >= signed_y[looking]
            )
            settled[looking[hit]] = True
            looking = looking[~hit]
            node[looking] += 1
            looking = looking[node[looking] < stride]
        none = node >= stride  # no node reaches y: no root (the bound says so, or the steps ran out)
        uncertain = ~settled & ~none
        # another root: v back across y, or back within tol of it, at a node past the first root's
        # segment (a plateau, or a touch the look-up may cross), ruled out where the extremes after it
        # say so; else the last node where they do not is looked at: v there within tol is one
        after = self.after.ravel()
        back_y = signed_y + tol
        past = node + 1
        single = settled & ((past >= stride) | (mix(after, np.minimum(past, stride - 1)) > back_y))
        count[settled] = 1
        maybe = np.flatnonzero(settled & ~single)
        last = node[maybe]
        step = 1 << int(np.log2(stride - 1))
        while step and maybe.size:
            candidate = last + step
            ahead = np.minimum(candidate, stride - 1)
            last += step * ((mix(after, ahead, maybe) <= back_y[maybe]) & (candidate < stride))
            step >>= 1
        k = base[maybe] + last
        back = sign[maybe] * (one[maybe] * flat[k] + w[maybe] * flat[k + stride]) <= back_y[maybe]
        count[maybe[back]] = 3
        uncertain[maybe[~back]] = True
        # no crossing, but v within tol of y somewhere (the bound over the whole line says it may
        # be): a touch of y that the look-up's round-off may make a pair of roots
        touching = np.flatnonzero(none & (mix(before, np.full(n, stride - 1)) >= signed_y - tol))
        root = np.full(n, np.nan)
        slope = np.full(n, np.nan)
        if uncertain.any():
            node_u, count_u = self._count(line[uncertain], w[uncertain], y[uncertain], tol[uncertain])
            node[uncertain], count[uncertain] = node_u, count_u
            settled[uncertain] = node_u > 0
        if touching.size:
            count[touching] = self._count(line[touching], w[touching], y[touching], tol[touching])[1]
        found = np.flatnonzero(settled)
        # a touch before the root: v within tol of y at a node before the root's segment, which the
        # bound up to there rules out for most points; the first such node is the preferred root
        # (round-off cannot tell it from one), and the line has several
        lead = found[node[found] >= 2]
        lead = lead[mix(before, node[lead] - 2, lead) >= signed_y[lead] - tol[lead]]
        touch = np.full(n, -1, dtype=np.intp)
        touch[lead] = self._first_near(line[lead], w[lead], y[lead], tol[lead], node[lead] - 1)
        touched = found[touch[found] >= 0]
        count[touched] += 2
        node[touched] = np.maximum(touch[touched], 1)
        m = node[found]
        k = base[found] + m
        va = one[found] * flat[k - 1] + w[found] * flat[k - 1 + stride]
        vb = one[found] * flat[k] + w[found] * flat[k + stride]
        xa, xb = self.x[m - 1], self.x[m]
        with np.errstate(invalid="ignore", divide="ignore"):
            frac = np.clip((y[found] - va) / (vb - va), 0.0, 1.0)
            root[found] = xa + frac * (xb - xa)
            slope[found] = (vb - va) / (xb - xa)
        root[touched] = self.x[touch[touched]]
        node[~settled] = 0
        return root, slope, node, count

    def _lines(self, line: IntArray, w: FloatArray) -> FloatArray:
        """The weighted lines v = (1 - w) V[j] + w V[j + 1] of the points, node by node (points x nodes)."""
        return (1.0 - w)[:, None] * self.values[line] + w[:, None] * self.values[line + 1]

    def _wide_bound(
        self, line: IntArray, w: FloatArray, below: NDArray[np.bool_], node: IntArray
    ) -> FloatArray:
        """The widened extremes after ``node`` + 1, weighted as the line: a lower bound of v - error
        where the far side is above y (``below`` False), of -(v + error) where it is below."""
        lines, stride = self.values.shape
        k = (below * lines + line) * stride + np.minimum(node + 1, stride - 1)
        wide = self.wide_after.ravel()
        return (1.0 - w) * wide[k] + w * wide[k + stride]

    def _first_near(
        self, line: IntArray, w: FloatArray, y: FloatArray, tol: FloatArray, end: IntArray
    ) -> IntArray:
        """The first node before ``end`` (per point) where v is within ``tol`` of y, node by node; -1
        where none is."""
        first = np.full(line.size, -1, dtype=np.intp)
        nodes = np.arange(self.values.shape[1])
        for start in range(0, line.size, COUNT_BLOCK):
            part = slice(start, start + COUNT_BLOCK)
            v = self._lines(line[part], w[part])
            near = (np.abs(v - y[part][:, None]) <= tol[part][:, None]) & (
                nodes[None, :] < end[part][:, None]
            )
            first[part] = np.where(near.any(axis=1), np.argmax(near, axis=1), -1)
        return first

    def past_checks(
        self, line: IntArray, w: FloatArray, y: FloatArray, node: IntArray, plateau: float
    ) -> tuple[IntArray, FloatArray]:
        """Where the look-up must be looked at to tell whether the line comes back to y past a root
        whose segment ends at ``node``: up to :data:`CHECKS` nodes past it where v, within the grid's
        error (and ``plateau``, as :meth:`roots`), may be back across y from its side at ``node`` or
        that close to y, the furthest back first (in units of that allowance; the earlier node on a
        tie), -1 beyond them (all of them where the grid has no error: it is exact); and each point's
        far side of y: +1 where v at ``node`` is above y beyond the grid's error (or, within it, where
        the line starts below y), else -1."""
        n = line.size
        checks = np.full((n, CHECKS), -1, dtype=np.intp)
        far = np.ones(n)
        if self.error is None or n == 0:
            return checks, far
        stride = self.values.shape[1]
        tol = plateau * np.maximum(1.0, np.abs(y))
        one = 1.0 - w
        # the far side: v's at the node, where the grid's error leaves no doubt, else the side
        # opposite the line's start
        at = np.minimum(node, stride - 1)
        gap = one * self.values[line, at] + w * self.values[line + 1, at] - y
        start = one * self.values[line, 0] + w * self.values[line + 1, 0] > y
        sure = np.abs(gap) > tol + self.error[line, at]
        below = np.where(sure, gap < 0, start)
        far = np.where(below, -1.0, 1.0)
        bound = self._wide_bound(line, w, below, node)
        maybe = np.flatnonzero((node > 0) & (node + 1 < stride) & (bound <= far * y + tol))
        nodes = np.arange(stride)
        for start_at in range(0, maybe.size, COUNT_BLOCK):
            part = maybe[start_at : start_at + COUNT_BLOCK]
            j = line[part]
            v = self._lines(j, w[part])
            with np.errstate(invalid="ignore"):
                back = far[part][:, None] * (v - y[part][:, None]) / (tol[part][:, None] + self.error[j])
            back[(nodes[None, :] <= node[part][:, None]) | ~(back <= 1.0)] = np.inf
            order = np.argsort(back, axis=1, kind="stable")[:, :CHECKS]
            found = np.isfinite(np.take_along_axis(back, order, axis=1))
            checks[part] = np.where(found, order, -1)
        return checks, far

    def clear_past(
        self, line: IntArray, w: FloatArray, y: FloatArray, node: IntArray, plateau: float
    ) -> NDArray[np.bool_]:
        """Whether the grid rules out a return of the line to within its error (and ``plateau``) of y
        at every node after ``node`` (that of a single root's crossing, whose far side is the side
        opposite the line's start), by the widened extremes after it: then :meth:`past_checks` finds
        nothing from any later node either."""
        start = (1.0 - w) * self.values[line, 0] + w * self.values[line + 1, 0] > y
        far = np.where(start, -1.0, 1.0)
        bound = self._wide_bound(line, w, start, node)
        return (node + 1 >= self.values.shape[1]) | (bound > far * y + plateau * np.maximum(1.0, np.abs(y)))

    def _count(
        self, line: IntArray, w: FloatArray, y: FloatArray, tol: FloatArray
    ) -> tuple[IntArray, IntArray]:
        """The first node past the first crossing of y, and the number of roots, node by node: the
        crossings, and 2 more where v is within ``tol`` of y at a node past the first crossing's
        segment (or anywhere, where it does not cross)."""
        node = np.zeros(line.size, dtype=np.intp)
        count = np.zeros(line.size, dtype=np.intp)
        nodes = np.arange(self.values.shape[1])
        for start in range(0, line.size, COUNT_BLOCK):
            part = slice(start, start + COUNT_BLOCK)
            v = self._lines(line[part], w[part])
            side = v > y[part][:, None]
            change = side[:, 1:] != side[:, :-1]
            crossings = change.sum(axis=1)
            node[part] = np.where(crossings > 0, np.argmax(change, axis=1) + 1, 0)
            near = np.abs(v - y[part][:, None]) <= tol[part][:, None]
            past = nodes > np.where(crossings > 0, node[part], -1)[:, None]
            count[part] = crossings + 2 * (near & past).any(axis=1)
        return node, count

    def next_root(
        self, line: IntArray, w: FloatArray, y: FloatArray, node: IntArray
    ) -> tuple[FloatArray, FloatArray, IntArray]:
        """As :meth:`roots` (root, slope, node past it; NaN and 0 where none) for the first crossing
        of y after the crossing that ends at ``node``, node by node (for a few points)."""
        root = np.full(line.size, np.nan)
        slope = np.full(line.size, np.nan)
        after = np.zeros(line.size, dtype=np.intp)
        stride = self.values.shape[1]
        # the nodes from the crossing on, a window at a time (the next crossing is mostly near)
        todo = np.arange(line.size)
        start = node.copy()  # the pairs of nodes (start, start + 1) after the crossing
        while todo.size:
            cols = np.minimum(start[todo, None] + np.arange(WINDOW + 1), stride - 1)
            j = line[todo, None]
            v = (1.0 - w[todo, None]) * self.values[j, cols] + w[todo, None] * self.values[j + 1, cols]
            side = v > y[todo, None]
            change = side[:, 1:] != side[:, :-1]
            has = change.any(axis=1)
            c = np.argmax(change, axis=1)
            rows = np.arange(c.size)
            m = cols[rows, c + 1]
            va, vb = v[rows, c], v[rows, c + 1]
            xa, xb = self.x[m - 1], self.x[m]
            with np.errstate(invalid="ignore", divide="ignore"):
                frac = np.clip((y[todo] - va) / (vb - va), 0.0, 1.0)
                root[todo] = np.where(has, xa + frac * (xb - xa), np.nan)
                slope[todo] = (vb - va) / (xb - xa)
            after[todo] = np.where(has, m, 0)
            start[todo] += WINDOW
            todo = todo[~has & (start[todo] < stride - 1)]
        return root, slope, after


#: Nodes checked one by one after the bisection on the running extremes.
STEPS = 3
#: Nodes past a root at most where the look-up checks whether the line comes back to the target.
CHECKS = 4
#: Nodes looked at a time for the next crossing.
WINDOW = 64
#: Points counted node by node at a time (each holds a row of the grid).
COUNT_BLOCK = 4096


def _running(low: FloatArray, high: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The running extremes of lines (lines x nodes): [running max of ``high``, -running min of
    ``low``] up to each node, and [running min of ``low``, -running max of ``high``] from it on."""
    before = np.stack([np.maximum.accumulate(high, axis=1), -np.minimum.accumulate(low, axis=1)])
    after = np.stack(
        [np.minimum.accumulate(low[:, ::-1], axis=1), -np.maximum.accumulate(high[:, ::-1], axis=1)]
    )
    return before, np.ascontiguousarray(after[:, :, ::-1])


def grids(eos: Any, name: str, make: Callable[[], NodeGrid]) -> NodeGrid:
    """The grid ``name`` of ``eos``, made by ``make`` the first time it is asked for."""
    kept = _GRIDS.setdefault(eos, {})
    if name not in kept:
        kept[name] = make()
    return kept[name]


def polish(
    f: Callable[[IntArray, FloatArray], FloatArray],
    index: IntArray,
    y: FloatArray,
    t0: FloatArray,
    slope: FloatArray,
    t_lo: FloatArray,
    t_hi: FloatArray,
    *,
    float32: bool,
    scale: float = 1.0,
    first: Callable[[IntArray, FloatArray], tuple[FloatArray, FloatArray]] | None = None,
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """x with ln f(x) = y per point, by secant steps in ln x on the forward look-up ``f(i, x)`` from
    the grid's root t0 = ln x0 and slope, kept inside the bracket of the points looked up on either
    side of y once there are both (a bisection where a step leaves it) and inside [t_lo, t_hi].
    Returns x (the last value looked up, NaN where none converged) and whether each point converged:
    the look-up within a few of its own ulps of y, or a step or bracket below two float32 ulps of x
    (four double ulps for float64 models) where the look-up is continuous; at most
    :data:`MAX_POLISH` look-ups. ``first(i, x)``, where given, is f with its own slope d ln f / d ln x
    at x: the first step is then a Newton step on that slope (where it is finite and not 0) rather
    than a secant on the grid's."""
    n = t0.size
    rel = 2.0**-22 if float32 else 4 * 2.0**-52
    # the look-up interpolates ln f in its precision: closer than a few of its ulps it cannot say
    ulp = (2.0**-23 if float32 else 2.0**-52) * np.maximum(1.0, np.abs(y))
    near = 3 * ulp
    # float32 weights carry ~1e-5 of ln f (a weight's ulp over a narrow cell), and the interpolated
    # terms (as large as ``scale``, the largest abs(ln P) of the table) their own round-off: what f wanders by
    noise = NOISE_ULPS * (2.0**-23 if float32 else 2.0**-52) * np.maximum(scale, np.abs(y))
    settled = NOISE_ULPS * ulp
    x_out = np.full(n, np.nan)
    ok = np.zeros(n, dtype=bool)
    active = np.flatnonzero(np.isfinite(t0) & np.isfinite(slope))  # slope 0: a touch, settled or not
    # what each point still looking needs, cut down with it
    t, s0 = t0[active], slope[active]
    s = s0
    at, y_a, near_a, noise_a = index[active], y[active], near[active], noise[active]
    settled_a = settled[active]
    lo_a, hi_a = t_lo[active], t_hi[active]
    t_prev = g_prev = None
    below = np.full(active.size, np.nan)  # the last ln x looked up with f under y, and over it
    above = np.full(active.size, np.nan)
    for _ in range(MAX_POLISH):
        if active.size == 0:
            break
        x = np.exp(t)
        if float32:  # the look-up rounds its inputs to float32: step on those values only
            x = x.astype(np.float32)
            t = np.log(x, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            if t_prev is None and first is not None:
                value, own = first(at, x)
                s = np.where(np.isfinite(own) & (own != 0), own, s)
            else:
                value = f(at, x)
            g = np.log(value, dtype=np.float64)
            g -= y_a
            if t_prev is not None:
                secant = (g - g_prev) / (t - t_prev)
                s = np.where(np.isfinite(secant) & (secant != 0), secant, s)
            step = g / s
        below = np.where(g < 0, t, below)
        above = np.where(g > 0, t, above)
        t_next = t - step
        size = np.abs(g)
        done = (size <= near_a) | (np.abs(step) <= rel)
        if t_prev is None:  # no step yet to see a jump across: the grid's slope only
            close = (size <= noise_a) | (size <= 4 * rel * np.abs(s))
        else:
            width = np.abs(above - below)  # NaN until both sides are seen
            outside = ~((t_next - below) * (t_next - above) < 0) & (width >= 0)
            t_next = np.where(outside, 0.5 * (below + above), t_next)
            done |= width <= rel
            # within f's own noise and no closer than half the last miss: further steps chase noise
            done |= (size <= settled_a) & (size >= 0.5 * np.abs(g_prev))
            # a step also vanishes at a jump of the look-up, where the secant's slope blows up: f
            # changed across the last step by more than the grid's slope and f's noise allow
            change = np.abs(g - g_prev)
            jump = (change > STEEPER * np.abs(s0 * (t - t_prev))) & (change > noise_a)
            # beyond f's noise (a steep f, which float32 ln x resolves coarsely): a root where the
            # secant's slope explains the miss by x's round-off and f did not jump
            close = (size <= noise_a) | ((size <= 4 * rel * np.abs(s)) & ~jump)
        good = done & close & (size <= ACCEPT)
        x_out[active[good]] = x[good]
        ok[active[good]] = True
        keep = np.flatnonzero(~done & np.isfinite(t_next) & (t_next >= lo_a) & (t_next <= hi_a))
        active, at, t_prev, g_prev, t, s, s0 = (a[keep] for a in (active, at, t, g, t_next, s, s0))
        y_a, near_a, noise_a, lo_a, hi_a = (a[keep] for a in (y_a, near_a, noise_a, lo_a, hi_a))
        settled_a = settled_a[keep]
        below, above = below[keep], above[keep]
    return x_out, ok


def solve_on_grid(
    grid: NodeGrid,
    line: IntArray,
    w: FloatArray,
    target: FloatArray,
    f: Callable[[IntArray, FloatArray], FloatArray],
    fallback: Callable[[IntArray], tuple[FloatArray, FloatArray]],
    *,
    float32: bool,
    usable: NDArray[np.bool_],
    scale: float = 1.0,
    first: Callable[[IntArray, FloatArray], tuple[FloatArray, FloatArray]] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """x (the unknown, not its log) with f(i, x) = target per point, and the Flag ints, as
    :func:`eostool.eos.inverse.solve` promises; points not ``usable`` on the grid (or that it cannot
    settle) are handed to ``fallback(indices)``, which returns their x and flags; ``scale`` (at least 1)
    is the size of the terms f interpolates, as :func:`noise_scale`; ``first`` is f with its slope, for
    the polish's first step (see :func:`polish`)."""
    n = target.size
    x_out = np.full(n, np.nan)
    flags = np.zeros(n, dtype=np.int64)
    with np.errstate(divide="ignore", invalid="ignore"):
        y = np.log(target)
    usable = usable & np.isfinite(y) & (w >= 0) & (w <= 1)
    # the polish may leave the grid's segment by four segments on either side (the grid is not exact)
    x_nodes = grid.x
    plateau = PLATEAU_ULPS * (2.0**-23 if float32 else 2.0**-52)

    def polish_at(where: IntArray, root: FloatArray, slope: FloatArray, node: IntArray) -> NDArray[np.bool_]:
        ends = x_nodes[np.maximum(node - 5, 0)], x_nodes[np.minimum(node + 4, x_nodes.size - 1)]
        lo, hi = np.minimum(*ends), np.maximum(*ends)
        x, ok = polish(f, where, y[where], root, slope, lo, hi, float32=float32, scale=scale, first=first)
        ok &= np.isfinite(root)
        x_out[where[ok]] = x[ok]
        return ok

    def settle(on: IntArray) -> IntArray:
        """Solve the points ``on`` on the grid; the ones it settled."""
        # the grid a block at a time, so that its temporaries stay in cache (as the look-ups do);
        # the polish at once (the look-ups cut their inputs into blocks themselves)
        blocks = np.array_split(on, -(-on.size // BLOCK))
        parts = [grid.roots(line[b], w[b], y[b], plateau) for b in blocks]
        root, slope, node, count = (np.concatenate(group) for group in zip(*parts, strict=True))
        ok = polish_at(on, root, slope, node)
        several[on] = count > 1
        flags[on[ok & several[on]]] |= MULTIPLE_ROOTS
        # where the preferred crossing is a jump of the look-up, the next ones, as the scan tries them
        retry = np.flatnonzero(~ok & (count > 1) & np.isfinite(root))
        for _ in range(MAX_BRACKETS - 1):
            if retry.size == 0:
                break
            where = on[retry]
            root_r, slope_r, node_r = grid.next_root(line[where], w[where], y[where], node[retry])
            ok_r = polish_at(where, root_r, slope_r, node_r)
            flags[where[ok_r]] |= MULTIPLE_ROOTS
            ok[retry[ok_r]] = True
            node[retry] = node_r
            retry = retry[~ok_r & np.isfinite(root_r)]
        if grid.error is not None:
            # one root, answered at or past its segment, which the grid's widened bound keeps
            # single: comes_back would find no node to look at
            single = np.flatnonzero(ok & (count == 1))
            where, m = on[single], node[single]
            keep = grid.clear_past(line[where], w[where], y[where], m, plateau)
            start = grid.unknown[m - 1]
            decreasing = grid.unknown[0] > grid.unknown[-1]
            at_or_past = (start >= x_out[where]) if decreasing else (start <= x_out[where])
            cleared[where[keep & at_or_past]] = True
        return on[ok]

    def comes_back(solved: IntArray) -> IntArray:
        """Of the points ``solved`` (answered, on the grid), the indices (into ``solved``) of those
        where the look-up itself comes back to within ``plateau`` of y, or across it, at a node past
        the answer's segment that the grid's error cannot rule out (NodeGrid.past_checks): a second
        root that the grid's lines of the known input did not resolve."""
        if grid.error is None or solved.size == 0:
            return solved[:0]
        # the first node past the answer (the nodes run from the search's end)
        unknown = grid.unknown
        x = x_out[solved]
        if unknown[0] > unknown[-1]:  # how many nodes are at or before x
            past = np.searchsorted(-unknown, -x, side="right")
        else:
            past = np.searchsorted(unknown, x, side="right")
        checks, far = grid.past_checks(line[solved], w[solved], y[solved], past, plateau)
        rows, cols = np.nonzero(checks >= 0)
        where = solved[rows]
        with np.errstate(divide="ignore", invalid="ignore"):
            got = np.log(f(where, unknown[checks[rows, cols]]))
        back = far[rows] * (got - y[where]) <= plateau * np.maximum(1.0, np.abs(y[where]))
        return np.unique(rows[back])

    several = np.zeros(n, dtype=bool)  # the grid's count of roots is more than one
    cleared = np.zeros(n, dtype=bool)  # settled with one root that the grid's bound keeps single
    on = np.flatnonzero(usable)
    settled = settle(on) if on.size else on
    rest = np.setdiff1d(np.arange(n), settled, assume_unique=True)
    if rest.size:
        x_rest, flags_rest = fallback(rest)
        # the scan's samples are coarser than the grid: where the grid saw several roots, so many
        # there are, whichever the scan settles on
        found = np.isfinite(x_rest) & several[rest]
        flags_rest[found] |= MULTIPLE_ROOTS
        x_out[rest], flags[rest] = x_rest, flags_rest
    # the answers of one root: checked past them on the look-up, where the grid is not exact
    solved = np.flatnonzero(usable & ~cleared & np.isfinite(x_out) & (flags & MULTIPLE_ROOTS == 0))
    flags[solved[comes_back(solved)]] |= MULTIPLE_ROOTS
    return x_out, flags


# ---------------------------------------------------------------------------------------------
# The grids of a SESAME-style table (eostool.eos.sesame.Sesame)
# ---------------------------------------------------------------------------------------------
#: The pairs this module solves, with the grid each uses.
PAIRS = {("rho", "P"): "rho-P", ("P", "u"): "P-u", ("P", "s"): "P-s", ("P", "T"): "P-T"}


def applies(eos: Any, pair: tuple[str, str]) -> bool:
    """Whether ``pair`` of ``eos`` is solved here: a SESAME-style table (it has ``prepared``)."""
    return pair in PAIRS and getattr(eos, "prepared", None) is not None and hasattr(eos, "num_T")


#: The ln f that :func:`_log_finite` puts for a look-up's floor (0, NaN) or overflow (inf), by size.
STAND_IN = 1e3


def _log_finite(values: FloatArray) -> FloatArray:
    """ln of positive values; 0, inf and NaN (a look-up's floor or overflow) become finite stand-ins
    far outside any table's range, so that the runs stay defined."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.nan_to_num(np.log(values), nan=-STAND_IN, posinf=STAND_IN, neginf=-STAND_IN)


def _samples(lo: float, hi: float) -> FloatArray:
    return np.linspace(np.log(lo), np.log(hi), SAMPLES)


def _rho_nodes(eos: Any) -> FloatArray:
    return np.asarray(eos.prepared.rho, np.float64)


def _u_samples(eos: Any) -> FloatArray:
    return _samples(*eos.state_bounds()["u"])


def _s_samples(eos: Any) -> FloatArray:
    s = np.asarray(eos.prepared.s, np.float64)
    s = s[np.isfinite(s) & (s > 0)]
    return _samples(float(s.min()), float(s.max()))


def _P_rho_u(eos: Any) -> FloatArray:
    """ln P(rho_i, u_k) at the density nodes and the u samples (lines rho_i)."""
    rho = _rho_nodes(eos)
    u = np.exp(_u_samples(eos))
    return _log_finite(eos.pressure(np.repeat(rho, u.size), np.tile(u, rho.size)).reshape(rho.size, u.size))


def _P_rho_s(eos: Any) -> FloatArray:
    """ln P(rho_i, u(rho_i, s_k)) at the density nodes and the s samples (lines rho_i)."""
    rho = _rho_nodes(eos)
    s = np.exp(_s_samples(eos))
    rho_all = np.repeat(rho, s.size)
    u = eos.internal_energy_from_entropy(rho_all, np.tile(s, rho.size))
    return _log_finite(eos.pressure(rho_all, u).reshape(rho.size, s.size))


def _make(eos: Any, name: str) -> NodeGrid:
    prep = eos.prepared
    log_rho = np.log(_rho_nodes(eos))
    dtype = prep.log_P.dtype
    if name == "P-T":
        return NodeGrid.build(prep.log_P.T, log_rho, from_high=True, dtype=dtype)
    # the look-ups on the grid cost about a second for a large table: kept in the table's store
    key = f"inverse-grid-{'P-s' if name == 'P-s' else 'P-u'}-{eos.precision}-{SAMPLES}-v{GRID_LAYOUT}"
    store = getattr(eos, "store", None)
    kept = store.load(key) if store is not None else None
    values = None if kept is None else kept.get("values")
    if values is None or np.shape(values) != (prep.rho.size, SAMPLES):
        values = (_P_rho_s(eos) if name == "P-s" else _P_rho_u(eos)).astype(dtype)
        if store is not None:
            store.save(key, {"values": values})
    if name == "rho-P":
        return NodeGrid.build(values, _u_samples(eos), dtype=dtype)
    # P-u, P-s: lines of u (or s), nodes of rho
    samples, vertices = (_s_samples(eos), prep.log_s) if name == "P-s" else (_u_samples(eos), prep.log_u)
    error = _sampling_error(values, samples, np.asarray(vertices, np.float64), prep.log_P)
    return NodeGrid.build(values.T, log_rho, from_high=True, dtype=dtype, error=error.T)


def _sampling_error(values: FloatArray, samples: FloatArray, vertices: FloatArray, log_P: Any) -> FloatArray:
    """How far each row's look-up strays from the grid between two samples of the known input
    (rows x cells, ln P): at a density node the look-up of ln P is linear in ln u (or ln s) between
    the row's own T nodes, ``vertices`` (rows x T nodes) with ln P ``log_P`` there, so between two
    samples it departs from the grid's straight line most at those vertices.

    ``values`` is the grid (rows x samples, ln P at the evenly spaced ``samples``); cells beside a
    stand-in of the grid (a floor or an overflow) and vertices that are not finite are left at 0, and
    so are the cells beyond a row's last T node, where the look-up extrapolates."""
    rows, count = values.shape
    error = np.zeros((rows, count - 1))
    spacing = (samples[-1] - samples[0]) / (count - 1)
    log_P = np.asarray(log_P, np.float64)
    with np.errstate(invalid="ignore"):
        place = (vertices - samples[0]) / spacing
    inside = np.isfinite(place) & np.isfinite(log_P) & (place > 0) & (place < count - 1)
    row, _ = np.nonzero(inside)
    place = place[inside]
    cell = np.minimum(place.astype(np.intp), count - 2)
    t = place - cell
    low, high = values[row, cell].astype(np.float64), values[row, cell + 1].astype(np.float64)
    real = (np.abs(low) < STAND_IN) & (np.abs(high) < STAND_IN)
    gap = np.abs(log_P[inside] - ((1.0 - t) * low + t * high))
    np.maximum.at(error, (row[real], cell[real]), gap[real])
    return error


def grid_of(eos: Any, pair: tuple[str, str]) -> NodeGrid:
    """The grid that solves ``pair`` of ``eos``, made the first time it is asked for."""
    name = PAIRS[pair]
    return grids(eos, name, lambda: _make(eos, name))


def _uniform_cell(nodes: FloatArray, v: FloatArray) -> tuple[IntArray, FloatArray]:
    """As :func:`_cell` for nodes spaced evenly, by arithmetic rather than a search."""
    spacing = (nodes[-1] - nodes[0]) / (nodes.size - 1)
    with np.errstate(invalid="ignore"):
        place = (v - nodes[0]) / spacing
        i = np.clip(np.nan_to_num(np.floor(place), nan=0.0), 0, nodes.size - 2).astype(np.intp)
        return i, (v - nodes[i]) / (nodes[i + 1] - nodes[i])


def _cell(nodes: FloatArray, v: FloatArray) -> tuple[IntArray, FloatArray]:
    """The cell of ``nodes`` (increasing) each v lies in, and its weight (outside [0, 1] beyond the
    ends; NaN for equal nodes)."""
    i = np.clip(np.searchsorted(nodes, v, side="right") - 1, 0, nodes.size - 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        return i, (v - nodes[i]) / (nodes[i + 1] - nodes[i])


def sesame_solve(
    eos: Any,
    pair: tuple[str, str],
    known: FloatArray,
    target: FloatArray,
    f: Callable[[IntArray, FloatArray], FloatArray],
    fallback: Callable[[IntArray], tuple[FloatArray, FloatArray]],
    *,
    float32: bool,
    first: Callable[[IntArray, FloatArray], tuple[FloatArray, FloatArray]] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """The unknown of ``pair`` (u for (rho, P), else rho) where ``f`` meets ``target`` (P, Pa), with
    Flag ints; ``known`` is the pair's other input (rho, u, s or T in SI); ``first`` is f with its
    slope, where there is one (see :func:`polish`)."""
    grid = grid_of(eos, pair)
    name = PAIRS[pair]
    if float32:  # the look-up's own input
        known = known.astype(np.float32).astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        log_known = np.log(known)
    if name == "rho-P" and hasattr(eos, "_rho_cell"):  # the look-up's own bucketed search: faster
        with np.errstate(divide="ignore", invalid="ignore"):
            line, w = eos._rho_cell(log(known.astype(eos.dtype)))
        w = w.astype(np.float64)
    elif name == "rho-P":
        line, w = _cell(np.log(_rho_nodes(eos)), log_known)
    elif name == "P-T":
        line, w = _cell(np.asarray(eos.prepared.log_T, np.float64), log_known)
    else:
        line, w = _uniform_cell(_s_samples(eos) if name == "P-s" else _u_samples(eos), log_known)
    usable = np.isfinite(w) & (known > 0) & (target > 0)
    scale = noise_scale(eos)
    return solve_on_grid(
        grid, line, w, target, f, fallback, float32=float32, usable=usable, scale=scale, first=first
    )


def noise_scale(eos: Any) -> float:
    """The size of the terms a SESAME-style table's P look-ups interpolate: its largest finite abs(ln P)
    (at least 1), which sets how far their float32 round-off lets ln P wander (the polish's noise)."""
    found = _SCALES.get(eos)
    if found is None:
        log_P = np.asarray(eos.prepared.log_P, np.float64)
        finite = np.abs(log_P[np.isfinite(log_P)])
        found = _SCALES[eos] = max(1.0, float(finite.max())) if finite.size else 1.0
    return found


_SCALES: weakref.WeakKeyDictionary[Any, float] = weakref.WeakKeyDictionary()
