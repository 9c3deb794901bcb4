"""Density from pressure and internal energy for the Tillotson EoS, as SWIFT finds it.

Transcribed from SWIFT v2026.04 ``src/equation_of_state/planetary/tillotson.h``,
``Til_density_from_pressure_and_internal_energy(P, u, rho_ref, rho_sph)``, operation for operation
in float32 and vectorised over points:

- P <= P_min or u == 0: rho_sph, with no search (:attr:`Flag.INPUT_EDGE`).
- Five curves: cold_min and hybrid_min (the compressed part scaled by (eta - eta_zero) /
  (eta_min - eta_zero)), cold, hybrid (the linear blend in u), hot. u <= u_iv allows cold_min and
  cold; u <= u_cv hybrid_min, hybrid and cold; above u_cv hot and cold. The curve on which rho_ref
  lies is searched first, then the others in SWIFT's order.
- On each curve, at most 10 Newton-Raphson steps from rho_ref, which is first moved onto the curve's
  density range (eta_min rho_0 and rho_0 are its ends), as is every step. A step converges when the
  relative residual |P(rho) - P| / P, computed *before* the step, is below 1e-5; the stepped density
  is returned. A curve is left when a step does not move the density (stuck at an end of its range).
- No root on any curve: rho_sph (:attr:`Flag.NO_ROOT`).

Where eta_min = 0 (iron, granite and basalt in v2026.04) the cold_min and hybrid_min curves divide by
eta_min - eta_zero = 0; SWIFT then iterates on NaN and leaves the curve after 10 steps, and so does
this transcription. SI units: P in Pa, u in J/kg, densities in kg/m^3.
"""

from __future__ import annotations

import numpy as np

from eostool.eos.base import Flag
from eostool.eos.bracket import exp
from eostool.model import FloatArray, TillotsonParams

#: SWIFT's ``enum Til_region``.
NONE, COLD_MIN, COLD, HYBRID_MIN, HYBRID, HOT = range(6)
MAX_ITER = 10  # SWIFT's max_iter
TOL = np.float32(1e-5)  # SWIFT's tol

_F = np.float32


class _Q:
    """The parameters as float32 scalars, as SWIFT's struct Til_params holds them."""

    def __init__(self, p: TillotsonParams):
        for name in ("rho_0", "a", "b", "A", "B", "u_0", "u_iv", "u_cv", "alpha", "beta"):
            setattr(self, name, _F(getattr(p, name)))
        self.eta_min, self.eta_zero, self.P_min = _F(p.eta_min), _F(p.eta_zero), _F(p.P_min)
        self.rho_eta_min = self.eta_min * self.rho_0


def _curve_order(u: FloatArray, eta_ref: FloatArray, q: _Q) -> np.ndarray:
    """SWIFT's ``possible_curves``: shape (n, 3), the curves to search, in order."""
    n = u.size
    order = np.zeros((n, 3), dtype=np.int8)
    r1 = u <= q.u_iv
    r2 = ~r1 & (u <= q.u_cv)
    r3 = ~r1 & ~r2
    low, mid = eta_ref <= q.eta_min, eta_ref <= 1
    order[r1 & low] = (COLD_MIN, COLD, NONE)
    order[r1 & ~low] = (COLD, COLD_MIN, NONE)
    order[r2 & low] = (HYBRID_MIN, HYBRID, COLD)
    order[r2 & ~low & mid] = (HYBRID, COLD, HYBRID_MIN)
    order[r2 & ~mid] = (COLD, HYBRID, HYBRID_MIN)
    order[r3 & mid] = (HOT, COLD, NONE)
    order[r3 & ~mid] = (COLD, HOT, NONE)
    return order


def _constrain(rho: FloatArray, curve: np.ndarray, region_1: np.ndarray, q: _Q) -> FloatArray:
    """Move rho onto its curve's density range, as SWIFT does before and after every step. The
    range depends on the curve, and for the cold curve on the u region (``region_1``: u <= u_iv,
    where the cold curve starts at eta_min rho_0; above u_iv it starts at rho_0)."""
    below_eta_min = (curve == COLD_MIN) | (curve == HYBRID_MIN)
    rho = np.where(below_eta_min & (rho > q.rho_eta_min), q.rho_eta_min, rho)
    above_eta_min = (curve == HYBRID) | ((curve == COLD) & region_1)
    rho = np.where(above_eta_min & (rho < q.rho_eta_min), q.rho_eta_min, rho)
    below_rho_0 = (curve == HYBRID) | (curve == HOT)
    rho = np.where(below_rho_0 & (rho > q.rho_0), q.rho_0, rho)
    above_rho_0 = (curve == COLD) & ~region_1
    return np.where(above_rho_0 & (rho < q.rho_0), q.rho_0, rho)


def _step(
    rho: FloatArray, u: FloatArray, P: FloatArray, curve: np.ndarray, q: _Q
) -> tuple[FloatArray, FloatArray]:
    """One Newton-Raphson step on each point's curve: (new rho before constraining, P_fraction)."""
    one, two = _F(1.0), _F(2.0)
    eta = rho / q.rho_0
    eta_sq = eta * eta
    mu = eta - one
    nu = one / eta - one
    w = u / (q.u_0 * eta_sq) + one
    w_inv = one / w
    exp1 = exp(-q.beta * nu)
    exp2 = exp(-q.alpha * nu * nu)
    s = u + q.u_0 * eta_sq
    dw_inv = (two * q.u_0 * u * eta / q.rho_0) / (s * s)
    dmu = one / q.rho_0
    dmu_sq = two * rho / (q.rho_0 * q.rho_0) - two / q.rho_0
    dexp1 = q.beta * q.rho_0 * exp1 / (rho * rho)
    dexp2 = two * q.alpha * q.rho_0 * (q.rho_0 - rho) * exp2 / (rho * rho * rho)
    base = (q.a + q.b * w_inv) * rho * u + q.A * mu + q.B * mu * mu
    dbase = (q.a + q.b * w_inv) * u + q.b * u * rho * dw_inv + q.A * dmu + q.B * dmu_sq
    span = q.eta_min - q.eta_zero
    is_min = (curve == COLD_MIN) | (curve == HYBRID_MIN)
    P_c = np.where(is_min, base * (eta - q.eta_zero) / span - P, base - P)
    dP_c = np.where(is_min, dbase * (eta - q.eta_zero) / span + base * (one / (q.rho_0 * span)), dbase)
    P_h = q.a * rho * u + (q.b * rho * u * w_inv + q.A * mu * exp1) * exp2 - P
    dP_h = (
        q.a * u
        + (q.b * u * w_inv + q.b * u * rho * dw_inv + q.A * mu * dexp1 + q.A * exp1 * dmu) * exp2
        + (q.b * rho * u * w_inv + q.A * mu * exp1) * dexp2
    )
    span_u = q.u_cv - q.u_iv
    P_y = ((u - q.u_iv) * P_h + (q.u_cv - u) * P_c) / span_u
    dP_y = ((u - q.u_iv) * dP_h + (q.u_cv - u) * dP_c) / span_u
    hybrid = (curve == HYBRID) | (curve == HYBRID_MIN)
    residual = np.where(hybrid, P_y, np.where(curve == HOT, P_h, P_c))
    slope = np.where(hybrid, dP_y, np.where(curve == HOT, dP_h, dP_c))
    return rho - residual / slope, residual / P


def tillotson_density_search(
    P: FloatArray, u: FloatArray, rho_ref: FloatArray, rho_sph: FloatArray, params: TillotsonParams
) -> tuple[FloatArray, np.ndarray]:
    """rho (kg/m^3) with P(rho, u) = P (Pa) by SWIFT's search from rho_ref, and the flags per point
    (1-D float64 inputs of one size; see the module notes). Returns float64 arrays of float32 values."""
    q = _Q(params)
    P32, u32, ref32, sph32 = (np.asarray(v, dtype=np.float64).astype(_F) for v in (P, u, rho_ref, rho_sph))
    n = P32.size
    result = sph32.copy()
    flags = np.zeros(n, dtype=np.int64)
    edge = (P32 <= q.P_min) | (u32 == 0)
    flags[edge] = int(Flag.INPUT_EDGE)
    found = np.zeros(n, dtype=bool)
    with np.errstate(all="ignore"):
        order = _curve_order(u32, ref32 / q.rho_0, q)
        region_1 = u32 <= q.u_iv
        stopped = edge.copy()  # SWIFT's `break` at a NONE curve ends the whole search
        for i in range(3):
            stopped |= order[:, i] == NONE
            todo = np.flatnonzero(~stopped & ~found)
            curve = order[todo, i]
            rho = ref32[todo]
            if i > 0:
                rho = _constrain(rho, curve, region_1[todo], q)
            last = np.full(todo.size, _F(-1e5))
            live = np.arange(todo.size)
            for _ in range(MAX_ITER):
                if not live.size:
                    break
                at = todo[live]
                new, fraction = _step(rho[live], u32[at], P32[at], curve[live], q)
                new = _constrain(new, curve[live], region_1[at], q)
                rho[live] = new
                converged = np.abs(fraction) < TOL
                done = todo[live[converged]]
                result[done], found[done] = new[converged], True
                stuck = ~converged & (new == last[live])
                last[live] = new
                live = live[~converged & ~stuck]
    flags[~edge & ~found] |= int(Flag.NO_ROOT)
    return result.astype(np.float64), flags
