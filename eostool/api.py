"""The Python entry points: ``material()`` binds a SWIFT material to its evaluation core and table.

>>> import eostool
>>> iron = eostool.material("Til_iron")
>>> round(iron.pressure(7800.0, 1e6) / 1e9, 3)   # GPa
14.486
"""

from __future__ import annotations

import functools
import logging
import re
from pathlib import Path
from typing import Any

from eostool import materials
from eostool.eos.base import EoS
from eostool.errors import FormatError, MaterialError, TableNotFoundError
from eostool.fetch.datadir import data_dir as data_dir_path
from eostool.fetch.datadir import find_table
from eostool.files import read_head
from eostool.formats.registry import detect, read_table
from eostool.materials import MaterialInfo
from eostool.model import HM80Table, SesameTable

logger = logging.getLogger("eostool")

#: Tables are evaluated in SWIFT's own float32 unless float64 is asked for.
DEFAULT_PRECISION = "float32"
PRECISIONS = ("float32", "float64")


def material(
    name: str | int | Path,
    table: str | Path | None = None,
    *,
    data_dir: str | Path | None = None,
    gamma: float | None = None,
    c_v: float | None = None,
    precision: str | None = None,
) -> EoS:
    """The EoS of a SWIFT material, ready to evaluate.

    ``name`` is a material name (any case), a SWIFT material ID, or the path of a table file (whose
    material is then found from its file name or ``# Material`` line; an unknown one is treated as a
    custom table). ``table`` gives the table (or, for Til_custom_*, parameter) file; by default the
    table is looked up in the data directory (``eostool fetch`` puts it there). ``gamma`` sets the
    adiabatic index of the ideal gas (default 5/3); ``c_v`` (J/K/kg) gives it a temperature
    T = u / c_v, which SWIFT's ideal gas does not have.

    ``precision`` applies to tables: ``"float32"`` (the default) computes as SWIFT does, inputs and
    table values rounded to float32, so that its numbers agree with SWIFT's to the last float32
    digit; ``"float64"`` runs the same algorithm in double precision (smoother, but SWIFT's float32
    ties, duplicates and underflows then differ). Analytic materials ignore it: they are computed
    as SWIFT computes them (float32 only where SWIFT's rounding changes the answer).
    """
    if table is None and _looks_like_path(name):
        table = Path(name)
        info = identify_material(table)
    else:
        info = materials.lookup(name)  # type: ignore[arg-type]
    _check_options(info, table, gamma, c_v, precision)
    eos = _build(info, table, data_dir, gamma, c_v, precision or DEFAULT_PRECISION)
    eos.info = info
    return eos


def _check_options(
    info: MaterialInfo,
    table: str | Path | None,
    gamma: float | None,
    c_v: float | None,
    precision: str | None,
) -> None:
    """Refuse options the material would silently ignore; warn when a table names another material."""
    if precision is not None and precision not in PRECISIONS:
        msg = f"unknown precision {precision!r}: choose one of {', '.join(PRECISIONS)}"
        raise MaterialError(msg)
    # analytic materials take precision as a no-op: they are always computed as SWIFT does them
    if info.kind != materials.IDEAL_GAS and (gamma is not None or c_v is not None):
        msg = f"gamma and c_v are options of the ideal gas (idg_def); {info.name} takes neither"
        raise MaterialError(msg)
    if table is None:
        return
    if not info.needs_file:
        msg = (
            f"{info.name} is analytic and reads no table; for a table use its material "
            "(e.g. custom_0 for a SESAME-style one), for Tillotson parameters Til_custom_0..9"
        )
        raise MaterialError(msg)
    named = materials.by_table_file(table)
    if named is not None and named.name != info.name:
        logger.warning("%s is %s's published table, read here as %s", Path(table).name, named.name, info.name)


def _looks_like_path(name: Any) -> bool:
    if isinstance(name, Path):
        return True
    text = str(name)
    return Path(text).is_file() or "/" in text or bool(re.search(r"\.(txt|gz|h5|hdf5|ses)$", text))


def identify_material(path: str | Path, hint: str | int | None = None) -> MaterialInfo:
    """The material a table file holds: from ``hint`` if given, else its file name, else its
    ``# Material`` line; a SESAME-style table of unknown material is ``custom_0``."""
    if hint is not None:
        return materials.lookup(hint)
    path = Path(path)
    if not path.exists():
        raise FormatError("no such file", path)
    found = materials.by_table_file(path)
    if found is not None:
        return found
    head = read_head(path, 512).decode("latin-1", "replace")
    first_line = head.splitlines()[0] if head else ""
    found = materials.by_material_line(first_line)
    if found is not None:
        return found
    loaded = load_table(path)
    if isinstance(loaded, HM80Table):
        msg = (
            f"{path}: cannot tell which HM80 material this is (its sound speed depends on it); "
            "give the material, e.g. --material HM80_ice"
        )
        raise MaterialError(msg)
    return materials.lookup("custom_0")


def load_table(path: str | Path, format: str | None = None) -> Any:
    """Read a table file once per process; the cache is keyed by path, size and modification time."""
    path = Path(path).resolve()
    try:
        stat = path.stat()
    except OSError as err:
        raise FormatError("no such file", path) from err
    return _load_cached(str(path), stat.st_size, stat.st_mtime_ns, format)


@functools.lru_cache(maxsize=16)
def _load_cached(path: str, size: int, mtime_ns: int, format: str | None) -> Any:
    from eostool.cache import read_table_cached  # a text table is parsed once, then read from HDF5

    return read_table_cached(path, format)


def _table_path(info: MaterialInfo, table: str | Path | None, data_dir: str | Path | None) -> Path:
    if table is not None:
        return Path(table)
    if info.user_file:
        msg = f"{info.name} reads a file you provide: give it with --table FILE"
        raise TableNotFoundError(msg)
    found = find_table(info, data_dir)
    if found is None:
        msg = (
            f"no table for {info.name} ({info.table_file}) in the data directory "
            f"{data_dir_path(data_dir)}; run `eostool fetch {info.name}` or give --table FILE"
        )
        raise TableNotFoundError(msg)
    return found


def _build(
    info: MaterialInfo,
    table: str | Path | None,
    data_dir: str | Path | None,
    gamma: float | None,
    c_v: float | None,
    precision: str,
) -> EoS:
    if info.kind == materials.IDEAL_GAS:
        from eostool.eos.ideal_gas import IdealGas

        return IdealGas(5.0 / 3.0 if gamma is None else gamma, c_v=c_v)
    if info.kind == materials.TILLOTSON:
        from eostool.eos.tillotson import PARAMS, Tillotson

        if info.user_file:
            from eostool.formats.tillotson_params import read_tillotson_params

            return Tillotson(read_tillotson_params(_table_path(info, table, data_dir)))
        return Tillotson(PARAMS[info.name])
    path = _table_path(info, table, data_dir)
    loaded = _as_table(load_table(path), path)
    if info.kind == materials.HM80:
        from eostool.eos.hm80 import HM80

        if not isinstance(loaded, HM80Table):
            msg = f"{info.name} needs an HM80 table; this file holds a SESAME-style (rho, T) table"
            raise FormatError(msg, path)
        return HM80(loaded, info.name, precision=precision)
    from eostool.eos.sesame import Sesame

    if not isinstance(loaded, SesameTable):
        msg = f"{info.name} needs a SESAME-style table; this file holds an HM80 (rho, u) table"
        raise FormatError(msg, path)
    return Sesame(loaded, precision=precision)


def _as_table(loaded: Any, path: Path) -> Any:
    """Bring what a reader returned to a table the core evaluates (LANL/Stewart files convert)."""
    if isinstance(loaded, SesameTable | HM80Table):
        return loaded
    to_sesame = getattr(loaded, "to_sesame_table", None)
    if callable(to_sesame):
        return to_sesame()
    spec = detect(path)
    msg = f"cannot evaluate a table read as {spec.name}"
    raise FormatError(msg, path)
