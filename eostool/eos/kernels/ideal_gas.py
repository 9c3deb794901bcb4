"""Compiled ideal-gas kernels: one loop over the points per quantity, GIL released.

Each kernel reads 1-D ``rho`` and ``u`` of any float type and writes ``out`` (float64). The
float64 kernels repeat :mod:`eostool.eos.ideal_gas`'s expressions in the same order, so give the
same bits; the ``*32`` kernels compute in float32 as SWIFT v2026.04 ``ideal_gas.h`` does
(``idg_pressure_from_internal_energy``, ``idg_soundspeed_from_internal_energy``,
``idg_entropy_from_internal_energy``; gamma the float32 ``hydro_gamma``), with the C library's
``powf`` bits as SWIFT (and numpy's float32 power): :func:`~eostool.eos.kernels.powf.power32`
where it is sure of them, ``powf`` itself at the few points where it is not.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from eostool.eos.kernels.powf import exp_rounded, y_ln

_JIT = {"nogil": True, "cache": True, "error_model": "numpy"}
F4 = np.float32
#: points per block of the float32 entropy (its scratch: 8 kB, in the L1 cache)
BLOCK = 1024


@numba.njit(**_JIT)
def pressure(rho, u, gamma, out):  # pragma: no cover - compiled
    """P = (gamma - 1) u rho (Pa), float64."""
    gm1 = gamma - 1.0
    for i in range(out.size):
        out[i] = gm1 * np.float64(u[i]) * np.float64(rho[i])


@numba.njit(**_JIT)
def sound_speed(rho, u, gamma, out):  # pragma: no cover - compiled
    """c = sqrt(u gamma (gamma - 1)) (m/s), float64."""
    gm1 = gamma - 1.0
    for i in range(out.size):
        out[i] = math.sqrt(np.float64(u[i]) * gamma * gm1)


@numba.njit(**_JIT)
def entropy(rho, u, gamma, out):  # pragma: no cover - compiled
    """SWIFT's entropic function A = (gamma - 1) u rho^(1 - gamma), float64."""
    gm1 = gamma - 1.0
    power = 1.0 - gamma
    for i in range(out.size):
        out[i] = gm1 * np.float64(u[i]) * np.float64(rho[i]) ** power


@numba.njit(**_JIT)
def temperature(rho, u, c_v, out):  # pragma: no cover - compiled
    """T = u / c_v (K), float64."""
    for i in range(out.size):
        out[i] = np.float64(u[i]) / c_v


@numba.njit(**_JIT)
def pressure32(rho, u, gamma, out):  # pragma: no cover - compiled
    """idg_pressure_from_internal_energy: (gamma - 1.f) * u * density in float32."""
    gm1 = F4(gamma) - F4(1.0)
    for i in range(out.size):
        out[i] = gm1 * F4(u[i]) * F4(rho[i])


@numba.njit(**_JIT)
def sound_speed32(rho, u, gamma, out):  # pragma: no cover - compiled
    """idg_soundspeed_from_internal_energy: sqrtf(u * gamma * (gamma - 1.f)) in float32."""
    g = F4(gamma)
    gm1 = g - F4(1.0)
    for i in range(out.size):
        out[i] = np.sqrt(F4(u[i]) * g * gm1)


@numba.njit(**_JIT)
def entropy32(rho, u, gamma, out):  # pragma: no cover - compiled
    """idg_entropy_from_internal_energy: (gamma - 1.f) * u * powf(density, 1.f - gamma)."""
    g = F4(gamma)
    gm1 = g - F4(1.0)
    power = F4(1.0) - g
    scratch = np.empty(BLOCK)
    for start in range(0, out.size, BLOCK):
        x, y, a = rho[start : start + BLOCK], u[start : start + BLOCK], out[start : start + BLOCK]
        # two vectorised loops over a block in cache (two short chains of dependent operations
        # overlap better than one long one): powf's bits where power32 is sure of them, else NaN
        for i in range(a.size):
            scratch[i] = y_ln(F4(x[i]), power)
        for i in range(a.size):
            a[i] = gm1 * F4(y[i]) * exp_rounded(scratch[i], power)
        for i in range(a.size):  # the rest (NaN results again too): the C library's powf
            if a[i] != a[i]:
                a[i] = gm1 * F4(y[i]) * math.pow(F4(x[i]), power)


@numba.njit(**_JIT)
def temperature32(rho, u, c_v, out):  # pragma: no cover - compiled
    """T = u / c_v (K) in float32 (an eostool extension: SWIFT's ideal gas has no T)."""
    c = F4(c_v)
    for i in range(out.size):
        out[i] = F4(u[i]) / c
