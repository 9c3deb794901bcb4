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
- the segments between nodes are grouped, once per pair of lines, into runs where both lines rise (or
  both fall): inside a run the weighted line is monotone for any w in [0, 1], so a run holds a root
  when the target lies between its end values, and a bisection over its segments finds it. Two or
  more runs with a root: ``MULTIPLE_ROOTS``, and the lowest root (rho, P) or the highest (P, *) is
  taken, as :mod:`eostool.eos.inverse` documents;
- the grid's root is then polished on the forward look-up itself by secant steps in (ln x, ln f)
  (the first with the grid's slope) until a step is below two float32 ulps of x (4 double ulps for
  float64 models), at most :data:`MAX_POLISH` look-ups; the answer is the last point looked up.

Points the grid cannot answer (inputs outside its lines, a non-positive or non-finite target, no
run with a root, a polish that leaves the grid segment or does not converge: a jump of the look-up)
go to :func:`eostool.eos.inverse.solve`, which decides them as before. Roots closer together than the
grid's nodes are not told apart.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from eostool.model import FloatArray

IntArray = NDArray[np.intp]
#: Values of u (or s) per density node in the grids of (rho, P), (P, u) and (P, s).
SAMPLES = 1024
#: Forward look-ups at most per point in the polish.
MAX_POLISH = 5
#: Grids per model, kept as long as the model lives (keyed by the model object).
_GRIDS: weakref.WeakKeyDictionary[Any, dict[str, NodeGrid]] = weakref.WeakKeyDictionary()


@dataclass(frozen=True, eq=False)
class NodeGrid:
    """ln f at nodes: ``values[j, m]`` on line j at node m, whose unknown is ``x[m]`` (its ln); and the
    runs of each pair of lines (j, j + 1): segments ``run_start[j, r]`` .. ``run_stop[j, r]`` (inclusive,
    segment m joins nodes m and m + 1), ``num_runs[j]`` of them."""

    values: FloatArray
    x: FloatArray
    run_start: IntArray
    run_stop: IntArray
    num_runs: IntArray
    longest: int  # segments in the longest run

    @classmethod
    def build(cls, values: FloatArray, x: FloatArray) -> NodeGrid:
        """The grid of ``values`` (lines x nodes, finite) at nodes ``x`` with its runs."""
        values = np.ascontiguousarray(values, dtype=np.float64)
        rise = np.diff(values, axis=1)
        a, b = rise[:-1], rise[1:]  # the two lines of each pair
        up, down = (a >= 0) & (b >= 0), (a <= 0) & (b <= 0)
        # 1 rising, -1 falling, 0 flat, 2 mixed (the lines disagree: a run of its own)
        label = np.where(up & down, 0, np.where(up, 1, np.where(down, -1, 2)))
        label = _fill_flat(label)  # a flat segment keeps its run monotone: it joins its neighbour's
        new = np.ones(label.shape, dtype=bool)
        new[:, 1:] = (label[:, 1:] != label[:, :-1]) | (label[:, 1:] == 2)
        num_runs = new.sum(axis=1)
        rows, starts = np.nonzero(new)
        stops = np.empty_like(starts)
        stops[:-1] = starts[1:] - 1
        last = np.ones(starts.size, dtype=bool)
        last[:-1] = rows[1:] != rows[:-1]
        stops[last] = label.shape[1] - 1
        slot = np.arange(starts.size) - np.repeat(np.cumsum(num_runs) - num_runs, num_runs)
        width = int(num_runs.max())
        run_start = np.zeros((label.shape[0], width), dtype=np.intp)
        run_stop = np.zeros((label.shape[0], width), dtype=np.intp)
        run_start[rows, slot] = starts
        run_stop[rows, slot] = stops
        longest = int((stops - starts).max()) + 1
        return cls(values, np.asarray(x, np.float64), run_start, run_stop, num_runs.astype(np.intp), longest)

    def roots(
        self, line: IntArray, w: FloatArray, y: FloatArray, *, highest: bool
    ) -> tuple[FloatArray, FloatArray, IntArray, IntArray]:
        """Per point (between lines ``line`` and ``line + 1`` with weight ``w`` in [0, 1], target ln f
        ``y``): the grid's root ln x (the lowest, or the highest), the slope d ln f / d ln x there, the
        segment it is in, and how many runs hold a root (0: NaN root)."""
        n = line.size
        flat = self.values.ravel()
        stride = self.values.shape[1]
        base = line * stride

        def mixed(node: IntArray, where: Any = slice(None)) -> FloatArray:
            k = base[where] + node
            return (1 - w[where]) * flat[k] + w[where] * flat[k + stride]

        count = np.zeros(n, dtype=np.intp)
        chosen = np.full(n, -1, dtype=np.intp)
        active = np.arange(n)
        for r in range(self.run_start.shape[1]):
            active = active[self.num_runs[line[active]] > r]
            if active.size == 0:
                break
            start = self.run_start[line[active], r]
            stop = self.run_stop[line[active], r]
            v0 = mixed(start, active)
            v1 = mixed(stop + 1, active)
            ya = y[active]
            hit = (np.minimum(v0, v1) <= ya) & (ya <= np.maximum(v0, v1))
            count[active] += hit
            take = hit if highest else hit & (chosen[active] < 0)
            chosen[active[take]] = r
        found = np.flatnonzero(chosen >= 0)
        root = np.full(n, np.nan)
        slope = np.full(n, np.nan)
        segment = np.full(n, -1, dtype=np.intp)
        if found.size == 0:
            return root, slope, segment, count
        lf = line[found]
        lo = self.run_start[lf, chosen[found]]
        hi = self.run_stop[lf, chosen[found]]
        yf = y[found]
        rising = mixed(hi + 1, found) >= mixed(lo, found)
        # the first segment of the run whose far end reaches the target
        for _ in range(int(np.ceil(np.log2(self.longest))) + 1):
            mid = (lo + hi) >> 1
            reached = mixed(mid + 1, found) >= yf
            reached = np.where(rising, reached, ~reached | (mixed(mid + 1, found) == yf))
            narrowing = lo < hi
            hi = np.where(narrowing & reached, mid, hi)
            lo = np.where(narrowing & ~reached, mid + 1, lo)
        va, vb = mixed(lo, found), mixed(lo + 1, found)
        xa, xb = self.x[lo], self.x[lo + 1]
        with np.errstate(invalid="ignore", divide="ignore"):
            frac = np.clip((yf - va) / (vb - va), 0.0, 1.0)
            root[found] = xa + frac * (xb - xa)
            slope[found] = (vb - va) / (xb - xa)
        segment[found] = lo
        return root, slope, segment, count


def _fill_flat(label: IntArray) -> IntArray:
    """The labels with each flat segment (0) given the label before it (the one after it at the start
    of a line); a line that is flat throughout stays 0."""
    columns = np.arange(label.shape[1])
    rows = np.arange(label.shape[0])[:, None]
    before = np.maximum.accumulate(np.where(label != 0, columns, 0), axis=1)
    filled = label[rows, before]
    after = np.minimum.accumulate(np.where(filled != 0, columns, columns[-1])[:, ::-1], axis=1)[:, ::-1]
    return filled[rows, after]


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
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """ln x with ln f(x) = y per point, by secant steps on the forward look-up ``f(i, x)`` from the
    grid's root t0 = ln x0 and slope; steps must stay in [t_lo, t_hi]. Returns ln x and whether
    each point converged (a step below the look-up's round-off, at most :data:`MAX_POLISH` look-ups)."""
    n = t0.size
    rel = 2.0**-22 if float32 else 4 * 2.0**-52
    t_out = np.full(n, np.nan)
    ok = np.zeros(n, dtype=bool)
    active = np.flatnonzero(np.isfinite(t0) & np.isfinite(slope) & (slope != 0))
    t = t0[active]
    s = slope[active]
    t_prev = g_prev = None
    for _ in range(MAX_POLISH):
        if active.size == 0:
            break
        x = np.exp(t)
        if float32:  # the look-up rounds its inputs to float32: step on those values only
            x = x.astype(np.float32).astype(np.float64)
            t = np.log(x)
        with np.errstate(divide="ignore", invalid="ignore"):
            g = np.log(f(index[active], x)) - y[active]
            if t_prev is not None:
                secant = (g - g_prev) / (t - t_prev)
                s = np.where(np.isfinite(secant) & (secant != 0), secant, s)
            step = g / s
        t_next = t - step
        done = (g == 0) | (np.abs(step) <= rel * np.maximum(1.0, np.abs(t)))
        good = done & np.isfinite(g)
        t_out[active[good]] = t[good]
        ok[active[good]] = True
        keep = ~done & np.isfinite(t_next) & (t_next >= t_lo[active]) & (t_next <= t_hi[active])
        active, t_prev, g_prev, t, s = active[keep], t[keep], g[keep], t_next[keep], s[keep]
    return t_out, ok


def solve_on_grid(
    grid: NodeGrid,
    line: IntArray,
    w: FloatArray,
    target: FloatArray,
    f: Callable[[IntArray, FloatArray], FloatArray],
    fallback: Callable[[IntArray], tuple[FloatArray, FloatArray]],
    *,
    highest: bool,
    float32: bool,
    usable: NDArray[np.bool_],
) -> tuple[FloatArray, FloatArray]:
    """x (the unknown, not its log) with f(i, x) = target per point, and the Flag ints, as
    :func:`eostool.eos.inverse.solve` promises; points not ``usable`` on the grid (or that it cannot
    settle) are handed to ``fallback(indices)``, which returns their x and flags."""
    from eostool.eos.inverse import MULTIPLE_ROOTS

    n = target.size
    x_out = np.full(n, np.nan)
    flags = np.zeros(n, dtype=np.int64)
    with np.errstate(divide="ignore", invalid="ignore"):
        y = np.log(target)
    usable = usable & np.isfinite(y) & (w >= 0) & (w <= 1)
    on = np.flatnonzero(usable)
    root, slope, segment, count = grid.roots(line[on], w[on], y[on], highest=highest)
    has = np.isfinite(root)
    # the polish may leave the grid's segment by one segment on either side (the grid is not exact)
    seg = np.where(has, segment, 0)
    x_nodes = grid.x
    t_lo = x_nodes[np.maximum(seg - 1, 0)]
    t_hi = x_nodes[np.minimum(seg + 2, x_nodes.size - 1)]
    t, ok = polish(f, on, y[on], root, slope, t_lo, t_hi, float32=float32)
    settled = on[ok & has]
    x_out[settled] = np.exp(t[ok & has])
    flags[settled[count[ok & has] > 1]] |= MULTIPLE_ROOTS
    rest = np.setdiff1d(np.arange(n), settled, assume_unique=True)
    if rest.size:
        x_rest, flags_rest = fallback(rest)
        x_out[rest], flags[rest] = x_rest, flags_rest
    return x_out, flags


# ---------------------------------------------------------------------------------------------
# The grids of a SESAME-style table (eostool.eos.sesame.Sesame)
# ---------------------------------------------------------------------------------------------
#: The pairs this module solves, with the grid each uses.
PAIRS = {("rho", "P"): "rho-P", ("P", "u"): "P-u", ("P", "s"): "P-s", ("P", "T"): "P-T"}


def applies(eos: Any, pair: tuple[str, str]) -> bool:
    """Whether ``pair`` of ``eos`` is solved here: a SESAME-style table (it has ``prepared``)."""
    return pair in PAIRS and getattr(eos, "prepared", None) is not None and hasattr(eos, "num_T")


def _log_finite(values: FloatArray) -> FloatArray:
    """ln of positive values; 0, inf and NaN (a look-up's floor or overflow) become finite stand-ins
    far outside any table's range, so that the runs stay defined."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.nan_to_num(np.log(values), nan=-1e3, posinf=1e3, neginf=-1e3)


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
    if name == "rho-P":
        return NodeGrid.build(_P_rho_u(eos), _u_samples(eos))
    if name == "P-u":
        return NodeGrid.build(grids(eos, "rho-P", lambda: _make(eos, "rho-P")).values.T, log_rho)
    if name == "P-s":
        return NodeGrid.build(_P_rho_s(eos).T, log_rho)
    return NodeGrid.build(np.asarray(prep.log_P, np.float64).T, log_rho)  # P-T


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
    highest: bool,
    float32: bool,
) -> tuple[FloatArray, FloatArray]:
    """The unknown of ``pair`` (u for (rho, P), else rho) where ``f`` meets ``target`` (P, Pa), with
    Flag ints; ``known`` is the pair's other input (rho, u, s or T in SI)."""
    name = PAIRS[pair]
    grid = grids(eos, name, lambda: _make(eos, name))
    if float32:  # the look-up's own input
        known = known.astype(np.float32).astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        log_known = np.log(known)
    if name == "rho-P":
        line, w = _cell(np.log(_rho_nodes(eos)), log_known)
    elif name == "P-u":
        line, w = _cell(_u_samples(eos), log_known)
    elif name == "P-s":
        line, w = _cell(_s_samples(eos), log_known)
    else:
        line, w = _cell(np.asarray(eos.prepared.log_T, np.float64), log_known)
    usable = np.isfinite(w) & (known > 0) & (target > 0)
    return solve_on_grid(grid, line, w, target, f, fallback, highest=highest, float32=float32, usable=usable)
