"""Compiled (numba) HM80 look-ups: P, c and T from (rho, u), one loop over the points.

They repeat :mod:`eostool.eos.hm80`'s numpy path operation for operation (SWIFT's ``hm80.h``: the
clamped uniform cell, the position in it, the bilinear weights, P = 0 for u <= 0, NaN for rho <= 0,
the bulk-modulus or ideal-gas sound speed with its P_min floor, and eostool's T), in the grid's
precision: float32 grids compute in float32 with SWIFT's float32 steps, every constant of the
grid's type. The one difference: float32 grids take ln rho, ln u and e^(ln P) from the C library's
``logf`` and ``expf``, as SWIFT's C does, where the numpy path rounds the float64 functions; glibc's
differ from those in a last bit at about 7 points in 1e4, and there the kernels give SWIFT's value
(HM80_rock P: 99.98 % of random states bit-identical to SWIFT's C, against 99.87 %; and faster than
:mod:`eostool.eos.kernels.exact32`'s inline functions here). float64 grids call ``log`` and ``exp``,
the numpy path's bits. The kernels take float64 inputs and write float64 outputs; they let go of
the GIL.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numba
import numpy as np

from eostool.eos.kernels.search import frozen

#: Points evaluated at a time: the logs and exps of a block run in loops of their own.
BLOCK = 64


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
    values = frozen(uniform.corners[0].reshape(num_rho, num_u), real)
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
def _interpolant(g, rho, u, start, count, value, scratch, cell):
    """The grid's interpolant at the points start .. start + count into ``value`` (a block), as
    hm80._interpolate_block rounds it. The logs, and the cells and positions, have loops of their
    own, which the compiler vectorises (float32: :mod:`exact32`); a NaN position reads cell 0 (its
    NaN weight decides the result)."""
    real = type(g.log_rho_min)
    v, lo_rho, lo_u, inv_rho, inv_u = (
        g.values,
        g.log_rho_min,
        g.log_u_min,
        g.inv_log_rho_step,
        g.inv_log_u_step,
    )
    step_rho, step_u, swift = g.log_rho_step, g.log_u_step, g.swift_position
    one = real(1.0)
    zero = real(0.0)
    num_u = np.int32(v.shape[1])
    top_rho = real(v.shape[0] - 2)
    top_u = real(num_u - 2)
    log_u, a_of, b_of = scratch[0], scratch[1], scratch[2]
    for k in range(count):
        value[k] = math.log(real(rho[start + k]))  # float32: logf, as SWIFT's C
        log_u[k] = math.log(real(u[start + k]))
    for k in range(count):
        i_rho, a = _cell(value[k], lo_rho, inv_rho, step_rho, swift, top_rho)
        i_u, b = _cell(log_u[k], lo_u, inv_u, step_u, swift, top_u)
        a_of[k] = a
        b_of[k] = b
        i_rho = i_rho if i_rho == i_rho else zero
        i_u = i_u if i_u == i_u else zero
        cell[k] = np.int32(i_rho) * num_u + np.int32(i_u)  # (int32: AVX2 converts floats to it)
    flat = v.reshape(-1)
    for k in range(count):
        i = cell[k]
        a, b = a_of[k], b_of[k]
        one_minus_b = one - b
        lower = flat[i] * one_minus_b + flat[i + 1] * b
        upper = flat[i + num_u] * one_minus_b + flat[i + num_u + 1] * b
        value[k] = lower * (one - a) + upper * a


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _pressure_block(g, rho, u, start, count, value, scratch, cell):
    """exp of the ln P interpolant at a block's points into ``value`` (:func:`_domain` not yet
    applied)."""
    _interpolant(g, rho, u, start, count, value, scratch, cell)
    for k in range(count):
        value[k] = math.exp(value[k])  # float32: expf, as SWIFT's C


@numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")
def _domain(value, r, e):
    """SWIFT's domain rules on a look-up's value: 0 for u <= 0, then NaN where rho is not > 0."""
    if e <= 0:
        value = type(value)(0.0)
    if not r > 0:
        value = type(value)(np.nan)
    return value


@numba.njit(nogil=True, cache=True, error_model="numpy")
def pressure(g, rho, u, out):
    """P(rho, u) (Pa) of every point into ``out`` (float64), from a grid of ln P."""
    real = type(g.log_rho_min)
    value = np.empty(BLOCK, real)
    scratch, cell = np.empty((3, BLOCK), real), np.empty(BLOCK, np.int32)
    for start in range(0, rho.size, BLOCK):
        count = min(BLOCK, rho.size - start)
        _pressure_block(g, rho, u, start, count, value, scratch, cell)
        for k in range(count):
            out[start + k] = _domain(value[k], real(rho[start + k]), real(u[start + k]))


@numba.njit(nogil=True, cache=True, error_model="numpy")
def sound_speed(g, bulk_modulus, P_min, gamma, rho, u, out):
    """c(rho, u) (m/s): sqrt(K / rho) for a non-zero bulk modulus K, else sqrt(gamma P / rho) with
    P from the grid of ln P, sqrt(gamma P_min / rho) where that is not positive (all of the grid's
    float type)."""
    real = type(g.log_rho_min)
    if bulk_modulus != 0:
        for k in range(rho.size):
            out[k] = math.sqrt(bulk_modulus / real(rho[k]))
        return
    floor_factor = gamma * P_min
    value = np.empty(BLOCK, real)
    scratch, cell = np.empty((3, BLOCK), real), np.empty(BLOCK, np.int32)
    for start in range(0, rho.size, BLOCK):
        count = min(BLOCK, rho.size - start)
        _pressure_block(g, rho, u, start, count, value, scratch, cell)
        for k in range(count):
            r = real(rho[start + k])
            c = math.sqrt(_domain(value[k], r, real(u[start + k])) * gamma / r)
            if c <= 0:
                c = math.sqrt(floor_factor / r)
            out[start + k] = c


@numba.njit(nogil=True, cache=True, error_model="numpy")
def temperature(g, rho, u, out):
    """T(rho, u) (K) from a grid of T: eostool's rule, the interpolant floored at 0; 0 for u <= 0,
    NaN where rho is not > 0."""
    real = type(g.log_rho_min)
    zero = real(0.0)
    value = np.empty(BLOCK, real)
    scratch, cell = np.empty((3, BLOCK), real), np.empty(BLOCK, np.int32)
    for start in range(0, rho.size, BLOCK):
        count = min(BLOCK, rho.size - start)
        _interpolant(g, rho, u, start, count, value, scratch, cell)
        for k in range(count):
            v = value[k]
            if v < zero:
                v = zero
            out[start + k] = _domain(v, real(rho[start + k]), real(u[start + k]))


def _flat(values: Any) -> np.ndarray:
    return frozen(np.reshape(values, -1), np.float64)


def kernel_grid(uniform: Any) -> Grid:
    """The kernels' view of ``uniform``, made once and kept with it."""
    found = uniform.__dict__.get("_kernel_grid")
    if found is None or found.values.flags.writeable:  # (an unpickled copy is writable)
        found = grid(uniform)
        object.__setattr__(uniform, "_kernel_grid", found)  # (a frozen dataclass)
    return found


def on_parts(kernel: Any, uniform: Any, *extra: Any) -> tuple[Any, tuple[()]]:
    """``kernel`` on ``uniform`` as :func:`eostool.eos.compiled.evaluate` calls a kernel:
    ``f(rho, u, out)`` on flat float32 or float64 parts, read as they are (no float64 copy)."""
    found = kernel_grid(uniform)
    real = type(found.log_rho_min)
    values = tuple(real(x) for x in extra)

    def run(rho: np.ndarray, u: np.ndarray, out: np.ndarray) -> None:
        kernel(found, *values, frozen(rho), frozen(u), out)

    return run, ()


def evaluate(
    kernel: Any, uniform: Any, rho: Any, u: Any, *extra: Any, out: np.ndarray | None = None
) -> np.ndarray:
    """``kernel`` (``pressure``, ``sound_speed`` with ``extra`` = (K, P_min, gamma), ``temperature``)
    on a :class:`~eostool.eos.hm80.UniformGrid` at broadcast (rho, u): a float64 array, written into
    ``out`` (contiguous float64 of the broadcast size) when given."""
    found = kernel_grid(uniform)
    rho_a, u_a = np.broadcast_arrays(np.asarray(rho, dtype=np.float64), np.asarray(u, dtype=np.float64))
    shape = rho_a.shape
    flat = np.empty(rho_a.size, dtype=np.float64) if out is None else out.reshape(-1)
    real = type(found.log_rho_min)
    kernel(found, *(real(x) for x in extra), _flat(rho_a), _flat(u_a), flat)
    return flat.reshape(shape)
