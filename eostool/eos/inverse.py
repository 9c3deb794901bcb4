"""The state (rho, u) of any pair of inputs: the inverse look-ups SWIFT lacks, on numpy arrays.

Every pair of :data:`PAIRS` is turned into density rho (kg/m^3) and specific internal energy u (J/kg),
from which every output is then looked up (:mod:`eostool.eos.quantities`):

- (rho, u): as given; (rho, s): SWIFT's u(rho, s) where the model has it (SESAME-style tables; the
  ideal gas, with SWIFT's entropic function A = P / rho^gamma as ``s``);
- (rho, T): the model's u(rho, T) where it has one, else T(rho, u) = T solved for u (HM80);
- (rho, P): P(rho, u) = P solved for u; (P, u): P(rho, u) = P solved for rho; (P, s): P(rho,
  u(rho, s)) = P solved for rho; (P, T): P(rho, T) = P solved for rho, then u(rho, T). (SWIFT's own
  rho(P, T) bisection stays available as ``density_from_pressure_temperature``; the solve here inverts
  the same P(rho, T) look-up that the (rho, T) outputs use, so that the pair round-trips.)

The solves are those of the forward look-ups themselves (SWIFT's float32 ones when the EoS computes in
float32): a scan of :data:`SCAN_POINTS` values spaced evenly in ln x over the model's range (x = u or
rho; :func:`bounds`) finds every sign change of f(x) - target, then a bracketed regula falsi (Illinois)
closes the chosen bracket to the round-off of the look-up: two float32 ulps of x for float32 models
(the look-up rounds its inputs to float32, so no closer answer exists), 4 double ulps otherwise. A
bracket whose closed end is a jump of the look-up (SWIFT's table look-ups jump where the lowest-T
fall-back switches on or off) is not a root: the look-up there must be within :data:`ACCEPT` of the
target, or the look-up must be continuous there (on both sides its change over x d shrinks with d:
a steep look-up that float32 x resolves only coarsely), else the next sign change is tried.

Several roots: where the scan sees more than one sign change (a two-phase plateau, a non-monotone
region, P falling with T), the lowest-u root is returned for (rho, P) and (rho, T), the highest-density
root for (P, u), (P, s) and (P, T) (the condensed branch), and ``MULTIPLE_ROOTS`` is set. Roots
closer together than the scan's spacing are not seen. No sign change in the range: NaN and
``NO_ROOT``.

SESAME-style tables (rho, P), (P, u), (P, s) and (P, T) are solved on a grid of the look-up instead
(:mod:`eostool.eos.inverse_grid`: the same choice of root, every crossing of the grid counted, a few
look-ups per point); the scan above decides only the points the grid leaves.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from eostool.errors import InputError, UnsupportedError
from eostool.model import FloatArray

# The Flag bits this module sets (eostool.eos.base.Flag; base imports this module lazily, so not
# the other way round; tests/test_quantities.py checks they agree).
NO_ROOT = 64
MULTIPLE_ROOTS = 8192
EoS = Any  # an eostool.eos.base.EoS
#: The input pairs, in the order they are listed to users.
PAIRS = (("rho", "u"), ("rho", "T"), ("rho", "P"), ("rho", "s"), ("P", "T"), ("P", "u"), ("P", "s"))
#: Values of the unknown sampled (evenly in its log) to find the sign changes of a solve.
SCAN_POINTS = 24
#: Regula-falsi steps at most (each halves the bracket at least every other step).
MAX_STEPS = 200
#: Sign changes tried in turn when the preferred one is a jump of the look-up, not a root.
MAX_BRACKETS = 4
#: A solution is a root when the look-up there is this close to the target (relative).
ACCEPT = 1e-3
#: The solver's fallback range for analytic models (ideal gas), in the unknown's own units.
WIDE = (1e-30, 1e30)


def pair_of(names: Any) -> tuple[str, str]:
    """The pair of :data:`PAIRS` that the input names form (in any order), or an InputError."""
    given = set(names)
    for pair in PAIRS:
        if given == set(pair):
            return pair
    listed = ", ".join(f"({a}, {b})" for a, b in PAIRS)
    msg = f"inputs {', '.join(sorted(given)) or 'none'} are not a pair eostool solves; give one of {listed}"
    raise InputError(msg)


def bounds(eos: EoS) -> dict[str, tuple[float, float]]:
    """The range (lo, hi) of rho (kg/m^3) and u (J/kg) a solve searches for ``eos``: the model's
    ``state_bounds()`` (a table's grid, Tillotson's rho_min..rho_max), else :data:`WIDE` (ideal gas)."""
    own = getattr(eos, "state_bounds", None)
    return own() if own is not None else {"rho": WIDE, "u": WIDE}


def _is_float32(eos: EoS) -> bool:
    return getattr(eos, "precision", None) == "float32"


def solve(
    f: Callable[[FloatArray, FloatArray], FloatArray],
    target: FloatArray,
    lo: float,
    hi: float,
    *,
    highest: bool,
    float32: bool,
) -> tuple[FloatArray, FloatArray]:
    """x in [lo, hi] with f(i, x) = target per point (``i`` the indices of the points asked), and flags.

    ``f(i, x)`` evaluates the forward look-up at points ``i`` (int array) for values ``x``. The
    lowest root is returned, or the highest with ``highest``; see the module notes.
    """
    n = target.size
    x_out = np.full(n, np.nan)
    flags = np.zeros(n, dtype=np.int64)
    if n == 0:
        return x_out, flags
    grid = np.exp(np.linspace(np.log(lo), np.log(hi), SCAN_POINTS))
    everyone = np.arange(n)
    with np.errstate(invalid="ignore"):
        samples = np.stack([f(everyone, np.full(n, g)) - target for g in grid], axis=1)
        exact = samples == 0
        sign = np.sign(samples)
        change = (sign[:, :-1] * sign[:, 1:] < 0) | exact[:, :-1]
    count = change.sum(axis=1) + exact[:, -1]
    flags[count > 1] |= MULTIPLE_ROOTS
    flags[count == 0] |= NO_ROOT
    at_end = np.flatnonzero(~change.any(axis=1) & exact[:, -1])
    x_out[at_end] = hi
    # the brackets in order of preference; one whose end is a jump of the look-up (no value near the
    # target) is not a root, and the next one is tried
    order = np.arange(SCAN_POINTS - 1)[::-1] if highest else np.arange(SCAN_POINTS - 1)
    tries = np.where(change[:, order], np.arange(order.size), order.size)
    tries.sort(axis=1)
    pending = np.flatnonzero(change.any(axis=1))
    failed = []
    for attempt in range(min(MAX_BRACKETS, order.size)):
        more = tries[pending, attempt] < order.size
        failed.append(pending[~more])
        pending = pending[more]
        if pending.size == 0:
            break
        k = order[tries[pending, attempt]]
        a, b = grid[k], grid[k + 1]
        fa, fb = samples[pending, k], samples[pending, k + 1]
        x = _illinois(f, target[pending], pending, a, b, fa, fb, float32)
        with np.errstate(invalid="ignore", divide="ignore"):
            residual = np.abs(f(pending, x) - target[pending]) / np.abs(target[pending])
        root = residual <= ACCEPT
        steep = np.flatnonzero(~root & np.isfinite(x))
        if steep.size:  # a steep look-up (float32 x resolves f only coarsely) or a jump of it?
            root[steep] = _continuous(
                f, pending[steep], x[steep], residual[steep] * np.abs(target[pending[steep]])
            )
        x_out[pending[root]] = x[root]
        pending = pending[~root]
    pending = np.concatenate([pending, *failed])
    flags[pending] |= NO_ROOT  # every sign change tried was a jump
    flags[pending] &= ~MULTIPLE_ROOTS
    return x_out, flags


def _continuous(
    f: Callable[[FloatArray, FloatArray], FloatArray], index: Any, x: FloatArray, residual: FloatArray
) -> FloatArray:
    """Whether the look-up is continuous at x (the residual comes from its steepness: float32 x
    resolves a steep f only coarsely) rather than jumping there: on each side of x its change over
    x d shrinks (by 3 or more from d = 1e-4 to 1e-5), and that change exceeds the residual."""
    at = f(index, x)
    with np.errstate(invalid="ignore"):  # inf - inf where the look-up overflows: not continuous
        sides = {d: [np.abs(f(index, x * (1 + e * d)) - at) for e in (1, -1)] for d in (1e-5, 1e-4)}
        noise = 1e-6 * np.abs(at)
        shrinks = [(near <= far / 3 + noise) for near, far in zip(sides[1e-5], sides[1e-4], strict=True)]
        return shrinks[0] & shrinks[1] & (residual <= np.maximum(*sides[1e-5]))


def _illinois(
    f: Callable[[FloatArray, FloatArray], FloatArray],
    target: FloatArray,
    index: Any,
    a: FloatArray,
    b: FloatArray,
    fa: FloatArray,
    fb: FloatArray,
    float32: bool,
) -> FloatArray:
    """Close the brackets [a, b] (f(a), f(b) of opposite signs or zero) by the Illinois method, in
    ln x, to the round-off of the look-up; points leave the loop as they converge."""
    rel = 2.0**-22 if float32 else 4 * 2.0**-52
    x = np.where(fa == 0, a, b).astype(np.float64)
    active = np.flatnonzero((fa != 0) & (fb != 0))
    la, lb = np.log(a), np.log(b)
    side = np.zeros(a.size, dtype=np.int8)
    for _ in range(MAX_STEPS):
        if active.size == 0:
            break
        ya, yb = la[active], lb[active]
        ga, gb = fa[active], fb[active]
        with np.errstate(invalid="ignore", divide="ignore"):
            y = (ya * gb - yb * ga) / (gb - ga)
        mid = 0.5 * (ya + yb)
        bad = ~np.isfinite(y) | (y <= np.minimum(ya, yb)) | (y >= np.maximum(ya, yb))
        y = np.where(bad, mid, y)
        xv = np.exp(y)
        if float32:  # the look-up rounds its inputs to float32: step on those values only
            xv = xv.astype(np.float32).astype(np.float64)
            y = np.log(xv)
        fy = f(index[active], xv) - target[active]
        x[active] = xv
        left = np.sign(fy) == np.sign(ga)  # the root is in [y, b]
        la[active] = np.where(left, y, ya)
        lb[active] = np.where(left, yb, y)
        # Illinois: halve the kept end's value when the same end is kept twice
        s = side[active]
        fa[active] = np.where(left, fy, np.where(s == -1, 0.5 * ga, ga))
        fb[active] = np.where(left, np.where(s == 1, 0.5 * gb, gb), fy)
        side[active] = np.where(left, 1, -1)
        width = np.abs(np.exp(lb[active]) - np.exp(la[active]))
        done = (fy == 0) | ~np.isfinite(fy) | (width <= rel * np.abs(xv))
        active = active[~done]
    return x


def _call(method: Callable[..., Any], *arrays: FloatArray) -> FloatArray:
    return np.asarray(method(*arrays), dtype=np.float64)


def state(eos: EoS, inputs: dict[str, Any]) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(rho in kg/m^3, u in J/kg, Flag ints) at the points of the two ``inputs`` (SI arrays keyed by
    rho, u, T, P, s; any pair of :data:`PAIRS`), broadcast and flattened to 1-D.

    An unanswerable pair raises :class:`~eostool.errors.UnsupportedError` naming why.
    """
    pair = pair_of(inputs)
    try:
        first, second = (
            np.ravel(a) for a in np.broadcast_arrays(*(np.asarray(inputs[k], float) for k in pair))
        )
    except (TypeError, ValueError) as err:
        msg = f"inputs {pair[0]} and {pair[1]} must be numbers or arrays of one shape ({err})"
        raise InputError(msg) from None
    flags = np.zeros(first.size, dtype=np.int64)
    if pair == ("rho", "u"):
        return first, second, flags
    if pair == ("rho", "s"):
        return first, _call(_need(eos, "internal_energy_from_entropy", "u(rho, s)"), first, second), flags
    rng = bounds(eos)
    f32 = _is_float32(eos)
    if pair == ("rho", "T"):
        if _has(eos, "internal_energy_from_temperature"):
            return first, _call(eos.internal_energy_from_temperature, first, second), flags
        T_of = _need(eos, "temperature", "T(rho, u)")
        u, flags = solve(lambda i, x: _call(T_of, first[i], x), second, *rng["u"], highest=False, float32=f32)
        return first, u, flags
    if pair == ("rho", "P"):
        u, flags, _ = _solve_pair(
            eos, pair, first, second, lambda i, x: _call(eos.pressure, first[i], x), rng["u"], False, f32
        )
        return first, u, flags
    P = first
    if pair == ("P", "u"):
        rho, flags, _ = _solve_pair(
            eos, pair, second, P, lambda i, x: _call(eos.pressure, x, second[i]), rng["rho"], True, f32
        )
        return rho, second, flags
    if pair == ("P", "s"):
        u_of = _need(eos, "internal_energy_from_entropy", "u(rho, s)")

        # the u of the last look-up at each point: the solve's answer where it was the last one tried
        last_rho, last_u = np.full(P.size, np.nan), np.full(P.size, np.nan)

        def p_of_s(i: Any, x: FloatArray) -> FloatArray:
            u = _call(u_of, x, second[i])
            last_rho[i], last_u[i] = x, u
            return _call(eos.pressure, x, u)

        def p_along_s(i: Any, x: FloatArray) -> tuple[FloatArray, FloatArray]:
            return eos._pressure_along_entropy(x, second[i])

        first = p_along_s if hasattr(eos, "_pressure_along_entropy") else None
        rho, flags, u = _solve_pair(eos, pair, second, P, p_of_s, rng["rho"], True, f32, first)
        if u is not None:  # the compiled solve's u(rho, s) at the answer
            return rho, u, flags
        again = np.flatnonzero(last_rho != rho)
        with np.errstate(invalid="ignore"):
            last_u[again] = _call(u_of, rho[again], second[again])
        return rho, last_u, flags
    # (P, T)
    P_of_T = _need(eos, "pressure_from_temperature", "P(rho, T)")
    u_of_T = _need(eos, "internal_energy_from_temperature", "u(rho, T)")
    rho, flags, u = _solve_pair(
        eos, pair, second, P, lambda i, x: _call(P_of_T, x, second[i]), rng["rho"], True, f32
    )
    if u is not None:  # the compiled solve's u(rho, T) at the answer
        return rho, u, flags
    with np.errstate(invalid="ignore"):
        u = np.where(np.isfinite(rho), _call(u_of_T, np.where(np.isfinite(rho), rho, 1.0), second), np.nan)
    return rho, u, flags


def _solve_pair(
    eos: EoS,
    pair: tuple[str, str],
    known: FloatArray,
    target: FloatArray,
    f: Callable[[FloatArray, FloatArray], FloatArray],
    limits: tuple[float, float],
    highest: bool,
    f32: bool,
    first: Callable[[FloatArray, FloatArray], tuple[FloatArray, FloatArray]] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray | None]:
    """:func:`solve` for one pair: on the table's grid where :mod:`eostool.eos.inverse_grid` applies
    (SESAME-style tables), the scan otherwise and for the points the grid leaves; the unknown, the
    flags, and the state's u where the compiled solve gives it (None: the caller looks it up).
    ``first`` is f with its slope d ln f / d ln x, where the model gives one: the grid's polish takes
    its first step on it."""
    from eostool.eos import inverse_grid
    from eostool.eos.compiled import kernels
    from eostool.eos.parallel import split_map

    if not inverse_grid.applies(eos, pair):
        return (*solve(f, target, *limits, highest=highest, float32=f32), None)
    inverse_grid.grid_of(eos, pair)  # made once, before any threads
    module = kernels("sesame_inverse", target.size)
    if module is not None:  # the same solve compiled (eostool.eos.kernels.sesame_inverse)
        module.prepare(eos, pair, limits)  # made once, before any threads
        return split_map(lambda k, y: module.solve(eos, pair, k, y, limits, highest), [known, target])

    def part(index: Any) -> tuple[FloatArray, FloatArray]:  # the points ``index`` (contiguous)
        def f_part(i: Any, x: FloatArray) -> FloatArray:
            return f(index[i], x)

        def first_part(i: Any, x: FloatArray) -> tuple[FloatArray, FloatArray]:
            return first(index[i], x)

        def fallback(rest: Any) -> tuple[FloatArray, FloatArray]:
            return solve(
                lambda i, x: f_part(rest[i], x), target[index[rest]], *limits, highest=highest, float32=f32
            )

        return inverse_grid.sesame_solve(
            eos,
            pair,
            known[index],
            target[index],
            f_part,
            fallback,
            float32=f32,
            first=None if first is None else first_part,
        )

    return (*split_map(part, [np.arange(target.size)]), None)


def _has(eos: EoS, method: str) -> bool:
    """Whether ``eos`` gives ``method`` (rather than inheriting the base class's refusal)."""
    base = type(eos).__mro__[-2]  # eostool.eos.base.EoS (then object)
    if getattr(type(eos), method) is getattr(base, method, None):
        return False
    if method == "temperature":
        return "T" in eos.quantities_rho_u
    if method == "internal_energy_from_temperature":
        return "u" in eos.quantities_rho_T
    if method == "pressure_from_temperature":
        return "P" in eos.quantities_rho_T
    if method == "internal_energy_from_entropy":
        return bool(getattr(eos, "has_entropy", True))
    return True


def _need(eos: EoS, method: str, what: str) -> Callable[..., Any]:
    if not _has(eos, method):
        why = {
            "u(rho, s)": "it has no entropy",
            "P(rho, T)": "it has no temperature look-ups from (rho, T)",
            "u(rho, T)": "it has no temperature look-ups from (rho, T)",
            "T(rho, u)": "it has no temperature",
        }[what]
        msg = f"{eos.name} cannot answer this pair: {why} ({what} is not provided)"
        raise UnsupportedError(msg)
    return getattr(eos, method)
