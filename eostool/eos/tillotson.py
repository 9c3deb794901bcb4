"""The Tillotson equation of state, evaluated as SWIFT's planetary EoS evaluates it.

Source: SWIFT v2026.04 (tag v2026.04, commit 5a63f44e), ``src/equation_of_state/planetary/
tillotson.h``: ``set_Til_iron`` ... ``set_Til_ice`` (parameters), ``Til_pressure_from_internal_energy``,
``Til_soundspeed_from_internal_energy``, ``compute_u_cold`` / ``set_Til_u_cold`` /
``compute_fast_u_cold`` (cold curve), ``Til_temperature_from_internal_energy``,
``Til_density_from_pressure_and_temperature``; after Tillotson (1962), Melosh (1989) and Kegerreis
et al. (2019, sound speed). SI units: rho in kg/m^3, u in J/kg, P in Pa, c in m/s, T in K.

Values are computed in float64 except where SWIFT's float32 arithmetic decides the result beyond
~1e-6, which is reproduced: eta = rho / rho_0 and nu = 1 / eta - 1 (P nearly cancels near rho_0),
the cold curve and its look-up, and the bracket of the rho(P, T) bisection. The cold curve
u_cold(rho), used by T(rho, u) and every (rho, T) function, is SWIFT's table: 10000 nodes placed by
repeated float32 addition from 100 kg/m^3 (step (1e5 - 100) / 9999, so the last node is at
100007 kg/m^3), each integrated from rho_0 by 10000 float32 forward-Euler steps du = P dx / x^2
from u = 1e-9 J/kg. The nodes are placed on 100..1e5 kg/m^3 whatever ``rho_cold_min`` and
``rho_cold_max`` say; the look-up assumes an even grid on [rho_cold_min, rho_cold_max], as SWIFT
does. The result matches SWIFT's float32 table bit for bit.

The cut-offs of the compressed part: P_c = 0 below eta_zero and is scaled by (eta - eta_zero) /
(eta_min - eta_zero) below eta_min. In v2026.04 only water and ice have them (0.925 / 0.875);
iron, granite and basalt set both to 0, so their P_c is never cut. rho(P, u) is in
:mod:`eostool.eos.tillotson_density`.
"""

from __future__ import annotations

from dataclasses import fields
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from eostool.eos.base import EoS, Flag, as_float_arrays, on_arrays, vectorised
from eostool.model import FloatArray, TillotsonParams

if TYPE_CHECKING:
    from eostool.eos.bracket import ArrayStore

__all__ = [
    "PARAMS",
    "ColdCurve",
    "Tillotson",
    "TillotsonParams",
    "build_cold_curve",
    "cold_curve",
    "tillotson_cold_internal_energy",
    "tillotson_density_from_pressure_temperature",
    "tillotson_internal_energy_from_temperature",
    "tillotson_pressure",
    "tillotson_pressure_from_temperature",
    "tillotson_sound_speed",
    "tillotson_temperature",
]

#: Number of cold-curve nodes and of Euler steps per node (SWIFT's ``N``, tillotson.h
#: set_Til_u_cold and compute_u_cold: ``const int N = 10000``).
N_COLD = 10000
_COLD_NODE_MIN = 100.0  # set_Til_u_cold: rho_min = 100.f, whatever rho_cold_min says
_COLD_NODE_MAX = 1.0e5  # set_Til_u_cold: rho_max = 100000.f
_U_COLD_START = 1e-9  # J/kg, compute_u_cold: u_cold = 1e-9, where each node's integration starts
_BLOCK = 1 << 15  # points per block in the hot path: keeps temporaries in cache
_MAX_BISECTIONS = 200  # Til_density_from_pressure_and_temperature: max_counter = 200


#: SWIFT's built-in materials, by registry name, transcribed from v2026.04 ``tillotson.h``, one
#: ``set_Til_<name>`` function each (rho_cold_min/max, rho_min/max are 100, 1e5, 1, 1e5 in all five,
#: the TillotsonParams defaults).
#: Columns: rho_0, a, b, A, B, u_0, u_iv, u_cv, alpha, beta, eta_min, eta_zero, P_min, C_V.
# fmt: off
PARAMS: dict[str, TillotsonParams] = {
    name: TillotsonParams(*values, name=name)  # type: ignore[arg-type]
    for name, values in (
        # tillotson.h set_Til_iron
        ("Til_iron", (7800.0, 0.5, 1.5, 1.28e11, 1.05e11, 9.5e6, 2.4e6, 8.67e6, 5.0, 5.0,
                      0.0, 0.0, 0.01, 449.0)),
        # tillotson.h set_Til_granite
        ("Til_granite", (2680.0, 0.5, 1.3, 1.8e10, 1.8e10, 1.6e7, 3.5e6, 1.8e7, 5.0, 5.0,
                         0.0, 0.0, 0.01, 790.0)),
        # tillotson.h set_Til_water
        ("Til_water", (998.0, 0.7, 0.15, 2.18e9, 1.325e10, 7.0e6, 4.19e5, 2.69e6, 10.0, 5.0,
                       0.925, 0.875, 0.01, 4186.0)),
        # tillotson.h set_Til_basalt
        ("Til_basalt", (2700.0, 0.5, 1.5, 2.67e10, 2.67e10, 4.87e8, 4.72e6, 1.82e7, 5.0, 5.0,
                        0.0, 0.0, 0.01, 790.0)),
        # tillotson.h set_Til_ice
        ("Til_ice", (1293.0, 0.3, 0.1, 1.07e10, 6.5e10, 1.0e7, 7.73e5, 3.04e6, 10.0, 5.0,
                     0.925, 0.875, 0.0, 2093.0)),
    )
}
# fmt: on


# --- P(rho, u) and c(rho, u) ---------------------------------------------------------------------
def _blocks(n: int) -> range:
    return range(0, n, _BLOCK)


def _flat(*arrays: FloatArray) -> list[FloatArray]:
    return [np.ascontiguousarray(a).reshape(-1) for a in arrays]


def _cold_part(
    rho: FloatArray, u: FloatArray, p: TillotsonParams
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """eta, w and the compressed ("cold") pressure P_c with SWIFT's eta_zero / eta_min cut-offs.

    eta = rho / rho_0 is rounded as SWIFT's float32 computes it: near rho_0, mu = eta - 1 (and so
    P) is decided by that rounding, up to ~1e-2 relative where P nearly cancels."""
    eta = np.divide(rho.astype(np.float32), np.float32(p.rho_0)).astype(np.float64)
    w = eta * eta
    w *= p.u_0
    np.divide(u, w, out=w)
    w += 1.0
    P_c = np.divide(p.b, w)
    P_c += p.a
    P_c *= rho
    P_c *= u
    mu = eta - 1.0
    t = mu * p.B
    t += p.A
    t *= mu
    P_c += t
    cut = max(p.eta_zero, p.eta_min)
    if eta.size and not eta.min() >= cut:  # not >=: a NaN in the block must not skip the cut
        i = np.flatnonzero(eta < cut)
        e = eta[i]
        with np.errstate(divide="ignore", invalid="ignore"):
            scaled = P_c[i] * ((e - p.eta_zero) / (p.eta_min - p.eta_zero))
        P_c[i] = np.where(e < p.eta_zero, 0.0, np.where(e < p.eta_min, scaled, P_c[i]))
    return eta, w, P_c


def _hot_index(eta: FloatArray, u: FloatArray, p: TillotsonParams) -> FloatArray:
    """Indices not in SWIFT's cold state ``(1 < eta) || (u < u_iv)``: expanded or hybrid."""
    cold = eta > 1.0
    cold |= u < p.u_iv
    return np.flatnonzero(~cold)


def _expanded_part(
    rho: FloatArray, u: FloatArray, eta: FloatArray, w: FloatArray, p: TillotsonParams
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """nu, exp(-beta nu), exp(-alpha nu^2) and the expanded ("hot") pressure P_e."""
    e32 = eta.astype(np.float32)  # nu = 1/eta - 1 as SWIFT rounds it (P_e can nearly cancel)
    nu = (np.float32(1.0) / e32 - np.float32(1.0)).astype(np.float64)
    exp_beta = np.exp(-p.beta * nu)
    exp_alpha = np.exp(-p.alpha * nu * nu)
    rho_u = rho * u
    P_e = p.a * rho_u + (p.b * rho_u / w + p.A * (eta - 1.0) * exp_beta) * exp_alpha
    return nu, exp_beta, exp_alpha, P_e


def _blend(
    u: FloatArray, eta: FloatArray, hot: FloatArray, cold: FloatArray, p: TillotsonParams
) -> FloatArray:
    """SWIFT's choice outside the cold state: ``hot`` where eta < 1 and u > u_cv, else the
    linear blend in u between u_iv and u_cv (the hybrid state)."""
    hybrid = ((u - p.u_iv) * hot + (p.u_cv - u) * cold) / (p.u_cv - p.u_iv)
    return np.where((eta < 1.0) & (p.u_cv < u), hot, hybrid)


def _raw_pressure_block(rho: FloatArray, u: FloatArray, p: TillotsonParams) -> FloatArray:
    """P(rho, u) before the P_min floor."""
    eta, w, P = _cold_part(rho, u, p)
    i = _hot_index(eta, u, p)
    if i.size:
        with np.errstate(over="ignore", invalid="ignore"):
            P_e = _expanded_part(rho[i], u[i], eta[i], w[i], p)[3]
        P[i] = _blend(u[i], eta[i], P_e, P[i], p)
    return P


def _blocked(block: Any, rho: FloatArray, u: FloatArray, p: TillotsonParams) -> FloatArray:
    """Apply ``block(rho, u, p)`` to cache-sized pieces of the (broadcast) inputs."""
    out = np.empty(rho.shape)
    r, v, o = _flat(rho, u, out)
    with np.errstate(divide="ignore", invalid="ignore"):
        for s in _blocks(r.size):
            o[s : s + _BLOCK] = block(r[s : s + _BLOCK], v[s : s + _BLOCK], p)
    return out


def _pressure_block(rho: FloatArray, u: FloatArray, p: TillotsonParams) -> FloatArray:
    # maximum keeps NaN, like SWIFT's `if (P < P_min) P = P_min`
    return np.maximum(_raw_pressure_block(rho, u, p), p.P_min)


def _pressure(rho: FloatArray, u: FloatArray, p: TillotsonParams) -> FloatArray:
    return _blocked(_pressure_block, rho, u, p)


def _sound_speed_squared_block(rho: FloatArray, u: FloatArray, p: TillotsonParams) -> FloatArray:
    """c^2 before SWIFT's floor c^2 >= A / rho_0 (Kegerreis et al. 2019, eqs. as in SWIFT)."""
    eta, w, P_c = _cold_part(rho, u, p)
    w_inv = 1.0 / w
    P_rho = P_c / rho
    c2 = P_rho * (1.0 + p.a + p.b * w_inv)
    c2 += p.b * (w - 1.0) * w_inv * w_inv * (2.0 * u - P_rho)
    c2 += (p.A + p.B * (eta * eta - 1.0)) / rho
    i = _hot_index(eta, u, p)
    if i.size:
        r, v, e, wi = rho[i], u[i], eta[i], w[i]
        with np.errstate(over="ignore", invalid="ignore"):
            nu, exp_beta, exp_alpha, P_e = _expanded_part(r, v, e, wi, p)
            winv = 1.0 / wi
            mu = e - 1.0
            e_sq = e * e
            thermal = p.b * r * v * winv * winv / e_sq
            thermal *= (2.0 * v - P_e / r) / (r * p.u_0) + 2.0 * p.alpha * nu * wi / p.rho_0
            elastic = p.A / p.rho_0 * (1.0 + mu / e_sq * (p.beta + 2.0 * p.alpha * nu - e)) * exp_beta
            c2_e = P_e / r * (1.0 + p.a + p.b * winv * exp_alpha) + (thermal + elastic) * exp_alpha
        c2[i] = _blend(v, e, c2_e, c2[i], p)
    return c2


def _sound_speed(rho: FloatArray, u: FloatArray, p: TillotsonParams) -> FloatArray:
    c2 = _blocked(_sound_speed_squared_block, rho, u, p)
    # fmax, like C's fmaxf, gives the floor where c^2 is NaN
    np.fmax(c2, p.A / p.rho_0, out=c2)
    return np.sqrt(c2, out=c2)


# --- the cold curve, in SWIFT's float32 arithmetic ---------------------------------------------
class ColdCurve(NamedTuple):
    """SWIFT's tabulated cold curve: node densities (kg/m^3, where each node was integrated, in
    float32 as SWIFT places them) and u_cold there (J/kg, float32 values). Arrays are read-only."""

    rho: FloatArray
    u: FloatArray


# the fields the cold curve depends on: rho_0 ... P_min, the first 13
_COLD_FIELDS = tuple(f.name for f in fields(TillotsonParams))[:13]


class _F32:
    """The parameters the cold curve depends on, as float32 scalars, as SWIFT holds them."""

    def __init__(self, p: TillotsonParams):
        with np.errstate(over="ignore"):  # beyond float32: inf, as SWIFT's fscanf("%f") reads it
            for name in _COLD_FIELDS:
                setattr(self, name, np.float32(getattr(p, name)))


def _pressure_f32(x: Any, u: Any, q: Any) -> Any:
    """SWIFT's Til_pressure_from_internal_energy, operation for operation in float32."""
    one = np.float32(1.0)
    eta = x / q.rho_0
    eta_sq = eta * eta
    mu = eta - one
    nu = one / eta - one
    w_inv = one / (u / (q.u_0 * eta_sq) + one)
    P_c = (q.a + q.b * w_inv) * x * u + q.A * mu + q.B * mu * mu
    scaled = P_c * ((eta - q.eta_zero) / (q.eta_min - q.eta_zero))
    P_c = np.where(eta < q.eta_zero, np.float32(0.0), np.where(eta < q.eta_min, scaled, P_c))
    P_e = q.a * x * u + (q.b * x * u * w_inv + q.A * mu * np.exp(-q.beta * nu)) * np.exp(-q.alpha * nu * nu)
    hybrid = ((u - q.u_iv) * P_e + (q.u_cv - u) * P_c) / (q.u_cv - q.u_iv)
    P = np.where((one < eta) | (u < q.u_iv), P_c, np.where((eta < one) & (q.u_cv < u), P_e, hybrid))
    return np.where(P < q.P_min, q.P_min, P)


def _integrate_general(d: Any, q: Any, n: int) -> Any:
    """Forward Euler for the nodes with steps ``d`` (float32), full pressure at every step."""
    x = np.full(d.shape, q.rho_0, dtype=np.float32)
    u = np.full(d.shape, np.float32(_U_COLD_START), dtype=np.float32)
    for _ in range(n):
        x += d
        inc = _pressure_f32(x, u, q) * d
        inc /= x * x
        u += inc
    return u


def _integrate_compressed(d: Any, q: Any, n: int, floor: bool) -> Any:
    """Forward Euler where every step is in the cold state with no cut-off (eta > 1 throughout):
    P = P_c, in SWIFT's operation order, in place on a few float32 arrays."""
    one = np.float32(1.0)
    x = np.full(d.shape, q.rho_0, dtype=np.float32)
    u = np.full(d.shape, np.float32(_U_COLD_START), dtype=np.float32)
    eta, t, s = (np.empty_like(x) for _ in range(3))
    for _ in range(n):
        x += d
        np.divide(x, q.rho_0, out=eta)
        np.multiply(eta, eta, out=t)
        t *= q.u_0
        np.divide(u, t, out=t)
        t += one
        np.divide(one, t, out=t)
        t *= q.b
        t += q.a
        t *= x
        t *= u
        eta -= one  # now mu
        np.multiply(eta, q.A, out=s)
        t += s
        np.multiply(eta, q.B, out=s)
        s *= eta
        t += s
        if floor:
            np.maximum(t, q.P_min, out=t)
        t *= d
        np.multiply(x, x, out=s)
        t /= s
        u += t
    return u


def _integrate_expanded(d: Any, q: Any, n: int) -> tuple[Any, Any]:
    """Nodes below rho_0 where P_c <= 0 at every step, so that SWIFT's floor makes P = P_min and
    each Euler sum is a float32 running sum of P_min d / x^2 (cumsum, exact). Returns (u, ok):
    ``ok`` is False for the nodes where that cannot be shown; they need the general path."""
    f4 = np.float32
    rows = max(1, (1 << 16) // (n + 1))
    u_end = np.empty(d.shape, dtype=f4)
    x_end = np.empty(d.shape, dtype=f4)
    buf = np.empty((rows, n + 1), dtype=f4)
    inc = np.empty((rows, n), dtype=f4)
    for r0 in range(0, d.size, rows):
        dd = d[r0 : r0 + rows, None]
        k = dd.shape[0]
        steps = buf[:k]
        steps[:, 0] = q.rho_0
        steps[:, 1:] = dd
        x = np.cumsum(steps, axis=1, dtype=f4)[:, 1:]  # x after each step, sequential float32
        x_end[r0 : r0 + k] = x[:, -1]
        np.multiply(x, x, out=inc[:k])
        np.divide(q.P_min * dd, inc[:k], out=inc[:k])
        steps[:, 0] = f4(_U_COLD_START)
        steps[:, 1:] = inc[:k]
        u_end[r0 : r0 + k] = np.cumsum(steps, axis=1, dtype=f4)[:, -1]
    # P_c = (a + b/w) x u + mu (A + B mu) <= 0 wherever eta >= eta_zero (below it P_c = 0):
    # |mu| only grows along the path and u <= 1e-9 never grows, so the first step decides
    mu_1 = ((q.rho_0 + d) / q.rho_0 - f4(1.0)).astype(np.float64)
    mu_end = (x_end / q.rho_0 - f4(1.0)).astype(np.float64)
    mu_far = np.minimum(-mu_end, 1.0 - float(q.eta_zero)) + 1e-6
    grip = float(q.A) * (1.0 - 1e-5) - float(q.B) * mu_far  # lower bound on A + B mu
    thermal = 1.01 * (float(q.a) + float(q.b)) * float(q.rho_0) * _U_COLD_START
    eta_low = np.maximum(float(q.eta_zero), mu_end + 1.0) - 1e-6
    w_low = 1.0 + np.minimum(u_end.astype(np.float64), 0.0) / (float(q.u_0) * eta_low**2)
    ok = (mu_1 < 0) & (grip > 0) & (-mu_1 * grip > thermal) & (w_low > 0)
    return u_end, ok


def build_cold_curve(params: TillotsonParams, n: int = N_COLD, *, general: bool = False) -> ColdCurve:
    """Build SWIFT's cold curve for ``params`` (no caching; see :func:`cold_curve`).

    Reproduces SWIFT's set_Til_u_cold / compute_u_cold in float32. ``n`` (nodes and steps per
    node) and ``general`` (always use the full per-step pressure, the slow path) are for tests.
    """
    f4 = np.float32
    q = _F32(params)
    nodes = _cold_nodes(n)
    d = (nodes - q.rho_0) / f4(n)
    u = np.full(n, f4(_U_COLD_START), dtype=f4)  # d == 0: every step adds 0
    todo = np.zeros(n, dtype=bool) if not general else d != 0
    positive = (q.a >= 0) & (q.b >= 0) & (q.A >= 0) & (q.B >= 0)
    if not general:
        up = np.flatnonzero(d > 0)
        eta_1 = ((q.rho_0 + d[up]) / q.rho_0).astype(f4)
        fast = (eta_1 > 1) & (eta_1 >= max(q.eta_min, q.eta_zero))
        i = up[fast]
        if i.size:
            floor = not (positive and ((eta_1[fast] - f4(1)) * q.A > q.P_min).all())
            u[i] = _integrate_compressed(d[i], q, n, floor)
        todo[up[~fast]] = True
        down = np.flatnonzero(d < 0)
        if down.size and q.P_min >= 0 and q.u_iv > f4(_U_COLD_START) and positive:
            u_down, ok = _integrate_expanded(d[down], q, n)
            u[down[ok]] = u_down[ok]
            todo[down[~ok]] = True
        else:
            todo[down] = True
    if todo.any():
        with np.errstate(all="ignore"):
            u[todo] = _integrate_general(d[todo], q, n)
    return _frozen_curve(nodes, u)


def _cold_nodes(n: int) -> Any:
    """SWIFT's node densities (float32): ``rho += drho`` from 100 kg/m^3, in float32."""
    f4 = np.float32
    drho = (f4(_COLD_NODE_MAX) - f4(_COLD_NODE_MIN)) / f4(n - 1)
    steps = np.full(n, drho, dtype=f4)
    steps[0] = f4(_COLD_NODE_MIN)
    return np.cumsum(steps, dtype=f4)


def _frozen_curve(nodes: Any, u: Any) -> ColdCurve:
    rho_nodes, u_nodes = nodes.astype(np.float64), u.astype(np.float64)
    rho_nodes.flags.writeable = False
    u_nodes.flags.writeable = False
    return ColdCurve(rho_nodes, u_nodes)


#: Cold curves built or loaded in this process, keyed by the parameters they depend on.
_COLD_MEMO: dict[tuple[float, ...], ColdCurve] = {}
_COLD_MEMO_SIZE = 32
#: Name of a stored cold curve: the algorithm's version, SWIFT's node count and the parameters.
_COLD_SET = "tillotson-cold-v1"


def _cold_key(params: TillotsonParams) -> tuple[float, ...]:
    return tuple(float(getattr(params, name)) for name in _COLD_FIELDS)


def cold_curve_set_name(params: TillotsonParams) -> str:
    """The name under which ``params``' cold curve is kept in an :class:`ArrayStore`: it changes
    with any of the 13 parameters the curve depends on (their float64 bits) and with eostool's
    version, so a stored curve is never read for other parameters or by another algorithm."""
    import hashlib

    from eostool._version import __version__

    digest = hashlib.sha256(np.array(_cold_key(params), dtype="<f8").tobytes()).hexdigest()[:24]
    return f"{_COLD_SET}-{__version__}-n{N_COLD}-{digest}"


def _stored_cold_curve(params: TillotsonParams, store: ArrayStore) -> ColdCurve | None:
    """The cold curve kept in ``store``, or None when it has none (or one of the wrong shape)."""
    arrays = store.load(cold_curve_set_name(params))
    u = None if arrays is None else arrays.get("u")
    if u is None or u.shape != (N_COLD,) or u.dtype != np.float32:
        return None
    return _frozen_curve(_cold_nodes(N_COLD), np.asarray(u))


def cold_curve(params: TillotsonParams, store: ArrayStore | None = None) -> ColdCurve:
    """SWIFT's cold curve for ``params``, built once per process per set of parameters; with a
    ``store`` (the user's cache), read from it when a run before kept it, else built and kept."""
    key = _cold_key(params)
    curve = _COLD_MEMO.get(key)
    if curve is not None:
        return curve
    curve = _stored_cold_curve(params, store) if store is not None else None
    if curve is None:
        curve = build_cold_curve(params)
        if store is not None:
            store.save(cold_curve_set_name(params), {"u": curve.u.astype(np.float32)})
    while len(_COLD_MEMO) >= _COLD_MEMO_SIZE:
        _COLD_MEMO.pop(next(iter(_COLD_MEMO)))
    _COLD_MEMO[key] = curve
    return curve


class _ColdTable(NamedTuple):
    """The cold curve as compute_fast_u_cold reads it, in float32: the node values, the slope of
    each cell ``(u[a + 1] - u[a]) / drho`` (the same float32 operations as SWIFT's, done once), the
    grid's low end and step."""

    u: Any
    slope: Any
    lo: Any
    hi: Any
    drho: Any


#: The float32 look-up tables of the cold curves in use, keyed by the curve (its identity) and
#: the grid ends; each entry keeps its curve, so that the identity is not reused.
_COLD_TABLES: dict[tuple[int, float, float], tuple[ColdCurve, _ColdTable]] = {}


def _cold_table(p: TillotsonParams) -> _ColdTable:
    curve = cold_curve(p)
    key = (id(curve), float(p.rho_cold_min), float(p.rho_cold_max))
    found = _COLD_TABLES.get(key)
    if found is None or found[0] is not curve:
        f4 = np.float32
        table = curve.u.astype(f4)
        with np.errstate(over="ignore", invalid="ignore"):
            lo, hi = f4(p.rho_cold_min), f4(p.rho_cold_max)
            drho = (hi - lo) / f4(table.size - 1)
            slope = (table[1:] - table[:-1]) / drho
        while len(_COLD_TABLES) >= _COLD_MEMO_SIZE:
            _COLD_TABLES.pop(next(iter(_COLD_TABLES)))
        found = _COLD_TABLES[key] = (curve, _ColdTable(table, slope, lo, hi, drho))
    return found[1]


def _cold_u_block(r: Any, c: _ColdTable) -> Any:
    """compute_fast_u_cold at float32 densities ``r`` (one block): u_cold (J/kg, float32)."""
    f4 = np.float32
    n = c.u.size
    d = r - c.lo
    q = d / c.drho
    a = np.clip(q, f4(0.0), f4(n - 2), out=np.empty_like(q)).astype(np.intp)
    step = a.astype(f4)
    step *= c.drho
    np.subtract(d, step, out=d)
    d *= c.slope.take(a, mode="clip")  # clip: a NaN density's index is garbage, fixed below
    d += c.u.take(a, mode="clip")
    u = d
    if q.size and not (q.min() > -1.0 and q.max() < n - 1.0):  # outside the grid, or NaN
        # C truncates towards zero: -1 < q < 0 is in the first cell (the one-cell extension)
        out = np.flatnonzero(~((q > -1.0) & (q < n - 1.0)))
        ro = r[out]
        above = c.u[-1] + c.slope[-1] * (ro - c.hi)
        u[out] = np.where(ro < c.lo, c.u[0], above)
        u[out[np.isnan(ro)]] = np.nan
    return u


def _cold_u(rho: FloatArray, p: TillotsonParams) -> FloatArray:
    """SWIFT's compute_fast_u_cold (see :func:`_cold_lookup`), u_cold only (J/kg, float64), in
    cache-sized blocks."""
    c = _cold_table(p)
    flat = np.ascontiguousarray(rho).reshape(-1)
    out = np.empty(flat.size)
    with np.errstate(over="ignore", invalid="ignore"):
        for s in _blocks(flat.size):
            out[s : s + _BLOCK] = _cold_u_block(flat[s : s + _BLOCK].astype(np.float32), c)  # exact
    return out.reshape(np.shape(rho))


def _cold_lookup(rho: FloatArray, p: TillotsonParams) -> tuple[FloatArray, FloatArray]:
    """SWIFT's compute_fast_u_cold, in its float32 arithmetic: linear look-up on an even grid
    assumed on [rho_cold_min, rho_cold_max]; below it the first node's value (after a one-cell
    linear extension, from C's truncation of the index towards zero); linear extrapolation from
    the last two nodes above it. Returns (u_cold in J/kg, flags)."""
    f4 = np.float32
    c = _cold_table(p)
    n = c.u.size
    with np.errstate(over="ignore", invalid="ignore"):
        r = rho.astype(f4)
        pos = np.trunc(np.clip((r - c.lo) / c.drho, f4(-2.0), f4(n + 1.0)))
    inside = (pos >= 0) & (pos < n - 1)
    below = r < c.lo
    flags = np.where(below & ~inside, int(Flag.RHO_BELOW), 0)
    flags |= np.where(~inside & ~below & (r > c.hi), int(Flag.RHO_ABOVE), 0)
    return _cold_u(rho, p), flags


# --- T, u(rho, T), P(rho, T), rho(P, T) ----------------------------------------------------------
def _temperature(rho: FloatArray, u: FloatArray, p: TillotsonParams) -> FloatArray:
    T = _cold_u(rho, p)
    np.subtract(u, T, out=T)
    with np.errstate(divide="ignore", invalid="ignore"):  # C_V = 0 (a custom file): inf, as in SWIFT
        T /= p.C_V
    np.copyto(T, 0.0, where=T < 0.0)
    return T


def _internal_energy_from_temperature(rho: FloatArray, T: FloatArray, p: TillotsonParams) -> FloatArray:
    u = _cold_u(rho, p)
    u += p.C_V * T
    return u


def _pressure_from_temperature(rho: FloatArray, T: FloatArray, p: TillotsonParams) -> FloatArray:
    return _pressure(rho, _internal_energy_from_temperature(rho, T, p), p)


def _density_from_pressure_temperature(P: FloatArray, T: FloatArray, p: TillotsonParams) -> FloatArray:
    """SWIFT's bisection on P(rho, T) over [rho_min, rho_max]: the target is raised to P_min and
    then to P(rho_min, T); stops when the bracket is no wider than 0.001 rho_min, or after 200
    halvings, and returns its midpoint. The bracket is kept in float32 as in SWIFT (its
    tolerance is then up to ~3e-5 of small densities, and above 16384 kg/m^3 float32 cannot
    reach it). NaN where the target exceeds P(rho_max, T), where SWIFT aborts."""
    f4 = np.float32
    shape = P.shape
    P, T = (np.ascontiguousarray(v, dtype=np.float64).reshape(-1) for v in (P, T))
    lo = np.full(P.shape, f4(p.rho_min))
    hi = np.full(P.shape, f4(p.rho_max))
    target = np.where(P <= p.P_min, p.P_min, P)
    P_lo = _pressure_from_temperature(lo.astype(np.float64), T, p)
    P_hi = _pressure_from_temperature(hi.astype(np.float64), T, p)
    target = np.where(target < P_lo, P_lo, target)
    valid = (target >= P_lo) & (target <= P_hi)
    tolerance = f4(0.001 * float(f4(p.rho_min)))
    mid = (lo + hi) / f4(2.0)
    active = np.flatnonzero(valid)
    for _ in range(_MAX_BISECTIONS):
        active = active[hi[active] - lo[active] > tolerance]
        if not active.size:
            break
        lo_a, hi_a, mid_a, T_a, goal = lo[active], hi[active], mid[active], T[active], target[active]
        f0 = goal - _pressure_from_temperature(lo_a.astype(np.float64), T_a, p)
        f2 = goal - _pressure_from_temperature(mid_a.astype(np.float64), T_a, p)
        move_lo = f0 * f2 > 0
        lo_a = np.where(move_lo, mid_a, lo_a)
        hi_a = np.where(move_lo, hi_a, mid_a)
        lo[active], hi[active] = lo_a, hi_a
        mid[active] = (lo_a + hi_a) / f4(2.0)
    return np.where(valid, mid.astype(np.float64), np.nan).reshape(shape)


# --- public functions ------------------------------------------------------------------------------
def tillotson_pressure(rho: ArrayLike, u: ArrayLike, params: TillotsonParams) -> Any:
    """Pressure P (Pa) from rho (kg/m^3) and u (J/kg): compressed, expanded and hybrid states,
    eta_zero / eta_min cut-offs of the compressed part, floored at P_min (SWIFT's
    Til_pressure_from_internal_energy)."""
    return on_arrays(_pressure, (rho, u), params)


def tillotson_sound_speed(rho: ArrayLike, u: ArrayLike, params: TillotsonParams) -> Any:
    """Sound speed c (m/s) from rho (kg/m^3) and u (J/kg), Kegerreis et al. (2019) as in SWIFT,
    with c^2 floored at A / rho_0."""
    return on_arrays(_sound_speed, (rho, u), params)


def tillotson_cold_internal_energy(rho: ArrayLike, params: TillotsonParams) -> Any:
    """u_cold(rho) (J/kg) from SWIFT's tabulated cold curve (see :func:`cold_curve`)."""
    (r,), scalar = as_float_arrays(rho)
    result = _cold_lookup(r, params)[0]
    return result.item() if scalar else result


def tillotson_temperature(rho: ArrayLike, u: ArrayLike, params: TillotsonParams) -> Any:
    """Temperature T = max(0, (u - u_cold(rho)) / C_V) (K) from rho (kg/m^3) and u (J/kg)."""
    return on_arrays(_temperature, (rho, u), params)


def tillotson_internal_energy_from_temperature(rho: ArrayLike, T: ArrayLike, params: TillotsonParams) -> Any:
    """u = u_cold(rho) + C_V T (J/kg) from rho (kg/m^3) and T (K), as SWIFT's P(rho, T) uses it."""
    return on_arrays(_internal_energy_from_temperature, (rho, T), params)


def tillotson_pressure_from_temperature(rho: ArrayLike, T: ArrayLike, params: TillotsonParams) -> Any:
    """Pressure P (Pa) from rho (kg/m^3) and T (K): P(rho, u_cold(rho) + C_V T)."""
    return on_arrays(_pressure_from_temperature, (rho, T), params)


def tillotson_density_from_pressure_temperature(P: ArrayLike, T: ArrayLike, params: TillotsonParams) -> Any:
    """Density rho (kg/m^3) from P (Pa) and T (K) by SWIFT's bisection; NaN where P is above
    P(rho_max, T)."""
    return on_arrays(_density_from_pressure_temperature, (P, T), params)


def _flags(rho: FloatArray, u: FloatArray, p: TillotsonParams) -> Any:
    raw = _blocked(_raw_pressure_block, rho, u, p)
    c2 = _blocked(_sound_speed_squared_block, rho, u, p)
    u_cold, flags = _cold_lookup(rho, p)
    floored = (raw < p.P_min) | ~(c2 >= p.A / p.rho_0)
    flags |= np.where(floored, int(Flag.FLOOR), 0)
    flags |= np.where(u < u_cold, int(Flag.Y_BELOW), 0)
    return flags.astype(np.int64)


class Tillotson(EoS):
    """The Tillotson EoS with parameters ``params`` (:class:`TillotsonParams`), as in SWIFT.

    >>> iron = Tillotson(PARAMS["Til_iron"])
    >>> round(iron.pressure(7800.0, 1e6) / 1e9, 4)
    14.4857
    """

    quantities_rho_u = ("P", "c", "T")
    quantities_rho_T = ("P", "u")

    def __init__(
        self, params: TillotsonParams, *, store: ArrayStore | None = None, precision: str = "float64"
    ):
        from eostool.eos.bracket import precision_dtype

        self.params = params
        self._store = store  # where the cold curve is kept between runs (the user's cache)
        precision_dtype(precision)  # an unknown precision raises InputError
        #: "float64" (the default; see the module notes) or "float32": P, c and T(rho, u) computed
        #: in SWIFT's float32 arithmetic, operation for operation (eostool.eos.tillotson_f32)
        self.precision = precision

    def _cold_curve(self) -> ColdCurve:
        """The cold curve, from ``store`` when a run before kept it (a millisecond), else built
        (about half a second) and kept there; T and every (rho, T) function need it."""
        return cold_curve(self.params, self._store)

    @property
    def name(self) -> str:
        if self.info is not None:
            return self.info.name
        return self.params.name or "Tillotson"

    def __repr__(self) -> str:
        if self.precision == "float64":
            return f"Tillotson({self.params!r})"
        return f"Tillotson({self.params!r}, precision={self.precision!r})"

    #: eta and nu are float32 as in SWIFT: derivatives take float32-sized steps (eos/derivatives.py)
    computes_in_float32 = True

    def state_bounds(self) -> dict[str, tuple[float, float]]:
        """rho_min..rho_max (kg/m^3) of SWIFT's rho(P, T) bisection and u 1e-3..1e12 J/kg: where
        :mod:`eostool.eos.inverse` searches."""
        return {"rho": (self.params.rho_min, self.params.rho_max), "u": (1e-3, 1e12)}

    def _kernel(self, module: Any, name: str) -> Any:
        """The compiled kernel ``name`` of this precision and its parameters (see
        :func:`eostool.eos.compiled.evaluate`); each is faster than the numpy path (measured by
        benchmarks/bench_swift_c.py)."""
        if self.precision == "float32":
            from eostool.eos.tillotson_f32 import _Params32

            kernel = getattr(module, name + "32")
            q = _Params32(self.params)
        else:
            kernel = getattr(module, name)
            q = self.params
        if name == "temperature":
            self._cold_curve()
            c = _cold_table(self.params)
            return kernel, (c.u, c.slope, float(c.lo), float(c.hi), float(c.drho), float(self.params.C_V))
        return kernel, (module.params32(q) if self.precision == "float32" else module.params64(q),)

    @vectorised(kernel=("tillotson", lambda self, m: self._kernel(m, "pressure")))
    def pressure(self, rho: FloatArray, u: FloatArray) -> FloatArray:
        """Pressure P (Pa) from rho (kg/m^3) and u (J/kg)."""
        if self.precision == "float32":
            from eostool.eos.tillotson_f32 import pressure32

            return pressure32(rho, u, self.params)
        return _pressure(rho, u, self.params)

    @vectorised(kernel=("tillotson", lambda self, m: self._kernel(m, "sound_speed")))
    def sound_speed(self, rho: FloatArray, u: FloatArray) -> FloatArray:
        """Sound speed c (m/s) from rho (kg/m^3) and u (J/kg); c^2 >= A / rho_0."""
        if self.precision == "float32":
            from eostool.eos.tillotson_f32 import sound_speed32

            return sound_speed32(rho, u, self.params)
        return _sound_speed(rho, u, self.params)

    @vectorised(kernel=("tillotson", lambda self, m: self._kernel(m, "temperature")))
    def temperature(self, rho: FloatArray, u: FloatArray) -> FloatArray:
        """Temperature T (K) = max(0, (u - u_cold(rho)) / C_V), rho in kg/m^3, u in J/kg."""
        self._cold_curve()
        if self.precision == "float32":
            from eostool.eos.tillotson_f32 import temperature32

            table = _cold_table(self.params)
            return temperature32(rho, u, self.params, lambda r: _cold_u_block(r, table))
        return _temperature(rho, u, self.params)

    def cold_internal_energy(self, rho: ArrayLike) -> Any:
        """u_cold(rho) (J/kg) from SWIFT's cold-curve table, rho in kg/m^3."""
        self._cold_curve()
        return tillotson_cold_internal_energy(rho, self.params)

    @vectorised
    def flags(self, rho: FloatArray, u: FloatArray) -> Any:
        """Per point, bitwise: FLOOR where P was raised to P_min or c^2 to A / rho_0;
        RHO_BELOW / RHO_ABOVE where rho is outside [rho_cold_min, rho_cold_max], so T uses the
        first node's u_cold / a linear extrapolation; Y_BELOW where u < u_cold, so T is set to 0."""
        self._cold_curve()
        return _flags(rho, u, self.params)

    @vectorised
    def pressure_from_temperature(self, rho: FloatArray, T: FloatArray) -> FloatArray:
        """Pressure P (Pa) from rho (kg/m^3) and T (K)."""
        self._cold_curve()
        return _pressure_from_temperature(rho, T, self.params)

    @vectorised
    def internal_energy_from_temperature(self, rho: FloatArray, T: FloatArray) -> FloatArray:
        """u (J/kg) = u_cold(rho) + C_V T, rho in kg/m^3, T in K."""
        self._cold_curve()
        return _internal_energy_from_temperature(rho, T, self.params)

    @vectorised
    def density_from_pressure_temperature(self, P: FloatArray, T: FloatArray) -> FloatArray:
        """Density rho (kg/m^3) from P (Pa) and T (K) by SWIFT's bisection; NaN if out of range."""
        self._cold_curve()
        return _density_from_pressure_temperature(P, T, self.params)

    def _density_search(
        self, P: FloatArray, u: FloatArray, rho_ref: FloatArray, rho_sph: FloatArray
    ) -> tuple[FloatArray, Any]:
        from eostool.eos.tillotson_density import tillotson_density_search

        return tillotson_density_search(P, u, rho_ref, rho_sph, self.params)

    @vectorised
    def flags_rho_T(self, rho: FloatArray, T: FloatArray) -> Any:
        """Per point, bitwise: FLOOR where P(rho, T) was raised to P_min; RHO_BELOW / RHO_ABOVE
        where rho is outside the cold-curve range (u_cold clamped / extrapolated)."""
        self._cold_curve()
        u_cold, flags = _cold_lookup(rho, self.params)
        raw = _blocked(_raw_pressure_block, rho, u_cold + self.params.C_V * T, self.params)
        flags |= np.where(raw < self.params.P_min, int(Flag.FLOOR), 0)
        return flags.astype(np.int64)
