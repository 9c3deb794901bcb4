"""The ideal gas of SWIFT's planetary EoS (material 0, ``idg_def``).

Source: SWIFT v2026.04 ``src/equation_of_state/planetary/ideal_gas.h`` (``set_idg_def``: gamma =
``hydro_gamma``; the ``idg_*`` functions, one per look-up; ``idg_density_from_pressure_and_internal_
energy`` is rho = P / ((gamma - 1) u), with rho_ref and rho_sph unused). gamma is the adiabatic
index (SWIFT's ``hydro_gamma``, 5/3 unless configured otherwise). SI units: rho in kg/m^3, u in
J/kg, P in Pa, c in m/s.

SWIFT's "entropy" here is the entropic function A = P / rho^gamma (units Pa m^(3 gamma) kg^-gamma),
not a specific entropy in J/K/kg; the functions below keep SWIFT's meaning and say so. SWIFT's
ideal gas has no temperature (T(rho, u) and rho(P, T) are "not yet implemented" there), so neither
does this one.

``IdealGas(precision="float32")`` computes P, c and A as SWIFT does, in float32 with gamma the
float32 ``hydro_gamma`` (``1.66666666666666667f``, ``adiabatic_index.h``) and C's order of
operations (``(gamma - 1.f) * u * density``, ``sqrtf(u * gamma * (gamma - 1.f))``,
``(gamma - 1.f) * u * powf(density, 1.f - gamma)``); ``powf`` is the C library's, as SWIFT's
(numpy's float32 power and the compiled kernel both call it). The default float64 results,
rounded to float32, differ from SWIFT's in the last bit at half the points or more:
gamma - 1 = 2/3 is rounded once in float32 and every product again.
With the ``fast`` extra large arrays use compiled kernels (:mod:`eostool.eos.kernels.ideal_gas`),
the same numbers.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from eostool.eos.base import EoS, FloatArray, on_arrays, vectorised
from eostool.errors import MaterialError

__all__ = [
    "IdealGas",
    "ideal_gas_density_from_pressure_internal_energy",
    "ideal_gas_entropy",
    "ideal_gas_entropy_from_pressure",
    "ideal_gas_internal_energy_from_entropy",
    "ideal_gas_internal_energy_from_pressure",
    "ideal_gas_pressure",
    "ideal_gas_pressure_from_entropy",
    "ideal_gas_sound_speed",
    "ideal_gas_sound_speed_from_entropy",
    "ideal_gas_sound_speed_from_pressure",
]

DEFAULT_GAMMA = 5.0 / 3.0  # ideal_gas.h set_idg_def: hydro_gamma, 5/3 unless configured


def ideal_gas_pressure(rho: ArrayLike, u: ArrayLike, gamma: float = DEFAULT_GAMMA) -> Any:
    """P = (gamma - 1) u rho (Pa) from rho (kg/m^3) and u (J/kg)."""
    return on_arrays(lambda r, v, g: (g - 1.0) * v * r, (rho, u), float(gamma))


def ideal_gas_sound_speed(rho: ArrayLike, u: ArrayLike, gamma: float = DEFAULT_GAMMA) -> Any:
    """c = sqrt(gamma (gamma - 1) u) (m/s) from u (J/kg); independent of rho (kg/m^3)."""
    return on_arrays(lambda r, v, g: np.sqrt(v * g * (g - 1.0)), (rho, u), float(gamma))


def ideal_gas_entropy(rho: ArrayLike, u: ArrayLike, gamma: float = DEFAULT_GAMMA) -> Any:
    """SWIFT's entropic function A = (gamma - 1) u rho^(1 - gamma) from rho (kg/m^3), u (J/kg)."""
    return on_arrays(lambda r, v, g: (g - 1.0) * v * r ** (1.0 - g), (rho, u), float(gamma))


def ideal_gas_internal_energy_from_entropy(rho: ArrayLike, A: ArrayLike, gamma: float = DEFAULT_GAMMA) -> Any:
    """u = A rho^(gamma - 1) / (gamma - 1) (J/kg) from rho (kg/m^3) and SWIFT's entropic A."""
    return on_arrays(lambda r, a, g: a * r ** (g - 1.0) / (g - 1.0), (rho, A), float(gamma))


def ideal_gas_pressure_from_entropy(rho: ArrayLike, A: ArrayLike, gamma: float = DEFAULT_GAMMA) -> Any:
    """P = A rho^gamma (Pa) from rho (kg/m^3) and SWIFT's entropic function A."""
    return on_arrays(lambda r, a, g: a * r**g, (rho, A), float(gamma))


def ideal_gas_entropy_from_pressure(rho: ArrayLike, P: ArrayLike, gamma: float = DEFAULT_GAMMA) -> Any:
    """SWIFT's entropic function A = P rho^-gamma from rho (kg/m^3) and P (Pa)."""
    return on_arrays(lambda r, p, g: p * r ** (-g), (rho, P), float(gamma))


def ideal_gas_sound_speed_from_entropy(rho: ArrayLike, A: ArrayLike, gamma: float = DEFAULT_GAMMA) -> Any:
    """c = sqrt(gamma rho^(gamma - 1) A) (m/s) from rho (kg/m^3) and SWIFT's entropic A."""
    return on_arrays(lambda r, a, g: np.sqrt(g * r ** (g - 1.0) * a), (rho, A), float(gamma))


def ideal_gas_internal_energy_from_pressure(
    rho: ArrayLike, P: ArrayLike, gamma: float = DEFAULT_GAMMA
) -> Any:
    """u = P / ((gamma - 1) rho) (J/kg) from rho (kg/m^3) and P (Pa)."""
    return on_arrays(lambda r, p, g: p / (g - 1.0) / r, (rho, P), float(gamma))


def ideal_gas_sound_speed_from_pressure(rho: ArrayLike, P: ArrayLike, gamma: float = DEFAULT_GAMMA) -> Any:
    """c = sqrt(gamma P / rho) (m/s) from rho (kg/m^3) and P (Pa)."""
    return on_arrays(lambda r, p, g: np.sqrt(g * p / r), (rho, P), float(gamma))


def ideal_gas_density_from_pressure_internal_energy(
    P: ArrayLike, u: ArrayLike, gamma: float = DEFAULT_GAMMA
) -> Any:
    """rho = P / ((gamma - 1) u) (kg/m^3) from P (Pa) and u (J/kg)."""
    return on_arrays(lambda p, v, g: p / (g - 1.0) / v, (P, u), float(gamma))


class IdealGas(EoS):
    """SWIFT's ideal gas with adiabatic index ``gamma`` (> 1; default 5/3).

    ``entropy`` and ``internal_energy_from_entropy`` use SWIFT's entropic function A = P/rho^gamma
    (not J/K/kg), so "s" is not among the default quantities. Temperatures are unsupported, as in
    SWIFT, unless a constant specific heat capacity ``c_v`` (J/K/kg) is given: then T = u / c_v and
    the (rho, T) look-ups work too (an eostool extension, used to tabulate an ideal gas on (rho, T)).

    >>> IdealGas(gamma=1.5).pressure(2.0, 5.0)
    5.0
    """

    quantities_rho_u = ("P", "c")
    quantities_rho_T = ()

    def __init__(self, gamma: float = DEFAULT_GAMMA, c_v: float | None = None, precision: str = "float64"):
        from eostool.eos.bracket import precision_dtype

        precision_dtype(precision)  # an unknown precision raises InputError
        #: "float64" (the default) or "float32": P, c, A and T(rho, u) in SWIFT's float32 arithmetic
        self.precision = precision
        gamma = float(gamma)
        if not gamma > 1.0 or not np.isfinite(gamma):
            msg = f"the ideal gas needs an adiabatic index gamma > 1, got {gamma}"
            raise MaterialError(msg)
        self.gamma = gamma
        self.c_v = None if c_v is None else float(c_v)
        if self.c_v is not None:
            if not (np.isfinite(self.c_v) and self.c_v > 0):
                msg = f"the ideal gas needs a heat capacity c_v > 0 J/K/kg, got {c_v}"
                raise MaterialError(msg)
            self.quantities_rho_u = ("P", "c", "T")
            self.quantities_rho_T = ("P", "u")

    def _density_search(
        self, P: FloatArray, u: FloatArray, rho_ref: FloatArray, rho_sph: FloatArray
    ) -> tuple[FloatArray, Any]:
        """rho = P / ((gamma - 1) u), SWIFT's idg_density_from_pressure_and_internal_energy: no
        search and no edge rule (rho_ref and rho_sph are unused), so no flags."""
        with np.errstate(divide="ignore", invalid="ignore"):
            rho = P / (self.gamma - 1.0) / u
        return rho, np.zeros(P.shape, dtype=np.int64)

    def _need_c_v(self, what: str) -> float:
        if self.c_v is None:
            msg = (
                f"the ideal gas has no temperature in SWIFT, so no {what}; give a heat capacity "
                "c_v (J/K/kg) to use one"
            )
            raise self._unsupported_with(msg)
        return self.c_v

    @staticmethod
    def _unsupported_with(message: str) -> Exception:
        from eostool.errors import UnsupportedError

        return UnsupportedError(message)

    def __repr__(self) -> str:
        extra = "" if self.c_v is None else f", c_v={self.c_v!r}"
        extra += "" if self.precision == "float64" else f", precision={self.precision!r}"
        return f"IdealGas(gamma={self.gamma!r}{extra})"

    def _kernel(self, module: Any, name: str, parameter: float) -> Any:
        """The compiled kernel ``name`` (``name32`` in float32) and its parameter."""
        return getattr(module, name + ("32" if self.precision == "float32" else "")), (parameter,)

    # P and T are one or two multiplies per 24 bytes: threads would only add copies to the numpy path
    @vectorised(kernel=("ideal_gas", lambda self, m: self._kernel(m, "pressure", self.gamma)), split=False)
    def pressure(self, rho: FloatArray, u: FloatArray) -> FloatArray:
        """P = (gamma - 1) u rho (Pa) from rho (kg/m^3) and u (J/kg)."""
        if self.precision == "float32":
            g = np.float32(self.gamma)
            return ((g - np.float32(1)) * u.astype(np.float32) * rho.astype(np.float32)).astype(np.float64)
        return ideal_gas_pressure(rho, u, self.gamma)

    @vectorised(kernel=("ideal_gas", lambda self, m: self._kernel(m, "sound_speed", self.gamma)))
    def sound_speed(self, rho: FloatArray, u: FloatArray) -> FloatArray:
        """c = sqrt(gamma (gamma - 1) u) (m/s) from u (J/kg)."""
        if self.precision == "float32":
            g = np.float32(self.gamma)
            return np.sqrt(u.astype(np.float32) * g * (g - np.float32(1))).astype(np.float64)
        return ideal_gas_sound_speed(rho, u, self.gamma)

    @vectorised(kernel=("ideal_gas", lambda self, m: self._kernel(m, "entropy", self.gamma)))
    def entropy(self, rho: FloatArray, u: FloatArray) -> FloatArray:
        """SWIFT's entropic function A = (gamma - 1) u rho^(1 - gamma) (not J/K/kg)."""
        if self.precision == "float32":
            g = np.float32(self.gamma)
            f4 = np.float32
            power = np.power(rho.astype(f4), f4(1) - g)  # numpy's float32 power calls the C library's powf
            return ((g - f4(1)) * u.astype(f4) * power).astype(np.float64)
        return ideal_gas_entropy(rho, u, self.gamma)

    @vectorised
    def internal_energy_from_entropy(self, rho: FloatArray, s: FloatArray) -> FloatArray:
        """u (J/kg) from rho (kg/m^3) and SWIFT's entropic function A (passed as ``s``)."""
        return ideal_gas_internal_energy_from_entropy(rho, s, self.gamma)

    @vectorised
    def pressure_from_entropy(self, rho: FloatArray, s: FloatArray) -> FloatArray:
        """P = A rho^gamma (Pa) from rho (kg/m^3) and SWIFT's entropic function A."""
        return ideal_gas_pressure_from_entropy(rho, s, self.gamma)

    @vectorised
    def internal_energy_from_pressure(self, rho: FloatArray, P: FloatArray) -> FloatArray:
        """u = P / ((gamma - 1) rho) (J/kg) from rho (kg/m^3) and P (Pa)."""
        return ideal_gas_internal_energy_from_pressure(rho, P, self.gamma)

    @vectorised
    def sound_speed_from_pressure(self, rho: FloatArray, P: FloatArray) -> FloatArray:
        """c = sqrt(gamma P / rho) (m/s) from rho (kg/m^3) and P (Pa)."""
        return ideal_gas_sound_speed_from_pressure(rho, P, self.gamma)

    @vectorised(
        kernel=("ideal_gas", lambda self, m: self._kernel(m, "temperature", self._need_c_v("T"))), split=False
    )
    def temperature(self, rho: FloatArray, u: FloatArray) -> FloatArray:
        """T = u / c_v (K) from u (J/kg); needs ``c_v``."""
        if self.precision == "float32":
            return (u.astype(np.float32) / np.float32(self._need_c_v("T(rho, u)"))).astype(np.float64)
        return u / self._need_c_v("T(rho, u)")

    @vectorised
    def internal_energy_from_temperature(self, rho: FloatArray, T: FloatArray) -> FloatArray:
        """u = c_v T (J/kg) from T (K); needs ``c_v``."""
        return self._need_c_v("u(rho, T)") * T + 0.0 * rho

    @vectorised
    def pressure_from_temperature(self, rho: FloatArray, T: FloatArray) -> FloatArray:
        """P = (gamma - 1) rho c_v T (Pa) from rho (kg/m^3) and T (K); needs ``c_v``."""
        return (self.gamma - 1.0) * rho * self._need_c_v("P(rho, T)") * T

    @vectorised
    def density_from_pressure_temperature(self, P: FloatArray, T: FloatArray) -> FloatArray:
        """rho = P / ((gamma - 1) c_v T) (kg/m^3) from P (Pa) and T (K); needs ``c_v``."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return P / ((self.gamma - 1.0) * self._need_c_v("rho(P, T)") * T)
