"""Compiled (numba) HM80 look-ups: P, c and T from (rho, u), one loop over the points.

They repeat :mod:`eostool.eos.hm80`'s numpy path operation for operation (SWIFT's ``hm80.h``: the
clamped uniform cell, the position in it, the bilinear weights, P = 0 for u <= 0, NaN for rho <= 0,
the bulk-modulus or ideal-gas sound speed with its P_min floor, and eostool's T), in the grid's
precision: float32 grids compute in float32 with SWIFT's float32 steps, every constant of the
grid's type, log and exp the float64 functions rounded to float32 as :mod:`eostool.eos.bracket`
does. The kernels take float64 inputs and write float64 outputs; they let go of the GIL.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numba
import numpy as np


class Grid(NamedTuple):
    """A :class:`~eostool.eos.hm80.UniformGrid` as the kernels read it (numbers of its float type)."""

    log_rho_min: Any
    log_u_min: Any
    inv_log_rho_step: Any
    inv_log_u_step: Any
    log_rho_step: Any  # SWIFT's float32 steps; 0 in float64 (position (x - min) * inv - i)
    log_u_step: Any
    swift_position: bool  # float32: the position as SWIFT writes it, ((x - min) - i * step) * inv
    values: Any  # (num_rho, num_u)


def grid(uniform: Any) -> Grid:
    """The kernels' view of a :class:`~eostool.eos.hm80.UniformGrid`."""
    real = uniform.dtype if isinstance(uniform.dtype, type) else np.dtype(uniform.dtype).type
    num_rho, num_u = uniform.num_rho, uniform.num_u
    values = np.ascontiguousarray(uniform.corners[0].reshape(num_rho, num_u), dtype=real)
    swift = uniform.log_rho_step is not None
    return Grid(
        real(uniform.log_rho_min),
        real(uniform.log_u_min),
        real(uniform.inv_log_rho_step),
        real(uniform.inv_log_u_step),
        real(uniform.log_rho_step if swift else 0.0),
        real(uniform.log_u_step if swift else 0.0),
        swift,
        values,
    )


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _log(x):
    return type(x)(math.log(np.float64(x)))


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _exp(x):
    return type(x)(math.exp(np.float64(x)))


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _cell(x, log_min, inv_step, step, swift, top):
    """(clamped cell index as a float, position in the cell), as hm80._cell computes them."""
    x = x - log_min
    index = x * inv_step
    if index < 0:
        index = top - top
    if index > top:
        index = top
    index = np.floor(index)
    if swift:
        return index, (x - index * step) * inv_step
    return index, x * inv_step - index


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _interpolate(values, a, i_rho, b, i_u, one):
    """SWIFT's bilinear interpolation in the cell (i_rho, i_u), as hm80._interpolate_block rounds it
    (a NaN position reads cell 0: its NaN weight decides the result)."""
    if i_rho != i_rho or i_u != i_u:
        i, j = 0, 0
    else:
        i, j = int(i_rho), int(i_u)
    one_minus_b = one - b
    lower = values[i, j] * one_minus_b + values[i, j + 1] * b
    upper = values[i + 1, j] * one_minus_b + values[i + 1, j + 1] * b
    return lower * (one - a) + upper * a


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _at(values, lo_rho, lo_u, inv_rho, inv_u, step_rho, step_u, swift, r, e):
    """The grid's interpolant at float (rho, u) of its type."""
    one = type(r)(1.0)
    top_rho = type(r)(values.shape[0] - 2)
    top_u = type(r)(values.shape[1] - 2)
    i_rho, a = _cell(_log(r), lo_rho, inv_rho, step_rho, swift, top_rho)
    i_u, b = _cell(_log(e), lo_u, inv_u, step_u, swift, top_u)
    return _interpolate(values, a, i_rho, b, i_u, one)


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _pressure_at(g_values, lo_rho, lo_u, inv_rho, inv_u, step_rho, step_u, swift, r, e):
    """P at float (rho, u): exp of the ln P interpolant; 0 for u <= 0, NaN where rho is not > 0."""
    value = _exp(_at(g_values, lo_rho, lo_u, inv_rho, inv_u, step_rho, step_u, swift, r, e))
    if e <= 0:
        value = type(r)(0.0)
    if not r > 0:
        value = type(r)(np.nan)
    return value


@numba.njit(nogil=True, cache=True, error_model="numpy")
def pressure(g, rho, u, out):
    """P(rho, u) (Pa) of every point into ``out`` (float64), from a grid of ln P."""
    real = g.log_rho_min
    v, lo_rho, lo_u, inv_rho, inv_u = (
        g.values,
        g.log_rho_min,
        g.log_u_min,
        g.inv_log_rho_step,
        g.inv_log_u_step,
    )
    step_rho, step_u, swift = g.log_rho_step, g.log_u_step, g.swift_position
    for k in range(rho.size):
        r = type(real)(rho[k])
        e = type(real)(u[k])
        out[k] = _pressure_at(v, lo_rho, lo_u, inv_rho, inv_u, step_rho, step_u, swift, r, e)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def sound_speed(g, bulk_modulus, P_min, gamma, rho, u, out):
    """c(rho, u) (m/s): sqrt(K / rho) for a non-zero bulk modulus K, else sqrt(gamma P / rho) with
    P from the grid of ln P, sqrt(gamma P_min / rho) where that is not positive (all of the grid's
    float type)."""
    real = g.log_rho_min
    v, lo_rho, lo_u, inv_rho, inv_u = (
        g.values,
        g.log_rho_min,
        g.log_u_min,
        g.inv_log_rho_step,
        g.inv_log_u_step,
    )
    step_rho, step_u, swift = g.log_rho_step, g.log_u_step, g.swift_position
    if bulk_modulus != 0:
        for k in range(rho.size):
            out[k] = math.sqrt(bulk_modulus / type(real)(rho[k]))
        return
    floor_factor = gamma * P_min
    for k in range(rho.size):
        r = type(real)(rho[k])
        e = type(real)(u[k])
        c = math.sqrt(
            _pressure_at(v, lo_rho, lo_u, inv_rho, inv_u, step_rho, step_u, swift, r, e) * gamma / r
        )
        if c <= 0:
            c = math.sqrt(floor_factor / r)
        out[k] = c


@numba.njit(nogil=True, cache=True, error_model="numpy")
def temperature(g, rho, u, out):
    """T(rho, u) (K) from a grid of T: eostool's rule, the interpolant floored at 0; 0 for u <= 0,
    NaN where rho is not > 0."""
    real = g.log_rho_min
    v, lo_rho, lo_u, inv_rho, inv_u = (
        g.values,
        g.log_rho_min,
        g.log_u_min,
        g.inv_log_rho_step,
        g.inv_log_u_step,
    )
    step_rho, step_u, swift = g.log_rho_step, g.log_u_step, g.swift_position
    zero = type(real)(0.0)
    for k in range(rho.size):
        r = type(real)(rho[k])
        e = type(real)(u[k])
        value = _at(v, lo_rho, lo_u, inv_rho, inv_u, step_rho, step_u, swift, r, e)
        if value < zero:
            value = zero
        if e <= zero:
            value = zero
        if not r > zero:
            value = type(real)(np.nan)
        out[k] = value


def _flat(values: Any) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=np.float64).reshape(-1)


def evaluate(kernel: Any, uniform: Any, rho: Any, u: Any, *extra: Any) -> np.ndarray:
    """``kernel`` (``pressure``, ``sound_speed`` with ``extra`` = (K, P_min, gamma), ``temperature``)
    on a :class:`~eostool.eos.hm80.UniformGrid` at broadcast (rho, u): a float64 array."""
    found = uniform.__dict__.get("_kernel_grid") if hasattr(uniform, "__dict__") else None
    if found is None:
        found = grid(uniform)
        object.__setattr__(uniform, "_kernel_grid", found)  # (a frozen dataclass)
    rho_a, u_a = np.broadcast_arrays(np.asarray(rho, dtype=np.float64), np.asarray(u, dtype=np.float64))
    shape = rho_a.shape
    out = np.empty(rho_a.size, dtype=np.float64)
    real = type(found.log_rho_min)
    kernel(found, *(real(x) for x in extra), _flat(rho_a), _flat(u_a), out)
    return out.reshape(shape)
