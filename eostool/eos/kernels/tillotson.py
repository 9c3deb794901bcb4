"""Compiled Tillotson kernels: P, c and T(rho, u), one loop over the points, GIL released.

Each kernel reads 1-D ``rho`` and ``u`` of any float type and writes ``out`` (float64), given the
parameters as an array ``q`` (see :func:`params64` and :func:`params32`). The float64 kernels
repeat :mod:`eostool.eos.tillotson`'s numpy expressions operation for operation (eta and nu
rounded to float32 as there); the ``*32`` kernels repeat :mod:`eostool.eos.tillotson_f32`, which
is SWIFT v2026.04 ``tillotson.h`` (``Til_pressure_from_internal_energy``,
``Til_soundspeed_from_internal_energy``, ``Til_temperature_from_internal_energy``) in float32, C's
order, with the C library's ``expf`` as SWIFT's C calls it (numpy's path rounds the float64 exp;
the two differ in the last bit at a few points in 1e5, where this gives SWIFT's value). Every
float32 constant is a float32 (numba would promote float32 * a Python float to float64).

P and c go through the points in chunks: first the compressed formula at every point of the chunk,
a loop without branches that the compiler vectorises, then again, one by one, the points in the
expanded or hybrid states (which need the two exponentials).
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

_JIT = {"nogil": True, "cache": True, "error_model": "numpy"}
F4 = np.float32
F8 = np.float64
_CHUNK = 256  # points per chunk: the branch-free pass, then the expanded/hybrid points of the chunk
# the order of the parameters in q (params64 / params32)
_NAMES = ("rho_0", "a", "b", "A", "B", "u_0", "u_iv", "u_cv", "alpha", "beta", "eta_min", "eta_zero", "P_min")


def params64(p: Any) -> Any:
    """The parameters of :class:`TillotsonParams` ``p`` as a float64 array, in the kernels' order."""
    return np.array([float(getattr(p, name)) for name in _NAMES])


def params32(q: Any) -> Any:
    """The float32 parameters of :mod:`eostool.eos.tillotson_f32`'s ``_Params32`` ``q`` and the
    constants it derives, as a float32 array in the kernels' order."""
    names = (*_NAMES, "one_plus_a", "two_alpha", "rho_0_inv", "A_rho_0_inv", "span")
    return np.array([getattr(q, name) for name in names], dtype=F4)


@numba.njit(inline="always")
def _maximum(x, floor):  # pragma: no cover - compiled
    """np.maximum: NaN if either is NaN, the second where they are equal (0 for -0 and 0)."""
    if x != x or floor != floor:
        return x + floor
    return x if x > floor else floor


@numba.njit(inline="always")
def _pressure64(r, v, q):  # pragma: no cover - compiled
    """eta, w, the compressed pressure P_c with the eta_zero / eta_min cut-offs and mu, as
    tillotson._cold_part (eta rounded as SWIFT's float32)."""
    rho_0, a, b, A, B, u_0, eta_min, eta_zero = q[0], q[1], q[2], q[3], q[4], q[5], q[10], q[11]
    eta = F8(F4(r) / F4(rho_0))
    w = u_0 * (eta * eta)
    w = v / w + 1.0
    P_c = (b / w + a) * r * v
    mu = eta - 1.0
    P_c += (mu * B + A) * mu
    if eta < eta_zero:
        P_c = 0.0
    elif eta < eta_min:
        P_c = P_c * ((eta - eta_zero) / (eta_min - eta_zero))
    return eta, w, P_c, mu


@numba.njit(inline="always")
def _expanded64(r, v, eta, w, q):  # pragma: no cover - compiled
    a, b, A, alpha, beta = q[1], q[2], q[3], q[8], q[9]
    nu = F8(F4(1.0) / F4(eta) - F4(1.0))
    exp_beta = math.exp(-beta * nu)
    exp_alpha = math.exp(-alpha * nu * nu)
    rho_u = r * v
    P_e = a * rho_u + (b * rho_u / w + A * (eta - 1.0) * exp_beta) * exp_alpha
    return nu, exp_beta, exp_alpha, P_e


@numba.njit(inline="always")
def _pressure64_at(r, v, q):  # pragma: no cover - compiled
    """P(rho, u) (Pa) at one point, float64, floored at P_min."""
    u_iv, u_cv, P_min = q[6], q[7], q[12]
    eta, w, P, _ = _pressure64(r, v, q)
    if not (eta > 1.0 or v < u_iv):
        P_e = _expanded64(r, v, eta, w, q)[3]
        if not (eta < 1.0 and u_cv < v):
            P_e = ((v - u_iv) * P_e + (u_cv - v) * P) / (u_cv - u_iv)
        P = P_e
    return _maximum(P, P_min)


@numba.njit(**_JIT)
def pressure(rho, u, q, out):  # pragma: no cover - compiled
    """P(rho, u) (Pa), float64, floored at P_min. Per chunk: the compressed pressure at every
    point in a branch-free loop (vectorised), then the expanded and hybrid points again."""
    u_iv, P_min = q[6], q[12]
    hot = np.empty(_CHUNK, dtype=np.bool_)
    for start in range(0, out.size, _CHUNK):
        m = min(_CHUNK, out.size - start)
        for k in range(m):
            r, v = F8(rho[start + k]), F8(u[start + k])
            eta, _, P, _ = _pressure64(r, v, q)
            hot[k] = not (eta > 1.0 or v < u_iv)
            out[start + k] = _maximum(P, P_min)
        for k in range(m):
            if hot[k]:
                out[start + k] = _pressure64_at(F8(rho[start + k]), F8(u[start + k]), q)


@numba.njit(**_JIT)
def sound_speed(rho, u, q, out):  # pragma: no cover - compiled
    """c(rho, u) (m/s), float64, with c^2 >= A / rho_0 (Kegerreis et al. 2019, as in SWIFT);
    chunked as :func:`pressure`."""
    u_iv = q[6]
    hot = np.empty(_CHUNK, dtype=np.bool_)
    for start in range(0, out.size, _CHUNK):
        m = min(_CHUNK, out.size - start)
        for k in range(m):
            r, v = F8(rho[start + k]), F8(u[start + k])
            eta = F8(F4(r) / F4(q[0]))
            hot[k] = not (eta > 1.0 or v < u_iv)
            out[start + k] = _sound_speed64_at(r, v, q, False)
        for k in range(m):
            if hot[k]:
                out[start + k] = _sound_speed64_at(F8(rho[start + k]), F8(u[start + k]), q, True)


@numba.njit(inline="always")
def _sound_speed64_at(r, v, q, expanded):  # pragma: no cover - compiled
    """c at one point; the compressed formula only unless ``expanded`` (then SWIFT's choice)."""
    rho_0, a, b, A, B, u_0, u_iv, u_cv = q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7]
    alpha, beta = q[8], q[9]
    one_a = 1.0 + a
    two_alpha = 2.0 * alpha
    floor = A / rho_0
    eta, w, P_c, _ = _pressure64(r, v, q)
    w_inv = 1.0 / w
    P_rho = P_c / r
    c2 = P_rho * (one_a + b * w_inv)
    c2 += b * (w - 1.0) * w_inv * w_inv * (2.0 * v - P_rho)
    c2 += (A + B * (eta * eta - 1.0)) / r
    if expanded and not (eta > 1.0 or v < u_iv):
        nu, exp_beta, exp_alpha, P_e = _expanded64(r, v, eta, w, q)
        mu = eta - 1.0
        e_sq = eta * eta
        thermal = b * r * v * w_inv * w_inv / e_sq
        thermal *= (2.0 * v - P_e / r) / (r * u_0) + two_alpha * nu * w / rho_0
        elastic = A / rho_0 * (1.0 + mu / e_sq * (beta + two_alpha * nu - eta)) * exp_beta
        c2_e = P_e / r * (one_a + b * w_inv * exp_alpha) + (thermal + elastic) * exp_alpha
        if not (eta < 1.0 and u_cv < v):
            c2_e = ((v - u_iv) * c2_e + (u_cv - v) * c2) / (u_cv - u_iv)
        c2 = c2_e
    return math.sqrt(c2 if c2 >= floor or floor != floor else floor)  # np.fmax


@numba.njit(inline="always")
def _cold_u32(r, table, slope, lo, hi, drho):  # pragma: no cover - compiled
    """compute_fast_u_cold at the float32 density r, as tillotson._cold_u_block."""
    n = table.size
    d = r - lo
    x = d / drho
    if x > F4(-1.0) and x < F4(n - 1):
        k = 0 if x < F4(0.0) else min(int(x), n - 2)
        d = d - F4(k) * drho
        return d * slope[k] + table[k]
    if r != r:
        return r
    if r < lo:
        return table[0]
    return table[n - 1] + slope[n - 2] * (r - hi)


@numba.njit(**_JIT)
def temperature(rho, u, table, slope, lo, hi, drho, C_V, out):  # pragma: no cover - compiled
    """T = max(0, (u - u_cold) / C_V) (K), float64 (u_cold in float32, as SWIFT's table)."""
    lo, hi, drho = F4(lo), F4(hi), F4(drho)
    for i in range(out.size):
        T = (F8(u[i]) - F8(_cold_u32(F4(rho[i]), table, slope, lo, hi, drho))) / C_V
        out[i] = 0.0 if T < 0.0 else T


@numba.njit(**_JIT)
def temperature32(rho, u, table, slope, lo, hi, drho, C_V, out):  # pragma: no cover - compiled
    """Til_temperature_from_internal_energy in float32: max(0, (u - u_cold) / C_V) (K)."""
    lo, hi, drho, c_v = F4(lo), F4(hi), F4(drho), F4(C_V)
    for i in range(out.size):
        T = (F4(u[i]) - _cold_u32(F4(rho[i]), table, slope, lo, hi, drho)) / c_v
        out[i] = F4(0.0) if T < F4(0.0) else T


@numba.njit(inline="always")
def _cold32(r, v, eta, q):  # pragma: no cover - compiled
    """eta_sq, w, w_inv, mu, P_c as tillotson_f32._cold (float32)."""
    a, b, A, B, u_0, eta_min, eta_zero = q[1], q[2], q[3], q[4], q[5], q[10], q[11]
    one = F4(1.0)
    eta_sq = eta * eta
    w = v / (eta_sq * u_0) + one
    w_inv = one / w
    mu = eta - one
    P_c = (w_inv * b + a) * r * v + mu * A + mu * B * mu
    if eta < eta_zero:
        P_c = F4(0.0)
    elif eta < eta_min:
        P_c = P_c * ((eta - eta_zero) / (eta_min - eta_zero))
    return eta_sq, w, w_inv, mu, P_c


@numba.njit(inline="always")
def _exps32(eta, q):  # pragma: no cover - compiled
    """nu, expf(-beta nu), expf(-alpha nu nu)."""
    alpha, beta = q[8], q[9]
    one = F4(1.0)
    nu = one / eta - one
    exp_beta = math.exp(nu * -beta)  # float32: the C library's expf, as SWIFT's C calls it
    exp_alpha = math.exp(nu * -alpha * nu)
    return nu, exp_beta, exp_alpha


@numba.njit(**_JIT)
def pressure32(rho, u, q, out):  # pragma: no cover - compiled
    """Til_pressure_from_internal_energy in float32 (Pa); chunked as :func:`pressure`."""
    u_iv = q[6]
    hot = np.empty(_CHUNK, dtype=np.bool_)
    for start in range(0, out.size, _CHUNK):
        m = min(_CHUNK, out.size - start)
        for k in range(m):
            r, v = F4(rho[start + k]), F4(u[start + k])
            hot[k] = not (r / q[0] > F4(1.0) or v < u_iv)
            out[start + k] = _pressure32_at(r, v, q, False)
        for k in range(m):
            if hot[k]:
                out[start + k] = _pressure32_at(F4(rho[start + k]), F4(u[start + k]), q, True)


@numba.njit(inline="always")
def _pressure32_at(r, v, q, expanded):  # pragma: no cover - compiled
    rho_0, a, b, A, u_iv, u_cv, P_min, span = q[0], q[1], q[2], q[3], q[6], q[7], q[12], q[17]
    one = F4(1.0)
    eta = r / rho_0
    _, _, w_inv, mu, P = _cold32(r, v, eta, q)
    if expanded and not (eta > one or v < u_iv):
        _, exp_beta, exp_alpha = _exps32(eta, q)
        P_e = r * a * v + (r * b * v * w_inv + mu * A * exp_beta) * exp_alpha
        if not (eta < one and u_cv < v):
            P_e = ((v - u_iv) * P_e + (u_cv - v) * P) / span
        P = P_e
    return P_min if P < P_min else P


@numba.njit(**_JIT)
def sound_speed32(rho, u, q, out):  # pragma: no cover - compiled
    """Til_soundspeed_from_internal_energy in float32 (m/s), c^2 >= A / rho_0; chunked as
    :func:`pressure`."""
    u_iv, rho_0_inv = q[6], q[15]
    hot = np.empty(_CHUNK, dtype=np.bool_)
    for start in range(0, out.size, _CHUNK):
        m = min(_CHUNK, out.size - start)
        for k in range(m):
            r, v = F4(rho[start + k]), F4(u[start + k])
            hot[k] = not (r * rho_0_inv > F4(1.0) or v < u_iv)
            out[start + k] = _sound_speed32_at(r, v, q, False)
        for k in range(m):
            if hot[k]:
                out[start + k] = _sound_speed32_at(F4(rho[start + k]), F4(u[start + k]), q, True)


@numba.njit(inline="always")
def _sound_speed32_at(r, v, q, expanded):  # pragma: no cover - compiled
    a, b, A, B, u_0, u_iv, u_cv, beta = q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[9]
    one_plus_a, two_alpha, rho_0_inv, A_rho_0_inv, span = q[13], q[14], q[15], q[16], q[17]
    one, two = F4(1.0), F4(2.0)
    eta = r * rho_0_inv
    rho_inv = one / r
    eta_sq, w, w_inv, mu, P_c = _cold32(r, v, eta, q)
    P_rho = P_c * rho_inv
    c2 = (w_inv * b + one_plus_a) * P_rho
    c2 += (w - one) * b * (w_inv * w_inv) * (v * two - P_rho)
    c2 += rho_inv * ((eta_sq - one) * B + A)
    if expanded and not (eta > one or v < u_iv):
        nu, exp_beta, exp_alpha = _exps32(eta, q)
        bru = r * b * v
        P_e = ((bru * w_inv + mu * A * exp_beta) * exp_alpha + r * a * v) * rho_inv
        c2_e = (w_inv * b * exp_alpha + one_plus_a) * P_e
        thermal = bru * (w_inv * w_inv) / eta_sq
        thermal *= rho_inv / u_0 * (v * two - P_e) + nu * two_alpha * w * rho_0_inv
        elastic = ((mu / eta_sq * (nu * two_alpha + beta - eta) + one) * A_rho_0_inv) * exp_beta
        c2_e += (thermal + elastic) * exp_alpha
        if not (eta < one and u_cv < v):
            c2_e = ((v - u_iv) * c2_e + (u_cv - v) * c2) / span
        c2 = c2_e
    c2 = c2 if c2 >= A_rho_0_inv or A_rho_0_inv != A_rho_0_inv else A_rho_0_inv  # fmaxf
    return np.sqrt(c2)
