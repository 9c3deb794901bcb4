"""Where a figure's data come from: a material name, a table file, a table or an EoS -> PlotSource.

The plot package's one use of material and table resolution, all of it through
:func:`eostool.resolve.resolve` and :func:`eostool.resolve.build_eos`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from eostool import materials
from eostool.eos.base import EoS
from eostool.errors import EosToolError, MaterialError
from eostool.model import HM80Table, SesameTable
from eostool.resolve import (
    DEFAULT_PRECISION,
    Source,
    build_eos,
    evaluable_table,
    load_table,
    looks_like_path,
    table_path,
)
from eostool.resolve import resolve as resolve_input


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
    """The evaluation core of an in-memory table (SWIFT's float32, as material() uses)."""
    if src.table is None:
        msg = f"{src.label}: nothing to evaluate"
        raise PlotError(msg)
    info = materials.lookup(src.material) if src.material else None
    if isinstance(src.table, HM80Table) and (info is None or info.kind != materials.HM80):
        msg = (
            f"{src.label}: cannot tell which HM80 material this is (its sound speed depends "
            "on it); give it as material=HM80_ice, HM80_rock or HM80_HHe"
        )
        raise MaterialError(msg, argument="material")
    info = info or materials.lookup("custom_0")
    return build_eos(Source(src.label, info, None, _table=src.table), precision=DEFAULT_PRECISION)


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
    Names and files are resolved by :func:`eostool.resolve.resolve`, as every command resolves them.
    """
    if isinstance(source, PlotSource):
        return source
    if isinstance(source, SesameTable | HM80Table):
        return PlotSource(source.material or type(source).__name__, source, source.material)
    if isinstance(source, EoS):
        return PlotSource(source.name, _table_of_eos(source), source.name, _eos=source)
    try:
        found = resolve_input(source, table, material=material, data_dir=data_dir)
    except MaterialError:
        if not (table is None and looks_like_path(source) and Path(source).is_file()):
            raise
        loaded = evaluable_table(load_table(source), Path(source))  # drawn; evaluating it says why not
        return PlotSource(Path(source).name, loaded, None)
    if found.path is None:
        eos = build_eos(found)
        return PlotSource(eos.name, None, eos.name, _eos=eos)
    loaded = found.table() if found.info.kind != materials.TILLOTSON else None
    # a title names the file drawn: the one given, else the data directory's table of the material
    named_file = table is not None or not looks_like_path(source)
    label = f"{found.info.name} ({found.path.name})" if named_file else found.label
    return PlotSource(label, loaded, found.info.name, _build=lambda: build_eos(found))


def _table_of_eos(eos: EoS) -> SesameTable | HM80Table | None:
    for name in ("table", "_table"):
        found = getattr(eos, name, None)
        if isinstance(found, SesameTable | HM80Table):
            return found
    return None


def table_file(source: Any, table: str | Path | None = None, data_dir: str | Path | None = None) -> Path:
    """The file behind a table source: ``table`` if given, the path itself, or the table of a
    material name in the data directory (else TableNotFoundError, saying how to get it)."""
    if table is not None:
        return Path(table)
    if not isinstance(source, str | int | Path):
        msg = "findings needs a table file to validate, or a report"
        raise PlotError(msg)
    return table_path(source, data_dir)
