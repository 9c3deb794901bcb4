"""Hubbard & MacFarlane (1980) tables: SWIFT's uniform (ln rho, ln u) look-up, on numpy arrays.

The algorithm follows SWIFT's ``src/equation_of_state/planetary/hm80.h`` (``eos_hm80.h`` in some
trees; the look-ups are the same in both), which is:

- P(rho, u): P = 0 when u <= 0. Otherwise the cell is ``i = floor((ln rho - ln rho_min) / step)``,
  clamped to ``0 .. num_rho - 2`` (likewise in ln u), and ln P is interpolated bilinearly inside it with
  SWIFT's weights ``(1 - a)((1 - b) p1 + b p2) + a((1 - b) p3 + b p4)``. Outside the grid the clamped
  edge cell extrapolates linearly (the weights leave [0, 1]). The table holds ln of the tabulated P, so
  a non-positive table P becomes ln 0 = -inf or NaN, with IEEE arithmetic deciding the result exactly
  as in SWIFT (built without -ffast-math): P = 0 where a zero corner has a positive weight, NaN
  where it has weight 0 (0 * -inf) and throughout cells that touch a negative value.
- c(rho, u): sqrt(K / rho) with the bulk modulus K of ice (2.0e9 Pa) or rock (3.49e10 Pa), whatever u
  is; for H-He, sqrt(gamma P / rho) with SWIFT's adiabatic index (``hydro_gamma``, 5/3 by default),
  replaced by sqrt(gamma P_min / rho) with P_min = 1e3 Pa when it is not positive (that is, P = 0).
  P below 1e3 Pa but positive is *not* floored: SWIFT only tests c <= 0.
- SWIFT reads only the table's P block and provides neither T nor s for HM80 materials. eostool adds
  T(rho, u) from the file's T block with the same cells, clamping and extrapolation, but interpolating
  T itself rather than ln T (the ice and rock tables hold T = 0 entries, where ln T is -inf), floored at
  0 K; T = 0 for u <= 0. This is eostool's own rule, not SWIFT's.

Precision: ``HM80(table, material)`` computes in float64; with ``precision="float32"`` it computes as
SWIFT does, in float32: the grid ends and table values rounded to float32 as ``fscanf("%f")`` reads
them, SWIFT's ``log_rho_step = (log_rho_max - log_rho_min) / (num_rho - 1)`` and
``inv_log_rho_step = 1 / log_rho_step`` (likewise in u), the inputs rounded to float32, the position
in the cell as SWIFT writes it, ``(ln rho - log_rho_min - i * log_rho_step) * inv_log_rho_step``, and
every log, product and exp in float32 (see :mod:`eostool.eos.bracket`); results are returned as
float64 arrays of the float32 values. The two modes agree to about 1e-6 relative inside the grid;
outside it extrapolation magnifies float32 rounding.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from eostool.eos.base import EoS, Flag, FloatArray, as_float_arrays, vectorised
from eostool.eos.bracket import exp, log, precision_dtype
from eostool.eos.compiled import kernels
from eostool.errors import FormatError, MaterialError
from eostool.model import HM80Table

#: SWIFT's compile-time adiabatic index ``hydro_gamma`` in its default configuration (5/3, as
#: ideal_gas.h set_idg_def says: "set by --with-adiabatic-index, default 5/3").
HYDRO_GAMMA = 5.0 / 3.0

#: Bulk modulus K (Pa) of each HM80 material; 0 means "ideal-gas sound speed" (v2026.04 ``hm80.h``,
#: ``set_HM80_HHe`` / ``set_HM80_ice`` / ``set_HM80_rock``: ``bulk_mod``).
BULK_MODULUS = {"HM80_HHe": 0.0, "HM80_ice": 2.0e9, "HM80_rock": 3.49e10}

#: Pressure (Pa) that sets the H-He sound speed where sqrt(gamma P / rho) is not positive
#: (``hm80.h`` ``set_HM80_*``: ``P_min_for_c_min``; used in ``HM80_soundspeed_from_internal_energy``).
P_MIN_FOR_C_MIN = {"HM80_HHe": 1.0e3, "HM80_ice": 0.0, "HM80_rock": 0.0}


@dataclass(frozen=True, eq=False)
class UniformGrid:
    """A quantity tabulated on a uniform (ln rho, ln u) grid, laid out for fast bilinear look-ups.

    ``corners`` holds the flattened values four times, shifted by 0, 1, num_u and num_u + 1 nodes, so
    that one flat cell index fetches all four corners of a cell (padding with NaN past the end).
    ``dtype`` is the precision of the values and of the arithmetic; in float32 the grid keeps SWIFT's
    steps (``log_rho_step``, ``log_u_step``) for its position formula, in float64 they are None.
    """

    log_rho_min: Any
    log_u_min: Any
    inv_log_rho_step: Any
    inv_log_u_step: Any
    num_rho: int
    num_u: int
    corners: tuple[FloatArray, FloatArray, FloatArray, FloatArray]
    dtype: Any = np.float64
    log_rho_step: Any = None
    log_u_step: Any = None

    @classmethod
    def from_values(
        cls,
        values: ArrayLike,
        log_rho_min: float,
        log_rho_max: float,
        log_u_min: float,
        log_u_max: float,
        dtype: Any = np.float64,
    ) -> UniformGrid:
        """Lay out ``values`` of shape (num_rho, num_u) on the grid with these natural-log ends, in
        float64 or (``dtype=np.float32``) SWIFT's float32."""
        with np.errstate(over="ignore"):
            table = np.asarray(values, dtype=np.float64).astype(dtype, copy=False)
        if table.ndim != 2 or table.shape[0] < 2 or table.shape[1] < 2:
            msg = f"an HM80 table needs at least 2 x 2 nodes, got shape {table.shape}"
            raise FormatError(msg)
        num_rho, num_u = table.shape
        if not (log_rho_max > log_rho_min and log_u_max > log_u_min):
            msg = (
                f"an HM80 grid needs log_rho_max > log_rho_min and log_u_max > log_u_min, got "
                f"{log_rho_min}..{log_rho_max} and {log_u_min}..{log_u_max}"
            )
            raise FormatError(msg)
        flat = np.concatenate([table.ravel(), np.full(num_u + 1, np.nan, dtype=table.dtype)])
        size = num_rho * num_u
        corners = tuple(
            np.ascontiguousarray(flat[shift : shift + size]) for shift in (0, 1, num_u, num_u + 1)
        )
        shape = {"num_rho": int(num_rho), "num_u": int(num_u), "corners": corners}
        if table.dtype == np.float64:
            return cls(
                log_rho_min=float(log_rho_min),
                log_u_min=float(log_u_min),
                inv_log_rho_step=(num_rho - 1) / (float(log_rho_max) - float(log_rho_min)),
                inv_log_u_step=(num_u - 1) / (float(log_u_max) - float(log_u_min)),
                **shape,  # type: ignore[arg-type]
            )
        real = table.dtype.type  # SWIFT's load_table_HM80, in float32
        rho_min, rho_max, u_min, u_max = (real(v) for v in (log_rho_min, log_rho_max, log_u_min, log_u_max))
        rho_step = (rho_max - rho_min) / real(num_rho - 1)
        u_step = (u_max - u_min) / real(num_u - 1)
        return cls(
            log_rho_min=rho_min,
            log_u_min=u_min,
            inv_log_rho_step=real(1) / rho_step,
            inv_log_u_step=real(1) / u_step,
            dtype=table.dtype.type,
            log_rho_step=rho_step,
            log_u_step=u_step,
            **shape,  # type: ignore[arg-type]
        )


def _cell(
    log_value: FloatArray, log_min: Any, inv_step: Any, step: Any, num: int
) -> tuple[FloatArray, FloatArray]:
    """SWIFT's clamped cell index (as floats) and the position within it (0..1 inside the grid).

    ``log_value`` is overwritten. floor(clamp(x)) equals clamp(floor(x)) for the integer bounds.
    With ``step`` (float32) the position is SWIFT's ((x - min) - i * step) * inv_step; without it
    (float64) it is (x - min) * inv_step - i.
    """
    x = log_value
    x -= log_min
    index = x * inv_step
    np.clip(index, 0.0, num - 2.0, out=index)
    np.floor(index, out=index)
    if step is None:
        x *= inv_step
        x -= index
    else:
        x -= index * step
        x *= inv_step
    return index, x


#: Points evaluated per block: small enough that a block's temporaries stay in the CPU cache,
#: which makes numpy's many passes about twice as fast as on whole large arrays.
BLOCK = 32768


def _evaluate(
    kernel: Callable[[FloatArray, FloatArray], FloatArray],
    rho: ArrayLike,
    u: ArrayLike,
    dtype: Any = np.float64,
) -> FloatArray:
    """Broadcast rho and u, run ``kernel`` on flat blocks of them rounded to ``dtype`` (float32: beyond
    its range, inf), give a float64 array of the broadcast shape."""
    arrays, _ = as_float_arrays(rho, u)
    shape = arrays[0].shape
    rho_flat, u_flat = arrays[0].reshape(-1), arrays[1].reshape(-1)
    size = rho_flat.size
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if size <= BLOCK:
            return (
                kernel(rho_flat.astype(dtype, copy=False), u_flat.astype(dtype, copy=False))
                .astype(np.float64, copy=False)
                .reshape(shape)
            )
        out = np.empty(size, dtype=np.float64)
        for start in range(0, size, BLOCK):
            stop = start + BLOCK
            out[start:stop] = kernel(
                rho_flat[start:stop].astype(dtype, copy=False), u_flat[start:stop].astype(dtype, copy=False)
            )
    return out.reshape(shape)


def _interpolate_block(grid: UniformGrid, rho: FloatArray, u: FloatArray) -> FloatArray:
    i_rho, a = _cell(log(rho), grid.log_rho_min, grid.inv_log_rho_step, grid.log_rho_step, grid.num_rho)
    i_u, b = _cell(log(u), grid.log_u_min, grid.inv_log_u_step, grid.log_u_step, grid.num_u)
    i_rho *= grid.num_u
    i_rho += i_u
    # NaN inputs give a garbage index; mode="clip" keeps it in range and the NaN weight wins.
    flat = i_rho.astype(np.intp)
    p1, p2, p3, p4 = (c.take(flat, mode="clip") for c in grid.corners)
    one_minus_b = 1.0 - b
    p1 *= one_minus_b
    p2 *= b
    p1 += p2
    p3 *= one_minus_b
    p4 *= b
    p3 += p4
    p1 *= 1.0 - a
    p3 *= a
    p1 += p3
    return p1


def _compiled(rho: ArrayLike, u: ArrayLike) -> Any:
    """The compiled kernels (:mod:`eostool.eos.kernels.hm80`) when
    :func:`~eostool.eos.compiled.kernels` chooses them for this many points, else None."""
    try:
        size = np.broadcast(rho, u).size
    except ValueError:  # the numpy path says what does not broadcast
        return None
    return kernels("hm80", size)


def _positive(values: FloatArray) -> bool:
    """Whether every value is > 0 (False when any is NaN), in one pass."""
    return bool(values.size == 0 or values.min() > 0.0)


def _apply_domain(values: FloatArray, rho: FloatArray, u: FloatArray) -> None:
    """Set values to 0 where u <= 0 (SWIFT returns before the look-up) and NaN where rho <= 0."""
    if not _positive(u):
        values[u <= 0.0] = 0.0
    if not _positive(rho):
        values[~(rho > 0.0)] = np.nan


def _pressure_block(log_P: UniformGrid, rho: FloatArray, u: FloatArray) -> FloatArray:
    P = _interpolate_block(log_P, rho, u)
    exp(P, out=P)
    _apply_domain(P, rho, u)
    return P


def interpolate(grid: UniformGrid, rho: ArrayLike, u: ArrayLike) -> FloatArray:
    """Bilinear interpolation at (ln rho, ln u) with SWIFT's cell clamping and weights.

    rho (kg/m^3) and u (J/kg) broadcast against each other; u <= 0 is not treated specially here.
    Points outside the grid extrapolate linearly from the edge cell.
    """
    return _evaluate(functools.partial(_interpolate_block, grid), rho, u, grid.dtype)


def hm80_pressure(rho: ArrayLike, u: ArrayLike, log_P: UniformGrid) -> FloatArray:
    """Pressure P (Pa) from rho (kg/m^3) and u (J/kg) on a grid of ln P (SWIFT's HM80 rule).

    P = 0 for u <= 0; rho <= 0 gives NaN. Returns an array of the broadcast shape.
    """
    module = _compiled(rho, u)
    if module is not None:
        return module.evaluate(module.pressure, log_P, rho, u)
    return _numpy_pressure(rho, u, log_P)


def _numpy_pressure(rho: ArrayLike, u: ArrayLike, log_P: UniformGrid) -> FloatArray:
    return _evaluate(functools.partial(_pressure_block, log_P), rho, u, log_P.dtype)


def hm80_sound_speed(
    rho: ArrayLike,
    u: ArrayLike,
    log_P: UniformGrid,
    bulk_modulus: float,
    P_min_for_c_min: float,
    gamma: float = HYDRO_GAMMA,
) -> FloatArray:
    """Sound speed c (m/s): sqrt(K / rho) when the bulk modulus K (Pa) is non-zero, else the
    ideal-gas sqrt(gamma P / rho) with P (Pa) from the table, replaced by sqrt(gamma P_min / rho)
    where it is not positive (SWIFT's ``HM80_soundspeed_from_internal_energy``), in the grid's
    precision."""
    module = _compiled(rho, u)
    if module is not None:
        return module.evaluate(module.sound_speed, log_P, rho, u, bulk_modulus, P_min_for_c_min, gamma)
    return _numpy_sound_speed(rho, u, log_P, bulk_modulus, P_min_for_c_min, gamma)


def _numpy_sound_speed(
    rho: ArrayLike,
    u: ArrayLike,
    log_P: UniformGrid,
    bulk_modulus: float,
    P_min_for_c_min: float,
    gamma: float,
) -> FloatArray:
    real = log_P.dtype
    K, P_min, gamma_real = real(bulk_modulus), real(P_min_for_c_min), real(gamma)

    def block(rho: FloatArray, u: FloatArray) -> FloatArray:
        if K != 0.0:
            return np.sqrt(K / rho)
        c = _pressure_block(log_P, rho, u)
        c *= gamma_real
        c /= rho
        np.sqrt(c, out=c)
        floor = c <= 0.0
        if floor.any():
            c[floor] = np.sqrt(gamma_real * P_min / rho[floor])
        return c

    return _evaluate(block, rho, u, real)


def hm80_temperature(rho: ArrayLike, u: ArrayLike, T: UniformGrid) -> FloatArray:
    """Temperature T (K) from rho (kg/m^3) and u (J/kg) on a grid of T: eostool's rule (SWIFT has
    none): bilinear in T on SWIFT's cells, edge-cell extrapolation, floored at 0; T = 0 for u <= 0."""
    module = _compiled(rho, u)
    if module is not None:
        return module.evaluate(module.temperature, T, rho, u)
    return _numpy_temperature(rho, u, T)


def _numpy_temperature(rho: ArrayLike, u: ArrayLike, T: UniformGrid) -> FloatArray:
    def block(rho: FloatArray, u: FloatArray) -> FloatArray:
        values = _interpolate_block(T, rho, u)
        np.maximum(values, 0.0, out=values)
        _apply_domain(values, rho, u)
        return values

    return _evaluate(block, rho, u, T.dtype)


def hm80_flags(
    rho: ArrayLike,
    u: ArrayLike,
    table: HM80Table,
    *,
    c_floor: ArrayLike | None = None,
    dtype: Any = np.float64,
) -> NDArray[np.int64]:
    """:class:`Flag` values for P(rho, u): rho or u outside the grid (extrapolated), and FLOOR where
    u <= 0 (P = 0) or where ``c_floor`` (a boolean array) says the H-He sound-speed floor fired.

    u flags are set only where u > 0, since u <= 0 never reaches the table. ``dtype`` is the
    precision of the look-ups (float32: inputs, logs and grid ends rounded as SWIFT's are).
    """
    (rho, u), _ = as_float_arrays(rho, u)
    flags = np.zeros(rho.shape, dtype=np.int64)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        rho, u = rho.astype(dtype, copy=False), u.astype(dtype, copy=False)
        log_rho = log(rho)
        log_u = log(u)
    real = np.dtype(dtype).type
    ends = [real(v) for v in (table.log_rho_min, table.log_rho_max, table.log_u_min, table.log_u_max)]
    positive_u = u > 0.0
    flags[log_rho < ends[0]] |= Flag.RHO_BELOW
    flags[log_rho > ends[1]] |= Flag.RHO_ABOVE
    flags[positive_u & (log_u < ends[2])] |= Flag.Y_BELOW
    flags[positive_u & (log_u > ends[3])] |= Flag.Y_ABOVE
    flags[u <= 0.0] |= Flag.FLOOR
    if c_floor is not None:
        flags[np.broadcast_to(np.asarray(c_floor, dtype=bool), rho.shape)] |= Flag.FLOOR
    return flags


class HM80(EoS):
    """An HM80 material (``HM80_HHe``, ``HM80_ice`` or ``HM80_rock``) evaluated on its table.

    The material chooses the sound-speed rule (bulk modulus or ideal gas); ``gamma`` is SWIFT's
    ``hydro_gamma`` used by the H-He sound speed (5/3 unless SWIFT was configured otherwise).
    P and c follow SWIFT exactly; T is eostool's addition (see the module docstring); s and the
    (rho, T) look-ups are not provided, as in SWIFT. ``precision`` is ``"float64"`` (the default) or
    ``"float32"``, which computes as SWIFT does (see the module docstring); outputs are float64
    either way. An unknown precision raises :class:`~eostool.errors.InputError`.
    """

    quantities_rho_u = ("P", "c", "T")
    quantities_rho_T = ()

    def __init__(
        self, table: HM80Table, material: str, gamma: float = HYDRO_GAMMA, *, precision: str = "float64"
    ):
        if material not in BULK_MODULUS:
            msg = f"unknown HM80 material {material!r}; expected one of {', '.join(BULK_MODULUS)}"
            raise MaterialError(msg)
        self.dtype = precision_dtype(precision)
        self.precision = precision
        self.table = table
        self.material = material
        self.gamma = float(gamma)
        self.bulk_modulus = BULK_MODULUS[material]
        self.P_min_for_c_min = P_MIN_FOR_C_MIN[material]
        ends = (table.log_rho_min, table.log_rho_max, table.log_u_min, table.log_u_max)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            log_P = log(np.asarray(table.P, dtype=np.float64).astype(self.dtype, copy=False))
        self._log_P = UniformGrid.from_values(log_P, *ends, dtype=self.dtype)
        self._T = UniformGrid.from_values(table.T, *ends, dtype=self.dtype)

    def state_bounds(self) -> dict[str, tuple[float, float]]:
        """The grid's rho (kg/m^3) and u (J/kg) ranges: where :mod:`eostool.eos.inverse` searches."""
        t = self.table
        return {
            "rho": (float(np.exp(t.log_rho_min)), float(np.exp(t.log_rho_max))),
            "u": (float(np.exp(t.log_u_min)), float(np.exp(t.log_u_max))),
        }

    def __repr__(self) -> str:
        if self.precision == "float64":
            return f"HM80({self.material!r}, {self.table!r})"
        return f"HM80({self.material!r}, {self.table!r}, precision={self.precision!r})"

    def _kernel(self, module: Any, name: str) -> Any:
        """The compiled kernel ``name`` on this material's grid, as
        :func:`eostool.eos.compiled.evaluate` calls it (float32 inputs read without a copy)."""
        if name == "sound_speed":
            extra = (self.bulk_modulus, self.P_min_for_c_min, self.gamma)
            return module.on_parts(module.sound_speed, self._log_P, *extra)
        return module.on_parts(getattr(module, name), self._T if name == "temperature" else self._log_P)

    @vectorised(kernel=("hm80", lambda self, m: self._kernel(m, "pressure")))
    def pressure(self, rho: FloatArray, u: FloatArray) -> FloatArray:
        """Pressure P (Pa) from rho (kg/m^3) and u (J/kg), as SWIFT's HM80 look-up."""
        return _numpy_pressure(rho, u, self._log_P)  # (the decorator has offered the kernels)

    @vectorised(kernel=("hm80", lambda self, m: self._kernel(m, "sound_speed")))
    def sound_speed(self, rho: FloatArray, u: FloatArray) -> FloatArray:
        """Sound speed c (m/s) from rho (kg/m^3) and u (J/kg), as SWIFT's HM80 rule."""
        return _numpy_sound_speed(rho, u, self._log_P, self.bulk_modulus, self.P_min_for_c_min, self.gamma)

    @vectorised(kernel=("hm80", lambda self, m: self._kernel(m, "temperature")))
    def temperature(self, rho: FloatArray, u: FloatArray) -> FloatArray:
        """Temperature T (K) from rho (kg/m^3) and u (J/kg) from the table's T block (eostool's
        rule: bilinear in T on SWIFT's cells, floored at 0 K; SWIFT provides no HM80 T)."""
        return _numpy_temperature(rho, u, self._T)

    def flags(self, rho: ArrayLike, u: ArrayLike) -> Any:
        """Bitwise :class:`Flag` values: RHO_BELOW/RHO_ABOVE and Y_BELOW/Y_ABOVE where ln rho or ln u
        lies outside the grid (edge-cell extrapolation), FLOOR where u <= 0 (P = 0) or, for H-He,
        where the sound-speed floor at P_min = 1e3 Pa fired."""
        c_floor = None
        if self.bulk_modulus == 0.0:
            c_floor = hm80_pressure(rho, u, self._log_P) == 0.0
        flags = hm80_flags(rho, u, self.table, c_floor=c_floor, dtype=self.dtype)
        return int(flags) if np.ndim(rho) == 0 and np.ndim(u) == 0 else flags
