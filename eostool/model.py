"""Plain data shared by the layers: the table types that the format readers produce and the evaluation
core reads, the Tillotson parameters, and the array alias.

These are plain containers: no file I/O and no physics. Units are SI throughout, as in SWIFT's files.
"""

from __future__ import annotations

import datetime
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def today_version_date() -> int:
    """Today's date as the integer YYYYMMDD, the form of SWIFT's version_date."""
    return int(datetime.date.today().strftime("%Y%m%d"))


@dataclass(eq=False)
class SesameTable:
    """A SESAME-style (rho, T) table as SWIFT's SESAME/ANEOS files hold it.

    ``rho`` (kg/m^3, shape (num_rho,)) and ``T`` (K, shape (num_T,)) are the grids exactly as written
    in the file, a first zero included. ``u`` (J/kg), ``P`` (Pa), ``c`` (m/s) and ``s`` (J/K/kg) have
    shape (num_rho, num_T), indexed ``[i_rho, i_T]``; the file lists them with rho varying fastest.
    ``header`` keeps the 12 header lines as read (without line ends), so that a writer can reproduce
    the file. ``material`` is a registry name when known. ``meta`` holds provenance as strings
    (source file, what was derived, ...).
    """

    rho: FloatArray
    T: FloatArray
    u: FloatArray
    P: FloatArray
    c: FloatArray
    s: FloatArray
    version_date: int
    header: tuple[str, ...] = ()
    material: str | None = None
    meta: dict[str, str] = field(default_factory=dict)

    @property
    def num_rho(self) -> int:
        return int(self.rho.shape[0])

    @property
    def num_T(self) -> int:
        return int(self.T.shape[0])

    def to_xarray(self) -> Any:
        """This table as an ``xarray.Dataset`` (see :func:`to_xarray`)."""
        return to_xarray(self)

    @classmethod
    def from_xarray(cls, dataset: Any) -> Any:
        """A table from a Dataset made by :meth:`to_xarray` or opened from eostool's HDF5."""
        table = from_xarray(dataset)
        if not isinstance(table, cls):
            msg = f"the Dataset holds a {type(table).__name__}, not a {cls.__name__}"
            raise TypeError(msg)
        return table

    def __repr__(self) -> str:
        return (
            f"SesameTable(material={self.material!r}, num_rho={self.num_rho}, "
            f"num_T={self.num_T}, version_date={self.version_date})"
        )


@dataclass(eq=False)
class HM80Table:
    """A Hubbard & MacFarlane (1980) style table on a uniform (ln rho, ln u) grid, as SWIFT reads it.

    The grid is ``num_rho`` values of ln(rho / kg m^-3) from ``log_rho_min`` to ``log_rho_max`` and
    ``num_u`` values of ln(u / J kg^-1) from ``log_u_min`` to ``log_u_max`` (natural logs, inclusive
    ends). ``P`` (Pa) and ``T`` (K) have shape (num_rho, num_u), indexed ``[i_rho, i_u]``.
    ``header`` keeps the 11 header lines as read.
    """

    log_rho_min: float
    log_rho_max: float
    log_u_min: float
    log_u_max: float
    P: FloatArray
    T: FloatArray
    version_date: int
    header: tuple[str, ...] = ()
    material: str | None = None
    meta: dict[str, str] = field(default_factory=dict)

    @property
    def num_rho(self) -> int:
        return int(self.P.shape[0])

    @property
    def num_u(self) -> int:
        return int(self.P.shape[1])

    @property
    def log_rho(self) -> FloatArray:
        """The ln(rho) grid nodes."""
        return np.linspace(self.log_rho_min, self.log_rho_max, self.num_rho)

    @property
    def log_u(self) -> FloatArray:
        """The ln(u) grid nodes."""
        return np.linspace(self.log_u_min, self.log_u_max, self.num_u)

    def to_xarray(self) -> Any:
        """This table as an ``xarray.Dataset`` (see :func:`to_xarray`)."""
        return to_xarray(self)

    @classmethod
    def from_xarray(cls, dataset: Any) -> Any:
        """A table from a Dataset made by :meth:`to_xarray` or opened from eostool's HDF5."""
        table = from_xarray(dataset)
        if not isinstance(table, cls):
            msg = f"the Dataset holds a {type(table).__name__}, not a {cls.__name__}"
            raise TypeError(msg)
        return table

    def __repr__(self) -> str:
        return (
            f"HM80Table(material={self.material!r}, num_rho={self.num_rho}, "
            f"num_u={self.num_u}, version_date={self.version_date})"
        )


@dataclass(frozen=True)
class TillotsonParams:
    """Tillotson parameters in SI units, as SWIFT's ``struct Til_params``.

    rho_0 (kg/m^3); a, b, alpha, beta, eta_min, eta_zero dimensionless; A, B, P_min (Pa);
    u_0, u_iv, u_cv (J/kg); C_V (J/K/kg); rho_cold_min/max: the cold-curve look-up range;
    rho_min/max: the bracket of the rho(P, T) bisection (kg/m^3). ``name`` is a label only.
    """

    rho_0: float
    a: float
    b: float
    A: float
    B: float
    u_0: float
    u_iv: float
    u_cv: float
    alpha: float
    beta: float
    eta_min: float
    eta_zero: float
    P_min: float
    C_V: float
    rho_cold_min: float = 100.0
    rho_cold_max: float = 1.0e5
    rho_min: float = 1.0
    rho_max: float = 1.0e5
    name: str = field(default="", compare=False)


# ---------------------------------------------------------------------------------------------
# The ecosystem's containers: a table as an xarray.Dataset and back (xarray is eostool[xarray])
# ---------------------------------------------------------------------------------------------
SESAME_UNITS = {"rho": "kg/m^3", "T": "K", "u": "J/kg", "P": "Pa", "c": "m/s", "s": "J/K/kg"}
HM80_UNITS = {"log_rho": "ln(kg/m^3)", "log_u": "ln(J/kg)", "P": "Pa", "T": "K"}


def _common_attrs(table: SesameTable | HM80Table) -> dict[str, Any]:
    attrs: dict[str, Any] = {
        "material": table.material or "",
        "version_date": int(table.version_date),
        "header": list(table.header),
    }
    attrs.update({f"meta_{k}": str(v) for k, v in table.meta.items()})
    return attrs


def to_xarray(table: SesameTable | HM80Table) -> Any:
    """The table as an ``xarray.Dataset`` (see the module notes)."""
    from eostool.errors import require

    xr = require("xarray", "xarray", "tables as xarray Datasets")
    if isinstance(table, SesameTable):
        coords = {"rho": ("rho", table.rho, {"units": "kg/m^3"}), "T": ("T", table.T, {"units": "K"})}
        data = {name: (("rho", "T"), getattr(table, name), {"units": SESAME_UNITS[name]}) for name in "uPcs"}
        return xr.Dataset(data, coords=coords, attrs=_common_attrs(table))
    if isinstance(table, HM80Table):
        coords = {
            "log_rho": ("log_rho", table.log_rho, {"units": HM80_UNITS["log_rho"]}),
            "log_u": ("log_u", table.log_u, {"units": HM80_UNITS["log_u"]}),
        }
        data = {
            name: (("log_rho", "log_u"), getattr(table, name), {"units": HM80_UNITS[name]}) for name in "PT"
        }
        attrs = _common_attrs(table)
        attrs.update(
            {k: float(getattr(table, k)) for k in ("log_rho_min", "log_rho_max", "log_u_min", "log_u_max")}
        )
        return xr.Dataset(data, coords=coords, attrs=attrs)
    msg = f"cannot make a Dataset of a {type(table).__name__}"
    raise TypeError(msg)


def from_xarray(dataset: Any) -> SesameTable | HM80Table:
    """A table from a Dataset of :func:`to_xarray`'s structure (or one opened from eostool's HDF5)."""
    attrs = dict(dataset.attrs)
    header = attrs.get("header", ())
    header = tuple([header] if isinstance(header, str) else [str(h) for h in np.ravel(header)])
    meta = {k.removeprefix("meta_"): str(v) for k, v in attrs.items() if k.startswith("meta_")}
    common = {
        "version_date": int(attrs.get("version_date", 0)),
        "header": header,
        "material": str(attrs.get("material", "")) or None,
        "meta": meta,
    }
    names = set(dataset.variables)

    def values(name: str) -> np.ndarray:
        return np.asarray(dataset[name].values, dtype=np.float64)

    if {"rho", "T", "u", "P", "c", "s"} <= names and "log_u" not in names:
        data = {k: values(k).T if dataset[k].dims == ("T", "rho") else values(k) for k in "uPcs"}
        return SesameTable(values("rho"), values("T"), **data, **common)
    if {"log_rho", "log_u", "P", "T"} <= names:
        log_rho, log_u = values("log_rho"), values("log_u")
        grid = {
            "log_rho_min": float(attrs.get("log_rho_min", log_rho[0])),
            "log_rho_max": float(attrs.get("log_rho_max", log_rho[-1])),
            "log_u_min": float(attrs.get("log_u_min", log_u[0])),
            "log_u_max": float(attrs.get("log_u_max", log_u[-1])),
        }
        return HM80Table(**grid, P=values("P"), T=values("T"), **common)
    msg = "a table Dataset needs rho, T, u, P, c, s (SESAME-style) or log_rho, log_u, P, T (HM80)"
    from eostool.errors import FormatError

    raise FormatError(msg)
