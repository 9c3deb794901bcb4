"""Tillotson P, c and T(rho, u) in SWIFT's float32 arithmetic, operation for operation.

Source: SWIFT v2026.04 ``src/equation_of_state/planetary/tillotson.h``:
``Til_pressure_from_internal_energy``, ``Til_soundspeed_from_internal_energy`` (note its
``eta = density * rho_0_inv``, where the pressure has ``density / rho_0``) and
``Til_temperature_from_internal_energy`` with ``compute_fast_u_cold``. Every expression is
evaluated in C's order (left to right, one float32 rounding per operation; C without FMA
contraction). ``expf`` is the float64 exp rounded to float32 (:func:`eostool.eos.bracket.exp`),
which equals glibc's ``expf`` almost always. SWIFT computes exp(-beta nu) and exp(-alpha nu^2) at
every state; they are used only by the expanded and hybrid states, so only those compute them here
(the values are the same). ``Tillotson(params, precision="float32")`` uses these; points are taken
in cache-sized blocks.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from eostool.eos.bracket import exp
from eostool.model import FloatArray, TillotsonParams

F4 = np.float32
_BLOCK = 1 << 16  # float32 points per block: 256 KiB arrays, measured fastest here (L2: 1 MiB)


class _Params32:
    """The parameters as float32 scalars (SWIFT's ``struct Til_params``) and the constants the C
    code computes from them, each rounded as C rounds it."""

    def __init__(self, p: TillotsonParams):
        with np.errstate(over="ignore"):
            for name in ("rho_0", "a", "b", "A", "B", "u_0", "u_iv", "u_cv", "alpha", "beta"):
                setattr(self, name, F4(getattr(p, name)))
            self.eta_min, self.eta_zero, self.P_min, self.C_V = (
                F4(p.eta_min),
                F4(p.eta_zero),
                F4(p.P_min),
                F4(p.C_V),
            )
            self.one_plus_a = F4(1) + self.a  # 1.f + mat->a
            self.two_alpha = F4(2) * self.alpha  # 2.f * mat->alpha
            self.rho_0_inv = F4(1) / self.rho_0
            self.A_rho_0_inv = self.A * self.rho_0_inv  # mat->A * rho_0_inv
            self.cut_scale = (
                F4(1) / (self.eta_min - self.eta_zero) if self.eta_min != self.eta_zero else F4(0)
            )
            self.span = self.u_cv - self.u_iv
            self.cut = max(float(self.eta_zero), float(self.eta_min))


def _cold(rho: Any, u: Any, eta: Any, q: _Params32) -> tuple[Any, Any, Any, Any, Any]:
    """eta_sq, w, w_inv, mu and P_c with the eta_zero / eta_min cut-offs, as SWIFT computes them."""
    eta_sq = eta * eta
    w = np.multiply(eta_sq, q.u_0)
    np.divide(u, w, out=w)
    w += F4(1)
    w_inv = np.divide(F4(1), w)
    mu = eta - F4(1)
    P_c = w_inv * q.b
    P_c += q.a
    P_c *= rho
    P_c *= u
    t = mu * q.A
    P_c += t
    np.multiply(mu, q.B, out=t)
    t *= mu
    P_c += t
    if eta.size and not eta.min() >= q.cut:  # not >=: a NaN in the block must not skip the cut
        i = np.flatnonzero(eta < q.cut)
        e = eta[i]
        with np.errstate(invalid="ignore"):
            scaled = P_c[i] * ((e - q.eta_zero) / (q.eta_min - q.eta_zero))
        P_c[i] = np.where(e < q.eta_zero, F4(0), np.where(e < q.eta_min, scaled, P_c[i]))
    return eta_sq, w, w_inv, mu, P_c


def _states(eta: Any, u: Any, q: _Params32) -> tuple[Any, Any]:
    """Indices not in the cold state ``(1 < eta) || (u < u_iv)``, and among them which are hybrid
    (not ``(eta < 1) && (u_cv < u)``)."""
    cold = eta > F4(1)
    cold |= u < q.u_iv
    i = np.flatnonzero(~cold)
    e, v = eta[i], u[i]
    hybrid = ~((e < F4(1)) & (q.u_cv < v))
    return i, hybrid


def _blend(v: Any, hot: Any, cold: Any, hybrid: Any, q: _Params32) -> Any:
    """SWIFT's ((u - u_iv) hot + (u_cv - u) cold) / (u_cv - u_iv) where ``hybrid``, else hot."""
    if hybrid.any():
        j = np.flatnonzero(hybrid)
        vj = v[j]
        mixed = (vj - q.u_iv) * hot[j] + (q.u_cv - vj) * cold[j]
        hot[j] = mixed / q.span
    return hot


def _exps(nu: Any, q: _Params32) -> tuple[Any, Any]:
    """expf(-beta nu) and expf(-alpha nu nu)."""
    exp_beta = np.multiply(nu, -q.beta)
    exp(exp_beta, out=exp_beta)
    exp_alpha = np.multiply(nu, -q.alpha)
    exp_alpha *= nu
    exp(exp_alpha, out=exp_alpha)
    return exp_beta, exp_alpha


def _pressure_block(rho: Any, u: Any, q: _Params32) -> Any:
    eta = rho / q.rho_0
    _, _, w_inv, mu, P = _cold(rho, u, eta, q)
    i, hybrid = _states(eta, u, q)
    if i.size:
        r, v, e, wi, m = rho[i], u[i], eta[i], w_inv[i], mu[i]
        nu = np.divide(F4(1), e)
        nu -= F4(1)
        exp_beta, exp_alpha = _exps(nu, q)
        # a * density * u + (b * density * u * w_inv + A * mu * exp_beta) * exp_alpha
        rho_u_b = r * q.b
        rho_u_b *= v
        rho_u_b *= wi
        m *= q.A
        m *= exp_beta
        rho_u_b += m
        rho_u_b *= exp_alpha
        P_e = r * q.a
        P_e *= v
        P_e += rho_u_b
        P[i] = _blend(v, P_e, P[i], hybrid, q)
    np.copyto(P, q.P_min, where=P < q.P_min)
    return P


def _sound_speed_block(rho: Any, u: Any, q: _Params32) -> Any:
    eta = rho * q.rho_0_inv
    rho_inv = np.divide(F4(1), rho)
    eta_sq, w, w_inv, mu, P_c = _cold(rho, u, eta, q)
    # c_sq_c = P_c rho_inv (1 + a + b w_inv) + b (w - 1) w_inv_sq (2 u - P_c rho_inv)
    #          + rho_inv (A + B (eta_sq - 1))
    P_rho = P_c * rho_inv
    c2 = w_inv * q.b
    c2 += q.one_plus_a
    c2 *= P_rho
    i, hybrid = _states(eta, u, q)
    two_u = u * F4(2)
    np.subtract(two_u, P_rho, out=P_rho)
    w_inv_sq = w_inv * w_inv
    s = w - F4(1)  # b (w - 1) w_inv_sq (2 u - P_c rho_inv), left to right
    s *= q.b
    s *= w_inv_sq
    s *= P_rho
    c2 += s
    np.subtract(eta_sq, F4(1), out=s)
    s *= q.B
    s += q.A
    np.multiply(rho_inv, s, out=s)
    c2 += s
    if i.size:
        r, v, e, e_sq, ww, wi, wi_sq, m, ri = (
            a[i] for a in (rho, u, eta, eta_sq, w, w_inv, w_inv_sq, mu, rho_inv)
        )
        nu = np.divide(F4(1), e)
        nu -= F4(1)
        exp_beta, exp_alpha = _exps(nu, q)
        # P_e = a * density * u + (b * density * u * w_inv + A * mu * exp_beta) * exp_alpha
        bru = r * q.b
        bru *= v
        P_e = bru * wi
        t = m * q.A
        t *= exp_beta
        P_e += t
        P_e *= exp_alpha
        au = r * q.a
        au *= v
        P_e += au
        # P_e rho_inv (1 + a + b w_inv exp_alpha)
        c2_e = wi * q.b
        c2_e *= exp_alpha
        c2_e += q.one_plus_a
        P_e *= ri  # P_e * rho_inv, used twice
        c2_e *= P_e
        # b density u w_inv_sq / eta_sq (rho_inv / u_0 (2 u - P_e rho_inv) + 2 alpha nu w rho_0_inv)
        bru *= wi_sq
        bru /= e_sq
        y = ri / q.u_0
        z = v * F4(2)
        z -= P_e
        y *= z
        np.multiply(nu, q.two_alpha, out=z)
        z *= ww
        z *= q.rho_0_inv
        y += z
        bru *= y
        # A rho_0_inv (1 + mu / eta_sq (beta + 2 alpha nu - eta)) exp_beta
        np.multiply(nu, q.two_alpha, out=z)
        z += q.beta
        z -= e
        m /= e_sq
        m *= z
        m += F4(1)
        np.multiply(m, q.A_rho_0_inv, out=m)
        m *= exp_beta
        bru += m
        bru *= exp_alpha
        c2_e += bru
        c2[i] = _blend(v, c2_e, c2[i], hybrid, q)
    np.fmax(c2, q.A_rho_0_inv, out=c2)
    return np.sqrt(c2, out=c2)


def _blocked(block: Any, rho: FloatArray, u: FloatArray, q: Any) -> FloatArray:
    """``block`` on float32 copies of cache-sized pieces of rho and u; a float64 result."""
    r, v = (np.ascontiguousarray(a).reshape(-1) for a in (rho, u))
    out = np.empty(r.size)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for s in range(0, r.size, _BLOCK):
            out[s : s + _BLOCK] = block(r[s : s + _BLOCK].astype(F4), v[s : s + _BLOCK].astype(F4), q)
    return out.reshape(np.shape(rho))


def pressure32(rho: FloatArray, u: FloatArray, p: TillotsonParams) -> FloatArray:
    """P (Pa) from rho (kg/m^3) and u (J/kg) in SWIFT's float32 arithmetic (float64 array out)."""
    return _blocked(_pressure_block, rho, u, _Params32(p))


def sound_speed32(rho: FloatArray, u: FloatArray, p: TillotsonParams) -> FloatArray:
    """c (m/s) from rho (kg/m^3) and u (J/kg) in SWIFT's float32 arithmetic (float64 array out)."""
    return _blocked(_sound_speed_block, rho, u, _Params32(p))


def temperature32(rho: FloatArray, u: FloatArray, p: TillotsonParams, cold_u32: Any) -> FloatArray:
    """T (K) = max(0, (u - u_cold) / C_V) in float32 (``Til_temperature_from_internal_energy``);
    ``cold_u32(r)`` gives compute_fast_u_cold at float32 densities r as float32."""
    q = _Params32(p)

    def block(r: Any, v: Any, q: _Params32) -> Any:
        T = cold_u32(r)
        np.subtract(v, T, out=T)
        T /= q.C_V
        np.copyto(T, F4(0), where=T < F4(0))
        return T

    return _blocked(block, rho, u, q)
