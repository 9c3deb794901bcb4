"""The ecosystem's containers: tables as ``xarray.Dataset`` and back, query results as pandas DataFrames.

A SESAME-style table becomes a Dataset with coordinates ``rho`` (kg/m^3) and ``T`` (K) and variables
``u``, ``P``, ``c``, ``s`` of dims (rho, T); an HM80 table has coordinates ``log_rho`` and ``log_u``
(natural logs of SI values) and variables ``P`` and ``T``. Every array carries a ``units`` attribute;
the header lines, version date and material are Dataset attributes, so the round trip is exact.
This is the same structure ``xarray.open_dataset(path, engine="h5netcdf")`` finds in eostool's own
HDF5 files (:mod:`eostool.formats.hdf5`), which open as they are.

xarray and pandas are the optional extra ``eostool[xarray]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from eostool.bulk import require
from eostool.errors import FormatError
from eostool.model import HM80Table, SesameTable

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
    raise FormatError(msg)


def evaluate(
    material: Any,
    rho: ArrayLike,
    u: ArrayLike | None = None,
    *,
    T: ArrayLike | None = None,
    quantities: Sequence[str] | None = None,
    flags: bool = False,
) -> Any:
    """A pandas DataFrame of the inputs (rho and u or T) and every output the material gives
    (P, c, T, s from (rho, u); P, u, s from (rho, T)), plus its ``flags`` names when asked, all SI.

    ``material`` is an EoS from :func:`eostool.material` or anything that names one.
    """
    pd = require("pandas", "xarray", "results as DataFrames")
    from eostool.api import material as load_material
    from eostool.eos.base import EoS, Flag
    from eostool.query import evaluate_points

    eos = material if isinstance(material, EoS) else load_material(material)
    if (u is None) == (T is None):
        raise ValueError("give exactly one of u and T")
    name, y = ("u", u) if u is not None else ("T", T)
    rho_a, y_a = (np.ravel(a) for a in np.broadcast_arrays(np.asarray(rho, float), np.asarray(y, float)))
    result = evaluate_points(eos, rho_a, quantities=quantities, with_flags=flags, **{name: y_a})
    frame = pd.DataFrame({**result.inputs, **result.outputs})
    if flags:
        frame["flags"] = [Flag.describe(f, name) for f in result.flags.tolist()]
    frame.attrs["material"] = eos.name
    return frame
