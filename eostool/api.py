"""The Python entry points: ``material()`` binds a SWIFT material to its evaluation core and table;
``read_table()`` reads the table an input names.

>>> import eostool
>>> iron = eostool.material("Til_iron")
>>> round(iron.pressure(7800.0, 1e6) / 1e9, 3)   # GPa
14.486
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from eostool import resolve
from eostool.eos.base import EoS
from eostool.formats import registry
from eostool.materials import MaterialInfo
from eostool.resolve import DEFAULT_PRECISION, PRECISIONS, load_table

__all__ = ["DEFAULT_PRECISION", "PRECISIONS", "identify_material", "load_table", "material", "read_table"]


def material(
    name: str | int | Path,
    table: str | Path | None = None,
    *,
    data_dir: str | Path | None = None,
    gamma: float | None = None,
    c_v: float | None = None,
    precision: str | None = None,
) -> EoS:
    """The EoS of a SWIFT material, ready to evaluate; ``eos.path`` is the file it read (or None).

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
    source = resolve.resolve(name, table, data_dir=data_dir)
    return resolve.build_eos(source, gamma=gamma, c_v=c_v, precision=precision)


def read_table(
    name: str | int | Path,
    format: str | None = None,
    *,
    data_dir: str | Path | None = None,
    **options: Any,
) -> Any:
    """Read the table an input names: a file (in ``format``, or the one its content shows), or a
    material name or ID whose table is in the data directory, as :func:`material` finds it."""
    return registry.read_table(resolve.table_path(name, data_dir), format, **options)


def identify_material(path: str | Path, hint: str | int | None = None) -> MaterialInfo:
    """The material a table file holds: from ``hint`` if given, else its file name, else its
    ``# Material`` line; a SESAME-style table of unknown material is ``custom_0``."""
    return resolve.material_of_file(path, hint)
