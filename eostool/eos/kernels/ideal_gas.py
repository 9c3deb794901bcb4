"""Compiled ideal-gas kernels: one loop over the points per quantity, GIL released.

Each kernel reads 1-D ``rho`` and ``u`` of any float type and writes ``out`` (float64). The
float64 kernels repeat :mod:`eostool.eos.ideal_gas`'s expressions in the same order, so give the
same bits; the ``*32`` kernels compute in float32 as SWIFT v2026.04 ``ideal_gas.h`` does
(``idg_pressure_from_internal_energy``, ``idg_soundspeed_from_internal_energy``,
``idg_entropy_from_internal_energy``; gamma the float32 ``hydro_gamma``), calling the C library's
``powf`` as SWIFT does (and as numpy's float32 power does).
"""

from __future__ import annotations

import math

import numba
import numpy as np

_JIT = {"nogil": True, "cache": True, "error_model": "numpy"}
F4 = np.float32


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
    for i in range(out.size):
        out[i] = gm1 * F4(u[i]) * math.pow(F4(rho[i]), power)  # float32: the C library's powf


@numba.njit(**_JIT)
def temperature32(rho, u, c_v, out):  # pragma: no cover - compiled
    """T = u / c_v (K) in float32 (an eostool extension: SWIFT's ideal gas has no T)."""
    c = F4(c_v)
    for i in range(out.size):
        out[i] = F4(u[i]) / c
