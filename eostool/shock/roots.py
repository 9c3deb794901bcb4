"""Vectorised bracketed root finding: many independent scalar equations f_i(x) = 0 at once.

Each row i has its own function (a Hugoniot energy residual at one density, an entropy difference at
another); the caller evaluates them for a subset of rows at once, so that every step is one numpy call
over all the rows still searching. :func:`first_sign_change` finds a bracket on a grid of candidates;
:func:`refine` narrows it with the Illinois variant of regula falsi (Dowell & Jarratt 1971), falling
back to bisection every few steps so that each bracket at least halves (a guaranteed convergence, as in
Brent's method, at a fraction of its bookkeeping).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from eostool.model import FloatArray

IntArray = NDArray[np.intp]

#: A residual: ``func(rows, x)`` gives (f, scale) for those rows at x; a row has converged when
#: |f| <= rtol * scale.
Residual = Callable[[IntArray, FloatArray], tuple[FloatArray, FloatArray]]

#: Bisect instead of interpolating on every this-many-th step.
BISECT_EVERY = 4
MAX_STEPS = 200


def first_sign_change(values: FloatArray) -> tuple[IntArray, NDArray[np.bool_]]:
    """For each row of ``values`` (shape (n, m), a residual on m increasing candidates), the first
    j with values[j] < 0 <= values[j + 1], and whether there is one. NaN never brackets."""
    below = values[:, :-1] < 0
    above = values[:, 1:] >= 0
    crossing = below & above
    found = crossing.any(axis=1)
    first = np.argmax(crossing, axis=1).astype(np.intp)
    return first, found


def refine(
    func: Residual,
    lo: FloatArray,
    hi: FloatArray,
    f_lo: FloatArray,
    f_hi: FloatArray,
    *,
    rtol: float = 1e-12,
    xtol: float = 4e-16,
) -> tuple[FloatArray, FloatArray]:
    """Roots x (and f there) of the rows' residuals inside brackets lo < x <= hi with f_lo < 0 <= f_hi.

    Stops a row when |f| <= rtol * scale or when its bracket is narrower than xtol * |x| (then the end
    with the smaller |f| is returned); at most ``MAX_STEPS`` steps.
    """
    lo, hi = np.array(lo, dtype=np.float64), np.array(hi, dtype=np.float64)
    f_lo, f_hi = np.array(f_lo, dtype=np.float64), np.array(f_hi, dtype=np.float64)
    x = hi.copy()
    f_x = f_hi.copy()
    side = np.zeros(lo.shape, dtype=np.int8)  # which end moved last: -1 lo, +1 hi
    active = np.flatnonzero(f_hi != 0)
    for step in range(MAX_STEPS):
        if not active.size:
            break
        a, b, fa, fb = lo[active], hi[active], f_lo[active], f_hi[active]
        with np.errstate(divide="ignore", invalid="ignore"):
            trial = b - fb * (b - a) / (fb - fa)
        bisect = ~((trial > a) & (trial < b)) | (step % BISECT_EVERY == BISECT_EVERY - 1)
        trial = np.where(bisect, 0.5 * (a + b), trial)
        f_trial, scale = func(active, trial)
        x[active], f_x[active] = trial, f_trial
        up = f_trial >= 0  # the root is at or below trial: it becomes the upper end
        s = side[active]
        # Illinois: halve the stale end's value when the same end moves twice running
        fa = np.where(up & (s == 1), 0.5 * fa, fa)
        fb = np.where(~up & (s == -1), 0.5 * fb, fb)
        hi[active] = np.where(up, trial, b)
        f_hi[active] = np.where(up, f_trial, fb)
        lo[active] = np.where(up, a, trial)
        f_lo[active] = np.where(up, fa, f_trial)
        side[active] = np.where(up, 1, -1)
        done = np.abs(f_trial) <= rtol * np.abs(scale)
        done |= (hi[active] - lo[active]) <= xtol * np.abs(trial)
        done |= ~np.isfinite(f_trial)
        active = active[~done]
    return x, f_x
