"""Where a figure's data come from: a material name, a table file, a table or an EoS -> PlotSource.

This is the plot package's one use of material and table resolution; it is kept apart so that it can
be replaced by :mod:`eostool.resolve` once that lands (it repeats ``api._as_table`` and the
table-to-EoS branch of ``api._build``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from eostool import api, materials
from eostool.api import DEFAULT_PRECISION
from eostool.eos.base import EoS
from eostool.errors import EosToolError, MaterialError, TableNotFoundError, UnsupportedError
from eostool.fetch.datadir import find_table
from eostool.model import HM80Table, SesameTable


class PlotError(EosToolError):
    """A figure that cannot be drawn as asked: a range outside the table, a variable it lacks, ..."""


# --- sources -----------------------------------------------------------------------------------
@dataclass(eq=False)
class PlotSource:
    """What a figure draws: a label, the table (if any) and the EoS that evaluates it (built lazily)."""

    label: str
    table: SesameTable | HM80Table | None = None
    material: str | None = None
    _eos: EoS | None = None
    _build: Callable[[], EoS] | None = field(default=None, repr=False)

    @property
    def eos(self) -> EoS:
        """The evaluation core for this source (built on first use)."""
        if self._eos is None:
            self._eos = self._build() if self._build is not None else _eos_of_table(self)
        return self._eos


def _eos_of_table(src: PlotSource) -> EoS:
    if isinstance(src.table, SesameTable):
        from eostool.eos.sesame import Sesame

        return Sesame(src.table, precision=DEFAULT_PRECISION)
    if isinstance(src.table, HM80Table):
        from eostool.eos.hm80 import HM80

        if src.material is None:
            msg = (
                f"{src.label}: cannot tell which HM80 material this is (its sound speed depends "
                "on it); give the material, e.g. --material HM80_ice"
            )
            raise MaterialError(msg)
        return HM80(src.table, src.material, precision=DEFAULT_PRECISION)
    msg = f"{src.label}: nothing to evaluate"
    raise PlotError(msg)


def _table_of_eos(eos: EoS) -> SesameTable | HM80Table | None:
    for name in ("table", "_table"):
        found = getattr(eos, name, None)
        if isinstance(found, SesameTable | HM80Table):
            return found
    return None


def _as_table(loaded: Any, path: Path) -> SesameTable | HM80Table:
    if isinstance(loaded, SesameTable | HM80Table):
        return loaded
    to_sesame = getattr(loaded, "to_sesame_table", None)
    if callable(to_sesame):
        return to_sesame()
    msg = f"{path}: eostool cannot plot a table of type {type(loaded).__name__}"
    raise PlotError(msg)


def resolve(
    source: Any,
    *,
    table: str | Path | None = None,
    material: str | None = None,
    data_dir: str | Path | None = None,
) -> PlotSource:
    """A :class:`PlotSource` from an EoS, a table, a file path or a material name (or ID).

    ``table`` is the table (or Tillotson parameter) file for a material name; ``material`` names the
    material an existing file holds when its name and header do not say (HM80 sound speeds need it).
    """
    if isinstance(source, PlotSource):
        return source
    if isinstance(source, SesameTable | HM80Table):
        return PlotSource(source.material or type(source).__name__, source, source.material)
    if isinstance(source, EoS):
        return PlotSource(source.name, _table_of_eos(source), source.name, _eos=source)
    if table is None and Path(str(source)).is_file():
        path = Path(source)
        loaded = _as_table(api.load_table(path), path)

        def build() -> EoS:
            if material is not None:
                return api.material(material, table=path, data_dir=data_dir)
            return api.material(path)

        return PlotSource(path.name, loaded, material or loaded.material, _build=build)
    eos = api.material(source, table=table, data_dir=data_dir)
    found = _table_of_eos(eos)
    # a title names the file drawn: the one given, else the data directory's table of the material
    path = Path(table) if table is not None else _data_dir_file(eos, data_dir) if found is not None else None
    label = eos.name if path is None else f"{eos.name} ({path.name})"
    return PlotSource(label, found, eos.name, _eos=eos)


def _data_dir_file(eos: EoS, data_dir: str | Path | None) -> Path | None:
    info = getattr(eos, "info", None)
    return None if info is None else find_table(info, data_dir)


def table_file(source: Any, table: str | Path | None = None, data_dir: str | Path | None = None) -> Path:
    """The file behind a table source: ``table`` if given, the path itself, or the table of a
    material name in the data directory (else TableNotFoundError, saying how to get it)."""
    if table is not None:
        return Path(table)
    if isinstance(source, str | Path) and Path(source).is_file():
        return Path(source)
    if not isinstance(source, str | int | Path):
        msg = "findings needs a table file to validate, or a report"
        raise PlotError(msg)
    info = materials.lookup(str(source))
    found = find_table(info, data_dir)
    if found is None:
        if not info.needs_file:
            msg = f"{info.name} is a model without a table: there is no file to validate"
            raise UnsupportedError(msg)
        msg = (
            f"no table for {info.name} in the data directory; run `eostool fetch {info.name}` "
            "or give --table FILE"
        )
        raise TableNotFoundError(msg)
    return found
