"""The interface every equation of state shares, and the array plumbing they all use.

All methods take array-likes in SI units (rho in kg/m^3, u in J/kg, T in K, s in J/K/kg, P in Pa),
broadcast them against each other with numpy's rules, compute in float64, and return a float64 array
of the broadcast shape, or a Python float when every input was a scalar.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from eostool.errors import InputError, UnsupportedError
from eostool.model import FloatArray


class Flag(enum.IntFlag):
    """Why a point's value is what it is; SWIFT applies these rules silently, eostool reports them.

    Flags combine bitwise; ``flags(...)`` methods return an int array of them (0 where none apply).
    """

    NONE = 0
    RHO_BELOW = 1  #: rho below the table's density range: extrapolated from the edge cells
    RHO_ABOVE = 2  #: rho above the table's density range: extrapolated from the edge cells
    Y_BELOW = 4  #: u (or T, or s) below the table's range at that density: extrapolated or clamped
    Y_ABOVE = 8  #: u (or T, or s) above the table's range at that density: extrapolated
    LOWEST_T_FALLBACK = 16  #: the lowest-T values were used (u below the row minimum, or P falls with T)
    FLOOR = 32  #: a floor or cut-off fixed the value (Tillotson P_min or c floor, HM80 P = 0 for u <= 0)
    NO_ROOT = 64  #: no state in the model's range meets the condition asked (a Hugoniot or isentrope
    #: point; a rho(P, u) search that returns rho_sph, as SWIFT does silently)
    INPUT_EDGE = 128  #: rho(P, u): no search, P <= P_min (Tillotson; P <= 0 tables) or u = 0 (u <= 0 tables)
    BEYOND_TABLE = 256  #: rho(P, u): SWIFT's search would read a density row outside the table; eostool stops
    # table nodes not to trust (eostool.eos.trust): a corner of the point's cell with non-zero weight is
    HELD = 512  #: held or copied: P and u equal to a neighbour node where physics says they must change
    P_FALLS_WITH_T = 1024  #: on a step where P falls with T at fixed rho in a single-phase region
    TENSION = 2048  #: at P < 0 in the file (SWIFT uses P_tiny there); FLOOR: at a floor or placeholder
    BELOW_COLD_CURVE = 4096  #: u below that of a colder node of its density (SWIFT's u fix rewrites these)
    #: an inverse solve (:mod:`eostool.eos.inverse`) saw several roots; it returned the one its rule picks
    MULTIPLE_ROOTS = 8192
    PATH_END = 16384  #: an isentrope stops here, short of its P_min: no state beyond it in the model's range
    #: a corner of the point's cell is on a step between a coexistence plateau and a single phase: the
    #: look-up interpolates across the dome's edge (c and derivatives mix two phases)
    PHASE_EDGE = 32768

    @classmethod
    def describe(cls, value: int, y: str = "u") -> str:
        """Names of the flags set in ``value``, joined by ``|`` (``""`` when none are set).

        ``y`` names the second input in the Y flags: ``u_below`` for (rho, u) look-ups, ``T_above``
        for (rho, T) ones.
        """
        names = []
        for flag in cls:
            if flag and int(value) & flag:
                name = flag.name.lower()
                names.append(f"{y}{name[1:]}" if name.startswith("y_") else name)
        return "|".join(names)


def as_float_arrays(*values: ArrayLike) -> tuple[list[FloatArray], bool]:
    """Broadcast inputs to float64 arrays of one shape; also say whether all inputs were scalars."""
    try:
        arrays = [np.asarray(v, dtype=np.float64) for v in values]
    except (TypeError, ValueError) as err:
        msg = f"inputs must be numbers or arrays of numbers ({err})"
        raise InputError(msg) from None
    scalar = all(a.ndim == 0 for a in arrays)
    try:
        return list(np.broadcast_arrays(*arrays)), scalar
    except ValueError:
        shapes = " and ".join(str(a.shape) for a in arrays)
        msg = f"input shapes {shapes} do not broadcast together"
        raise InputError(msg) from None


def on_arrays(func: Callable[..., Any], values: tuple[ArrayLike, ...], *extra: Any) -> Any:
    """``func(*arrays, *extra)`` on ``values`` as broadcast float64 arrays: arrays in, arrays out, and a
    Python float (or int, for flags) when every value is a scalar."""
    arrays, scalar = as_float_arrays(*values)
    result = func(*arrays, *extra)
    if scalar:
        return result.item() if isinstance(result, np.ndarray | np.generic) else result
    return result


def vectorised(
    func: Callable[..., Any] | None = None,
    *,
    kernel: tuple[str, Callable[..., Any]] | None = None,
    split: bool = True,
) -> Any:
    """Decorate a method ``f(self, a, b, ...)`` that works on broadcast float64 arrays.

    Inputs are converted and broadcast before the call; a float is returned for all-scalar inputs.
    ``kernel=(family, choose)``: large arrays go to a compiled kernel of ``family`` when
    ``choose(self, module)`` gives one (:func:`eostool.eos.compiled.evaluate`), else to ``f``.
    Every such method also takes ``out=``: a C-contiguous float64 or float32 array of the broadcast
    shape that the results are written into (and returned), as SWIFT's C writes into its particles'
    arrays (float32 rounds the float64 results). The compiled kernels write into it directly, so a
    repeated look-up allocates nothing; the numpy path copies its result in. ``split=False`` keeps
    the numpy path in the calling thread: for an expression bound by memory bandwidth (a product),
    whose threads only add copies.
    """
    if func is None:
        return lambda f: vectorised(f, kernel=kernel, split=split)

    def wrapper(self: Any, *args: ArrayLike, **kwargs: Any) -> Any:
        if any(hasattr(a, "__dask_graph__") for a in args):  # dask arrays: the same, block by block
            from eostool.eos.lazy import map_blocks

            return map_blocks(func.__name__, self, *args, **kwargs)
        out = kwargs.pop("out", None)
        if out is not None:
            _check_out(out, args)
        if kernel is not None and not kwargs:
            from eostool.eos.compiled import evaluate

            result = evaluate(kernel[0], args, lambda module: kernel[1](self, module), out=out)
            if result is not NotImplemented:
                return result
        from eostool.eos.parallel import split_map

        if split:
            result = on_arrays(
                lambda *arrays: split_map(lambda *a: func(self, *a, **kwargs), list(arrays)), args
            )
        else:
            result = on_arrays(lambda *arrays: func(self, *arrays, **kwargs), args)
        if out is None:
            return result
        if not isinstance(result, np.ndarray | float):
            msg = f"out= is for look-ups with one float result; {func.__name__} gives {type(result).__name__}"
            raise InputError(msg)
        np.copyto(out, result, casting="same_kind")
        return out

    wrapper.__name__ = func.__name__
    wrapper.__qualname__ = func.__qualname__
    wrapper.__doc__ = func.__doc__
    return wrapper


def _check_out(out: Any, args: tuple[ArrayLike, ...]) -> None:
    """Refuse an ``out=`` the results cannot be written into as they are."""
    try:
        shape = np.broadcast_shapes(*(np.shape(a) for a in args))
    except ValueError:
        return  # the evaluation says which shapes do not broadcast
    if (
        not isinstance(out, np.ndarray)
        or out.dtype not in (np.dtype(np.float64), np.dtype(np.float32))
        or out.shape != shape
        or not out.flags.c_contiguous
        or not out.flags.writeable
    ):
        got = f"{out.dtype} {out.shape}" if isinstance(out, np.ndarray) else type(out).__name__
        msg = f"out= must be a writable C-contiguous float64 or float32 array of shape {shape}, got {got}"
        raise InputError(msg)


class EoS:
    """An equation of state: the functions SWIFT's planetary EoS provides, on numpy arrays.

    Subclasses implement what their model supports; the rest raise :class:`UnsupportedError`.
    ``info`` is the registry entry when the EoS stands for a SWIFT material, else None; ``path`` the
    file its table or parameters came from, when it was built from one.
    ``quantities_rho_u`` and ``quantities_rho_T`` list what ``evaluate`` can return for each input pair.
    """

    info: Any = None
    path: Any = None
    quantities_rho_u: tuple[str, ...] = ("P", "c", "T")
    quantities_rho_T: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        return self.info.name if self.info is not None else type(self).__name__

    def _unsupported(self, what: str) -> UnsupportedError:
        return UnsupportedError(f"{self.name} does not provide {what}")

    # --- (rho, u) look-ups -------------------------------------------------------------------
    def pressure(self, rho: ArrayLike, u: ArrayLike) -> Any:
        """Pressure P (Pa) from density rho (kg/m^3) and specific internal energy u (J/kg)."""
        raise self._unsupported("P(rho, u)")

    def sound_speed(self, rho: ArrayLike, u: ArrayLike) -> Any:
        """Sound speed c (m/s) from rho (kg/m^3) and u (J/kg)."""
        raise self._unsupported("c(rho, u)")

    def temperature(self, rho: ArrayLike, u: ArrayLike) -> Any:
        """Temperature T (K) from rho (kg/m^3) and u (J/kg)."""
        raise self._unsupported("T(rho, u)")

    def entropy(self, rho: ArrayLike, u: ArrayLike) -> Any:
        """Specific entropy s (J/K/kg) from rho (kg/m^3) and u (J/kg)."""
        raise self._unsupported("s(rho, u)")

    def internal_energy_from_entropy(self, rho: ArrayLike, s: ArrayLike) -> Any:
        """Specific internal energy u (J/kg) from rho (kg/m^3) and specific entropy s (J/K/kg)."""
        raise self._unsupported("u(rho, s)")

    def flags(self, rho: ArrayLike, u: ArrayLike) -> Any:
        """Bitwise :class:`Flag` values (int array) saying which rules fixed P(rho, u) at each point."""
        arrays, _ = as_float_arrays(rho, u)
        return np.zeros(arrays[0].shape, dtype=np.int64)

    # --- (rho, T) look-ups -------------------------------------------------------------------
    def pressure_from_temperature(self, rho: ArrayLike, T: ArrayLike) -> Any:
        """Pressure P (Pa) from rho (kg/m^3) and temperature T (K)."""
        raise self._unsupported("P(rho, T)")

    def internal_energy_from_temperature(self, rho: ArrayLike, T: ArrayLike) -> Any:
        """Specific internal energy u (J/kg) from rho (kg/m^3) and T (K)."""
        raise self._unsupported("u(rho, T)")

    def entropy_from_temperature(self, rho: ArrayLike, T: ArrayLike) -> Any:
        """Specific entropy s (J/K/kg) from rho (kg/m^3) and T (K)."""
        raise self._unsupported("s(rho, T)")

    def density_from_pressure_temperature(self, P: ArrayLike, T: ArrayLike) -> Any:
        """Density rho (kg/m^3) from pressure P (Pa) and temperature T (K)."""
        raise self._unsupported("rho(P, T)")

    def flags_rho_T(self, rho: ArrayLike, T: ArrayLike) -> Any:
        """Bitwise :class:`Flag` values (int array) for the (rho, T) look-ups at each point."""
        arrays, _ = as_float_arrays(rho, T)
        return np.zeros(arrays[0].shape, dtype=np.int64)

    # --- rho(P, u): SWIFT's gas_density_from_pressure_and_internal_energy ---------------------------
    def density_from_pressure_internal_energy(
        self, P: ArrayLike, u: ArrayLike, rho_ref: ArrayLike, rho_sph: ArrayLike = np.nan
    ) -> Any:
        """Density rho (kg/m^3) where P(rho, u) = P (Pa) at u (J/kg), searched from rho_ref (kg/m^3)
        as SWIFT searches; rho_sph (kg/m^3) where SWIFT returns it (no search, or no root; NaN by
        default, so that those points show). Which rule decided each point:
        :meth:`density_flags_from_pressure_internal_energy`."""
        return self._density_call(P, u, rho_ref, rho_sph, 0)

    def density_flags_from_pressure_internal_energy(
        self, P: ArrayLike, u: ArrayLike, rho_ref: ArrayLike
    ) -> Any:
        """Bitwise :class:`Flag` values of :meth:`density_from_pressure_internal_energy`:
        INPUT_EDGE (no search), NO_ROOT (rho_sph returned), BEYOND_TABLE (search cut at the table)."""
        return self._density_call(P, u, rho_ref, np.nan, 1)

    def _density_call(
        self, P: ArrayLike, u: ArrayLike, rho_ref: ArrayLike, rho_sph: ArrayLike, which: int
    ) -> Any:
        arrays, scalar = as_float_arrays(P, u, rho_ref, rho_sph)
        shape = arrays[0].shape
        flat = [np.ascontiguousarray(a).reshape(-1) for a in arrays]
        result = self._density_search(*flat)[which].reshape(shape)
        return result.item() if scalar else result

    def _density_search(
        self, P: FloatArray, u: FloatArray, rho_ref: FloatArray, rho_sph: FloatArray
    ) -> tuple[FloatArray, Any]:
        """(rho, flags) for 1-D inputs of one size; each model that SWIFT searches implements it."""
        raise self._unsupported("rho(P, u) (SWIFT's gas_density_from_pressure_and_internal_energy)")

    # --- phase structure ----------------------------------------------------------------------
    def phase_structure(self) -> Any:
        """The liquid-vapour dome and critical point of the model's table
        (:class:`eostool.eos.phase.PhaseStructure`); models without a tabulated dome raise."""
        msg = f"{self.name} has no liquid-vapour dome to read: only SESAME-style/ANEOS tables hold one"
        raise UnsupportedError(msg)

    # --- many quantities at once ---------------------------------------------------------------
    def evaluate(
        self,
        rho: ArrayLike | None = None,
        u: ArrayLike | None = None,
        *,
        T: ArrayLike | None = None,
        P: ArrayLike | None = None,
        s: ArrayLike | None = None,
        quantities: tuple[str, ...] | None = None,
    ) -> dict[str, Any]:
        """Several quantities at once, keyed by symbol, from any two of rho, u, T, P, s (SI).

        From (rho, u) the default symbols are ``P``, ``c``, ``T``, ``s``; from (rho, T) ``P``, ``u``,
        ``s``, as before. Any other pair ((rho, P), (rho, s), (P, T), (P, u), (P, s)), or a quantity
        beyond those (``c`` from (rho, T), the derivatives ``gamma``, ``cv``, ``cp``, ``KT``, ``KS``,
        ``alpha``, ``dPdrho_u``, ``dPdu_rho``, or ``rho``/``u``) goes through
        :func:`eostool.eos.quantities.evaluate_state`; its flags come from :meth:`evaluate_flags`.
        """
        given = {k: v for k, v in (("rho", rho), ("u", u), ("T", T), ("P", P), ("s", s)) if v is not None}
        old = self.quantities_rho_u if u is not None else self.quantities_rho_T
        simple = set(given) in ({"rho", "u"}, {"rho", "T"}) and all(q in old for q in (quantities or ()))
        if not simple:
            from eostool.eos.quantities import evaluate_state

            values, _ = evaluate_state(self, given, quantities)
            arrays, scalar = as_float_arrays(*given.values())
            shape = arrays[0].shape
            return {k: v.reshape(shape).item() if scalar else v.reshape(shape) for k, v in values.items()}
        if u is not None:
            methods = {"P": self.pressure, "c": self.sound_speed, "T": self.temperature, "s": self.entropy}
            chosen = quantities or self.quantities_rho_u
            return {q: methods[q](rho, u) for q in chosen}
        methods = {
            "P": self.pressure_from_temperature,
            "u": self.internal_energy_from_temperature,
            "s": self.entropy_from_temperature,
        }
        chosen = quantities or self.quantities_rho_T
        return {q: methods[q](rho, T) for q in chosen}

    def evaluate_flags(self, **inputs: ArrayLike) -> Any:
        """The bitwise :class:`Flag` values of :meth:`evaluate` at the points of two inputs (any pair
        of rho, u, T, P, s): the solve's MULTIPLE_ROOTS / NO_ROOT and the forward look-up's flags."""
        from eostool.eos.quantities import evaluate_state

        _, flags = evaluate_state(
            self, inputs, ("rho",) if "rho" not in inputs else ("u",) if "u" not in inputs else ("P",)
        )
        arrays, scalar = as_float_arrays(*inputs.values())
        return int(flags[0]) if scalar else flags.reshape(arrays[0].shape)
