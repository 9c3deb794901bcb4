"""The one answer to "which file is this input, which material does it hold, and how is it read?".

Every command and the Python API go through here. An input is a material name (any case), a SWIFT
material ID, the path of a table file, a directory (its table files) or a glob. :func:`resolve` turns
one input into a :class:`Source` (the material, the file, and the table, read lazily and once per
process); :func:`expand` turns inputs into files; :func:`build_eos` binds a source to its evaluation
core; :func:`classify_inputs` says what the inputs of a conversion are. Nothing here parses a format
(``formats/`` does) or computes physics (``eos/`` does).
"""

from __future__ import annotations

import functools
import glob
import logging
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from eostool import materials
from eostool.errors import FormatError, MaterialError, TableNotFoundError, UnsupportedError, warn
from eostool.fetch.datadir import data_dir as data_dir_path
from eostool.fetch.datadir import find_table
from eostool.formats import registry
from eostool.formats.lanl import LanlFile
from eostool.materials import MaterialInfo
from eostool.model import HM80Table, SesameTable, TillotsonParams

#: Tables are evaluated in SWIFT's own float32 unless float64 is asked for.
DEFAULT_PRECISION = "float32"
PRECISIONS = ("float32", "float64")

logger = logging.getLogger("eostool")

_TABLE_SUFFIX = re.compile(r"\.(txt|gz|h5|hdf5|ses|dat)$", re.IGNORECASE)


@dataclass(eq=False)
class Source:
    """What one input names: ``info`` the SWIFT material, ``path`` the file that holds it (None for an
    analytic material or an in-memory table), ``given`` the input as the user wrote it. ``read()`` and
    ``table()`` read the file on first use (cached by path, size and modification time)."""

    given: str
    info: MaterialInfo
    path: Path | None
    _format: str | None = field(default=None, repr=False)
    _table: Any = field(default=None, repr=False)  # an in-memory table stands in for the file

    @property
    def label(self) -> str:
        """How messages and figures name the input: the file name, else the material."""
        return self.path.name if self.path is not None else self.info.name

    def read(self) -> Any:
        """What the file's format reader returns (a table, or every material of a LANL file)."""
        if self._table is not None:
            return self._table
        if self.path is None:
            msg = f"{self.info.name} is analytic: it has no table file"
            raise TableNotFoundError(msg)
        return load_table(self.path, self._format)

    def table(self) -> SesameTable | HM80Table:
        """The table the evaluation core reads (a LANL or Stewart file converted to SI)."""
        return evaluable_table(self.read(), self.path)


def looks_like_path(name: Any) -> bool:
    """Whether an input names a file rather than a material: a Path, an existing file, a name with a
    directory part or a table file suffix."""
    if isinstance(name, Path):
        return True
    text = str(name)
    return "/" in text or Path(text).is_file() or bool(_TABLE_SUFFIX.search(text))


def resolve(
    name: str | int | Path,
    table: str | Path | None = None,
    *,
    material: str | int | None = None,
    data_dir: str | Path | None = None,
) -> Source:
    """The :class:`Source` an input names.

    ``name`` is a material (name or ID) or a file. ``table`` gives the file of a named material;
    without it a tabulated material's file is looked up in the data directory. ``material`` says
    which material a file holds when its name and ``# Material`` line do not (HM80 sound speeds
    depend on it).
    """
    if table is None and looks_like_path(name):
        path = Path(name)
        return Source(str(name), material_of_file(path, material), path)
    info = materials.lookup(name)  # type: ignore[arg-type]
    if table is None:
        return Source(str(name), info, _data_dir_table(info, data_dir))
    _refuse_table_for_analytic(info)
    published = materials.by_table_file(table)
    if published is not None and published.name != info.name:
        logger.warning(
            "%s is %s's published table, read here as %s", Path(table).name, published.name, info.name
        )
    return Source(str(name), info, Path(table))


def _refuse_table_for_analytic(info: MaterialInfo) -> None:
    if not info.needs_file:
        msg = (
            f"{info.name} is analytic and reads no table; for a table use its material "
            "(e.g. custom_0 for a SESAME-style one), for Tillotson parameters Til_custom_0..9"
        )
        raise MaterialError(msg)


def _data_dir_table(info: MaterialInfo, data_dir: str | Path | None) -> Path | None:
    """A material's table in the data directory; None for an analytic material."""
    if not info.needs_file:
        return None
    if info.user_file:
        msg = f"{info.name} reads a file you provide: give it as table=FILE"
        raise TableNotFoundError(msg, argument="table")
    found = find_table(info, data_dir)
    if found is None:
        msg = (
            f"no table for {info.name} ({info.table_file}) in the data directory "
            f"{data_dir_path(data_dir)}; run `eostool fetch {info.name}` or give table=FILE"
        )
        raise TableNotFoundError(msg, argument="table")
    return found


def material_of_file(path: str | Path, hint: str | int | None = None) -> MaterialInfo:
    """The material a table file holds: ``hint`` if given, else its file name, else the table's own
    ``# Material`` line; a SESAME-style table of unknown material is ``custom_0``, a Tillotson
    parameter file ``Til_custom_0``. A hint naming a material that reads no file is an error."""
    if hint is not None:
        info = materials.lookup(hint)
        _refuse_table_for_analytic(info)
        return info
    path = Path(path)
    if not path.exists():
        raise FormatError("no such file", path)
    found = materials.by_table_file(path)
    if found is not None:
        return found
    loaded = load_table(path)
    if isinstance(loaded, TillotsonParams):  # SWIFT's set_Til_custom parameter file
        return materials.lookup("Til_custom_0")
    if isinstance(loaded, SesameTable | HM80Table) and loaded.material:
        return materials.lookup(loaded.material)
    if isinstance(loaded, HM80Table):
        msg = (
            f"{path}: cannot tell which HM80 material this is (its sound speed depends on it); "
            "give it as material=HM80_ice, HM80_rock or HM80_HHe"
        )
        raise MaterialError(msg, argument="material")
    return materials.lookup("custom_0")


def table_path(name: str | int | Path, data_dir: str | Path | None = None) -> Path:
    """The file an input stands for: the path itself, or a tabulated material's table in the data
    directory (a TableNotFoundError says how to get it; an analytic material has none)."""
    if looks_like_path(name):
        return Path(name)
    source = resolve(name, data_dir=data_dir)
    if source.path is None:
        msg = f"{source.info.name} is a model without a table: there is no file to read"
        raise TableNotFoundError(msg)
    return source.path


def classify_inputs(
    inputs: Sequence[str], *, tabulating: bool, data_dir: str | Path | None = None
) -> tuple[str, list[str]]:
    """What the inputs of a conversion are: ``("files", inputs)`` for files, globs and directories;
    ``("tabulate", [name])`` for one material name when grids are given; ``("fetched", [path])`` for a
    tabulated material, which stands for its table in the data directory. A Tillotson parameter
    file is a material too: with grids it is ``("tabulate", [path])``."""
    if tabulating and len(inputs) == 1 and is_tillotson_params(inputs[0]):
        return "tabulate", [inputs[0]]
    if (
        len(inputs) != 1
        or Path(inputs[0]).exists()
        or looks_like_path(inputs[0])
        or glob.has_magic(inputs[0])
    ):
        return "files", list(inputs)
    try:
        info = materials.lookup(inputs[0])
    except MaterialError:
        return "files", list(inputs)  # reported as "no such file" by the batch
    if tabulating:
        return "tabulate", [info.name]
    if not info.needs_file or info.user_file:
        msg = (
            f"{inputs[0]} is not a file; to tabulate the material give rho_grid= and T_grid= "
            "(SWIFT table) or u_grid= (HM80 table)"
        )
        raise UnsupportedError(msg, argument=("rho_grid", "T_grid", "u_grid"))
    return "fetched", [str(resolve(info.name, data_dir=data_dir).path)]


def is_tillotson_params(path: str | Path) -> bool:
    """Whether ``path`` is a file that holds SWIFT custom Tillotson parameters (by content)."""
    path = Path(path)
    if not path.is_file():
        return False
    try:
        return registry.detect(path).name == "tillotson_params"
    except FormatError:
        return False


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
    from eostool.formats.cache import read_table_cached  # a text table is parsed once, then memory-mapped

    return read_table_cached(path, format)


def evaluable_table(loaded: Any, path: Path | None = None) -> SesameTable | HM80Table:
    """The table the evaluation core reads from what a reader returned: SWIFT and HM80 tables as
    they are, a LANL or Stewart file converted to a SWIFT-style table in SI units."""
    if isinstance(loaded, SesameTable | HM80Table):
        return loaded
    if isinstance(loaded, LanlFile):
        # imported here: eostool.convert (its batch runner, multiprocessing) costs every start-up 0.1 s
        from eostool.convert.lanl import to_sesame_table

        return to_sesame_table(loaded)
    msg = f"cannot evaluate a {type(loaded).__name__}: eostool evaluates SESAME-style and HM80 tables"
    raise FormatError(msg, path)


def build_eos(
    source: Source,
    *,
    gamma: float | None = None,
    c_v: float | None = None,
    precision: str | None = None,
) -> Any:
    """The evaluation core for a source, with ``source.info`` and ``source.path`` attached.

    ``gamma`` and ``c_v`` (J/K/kg) are options of the ideal gas; ``precision`` is "float32" (SWIFT's
    arithmetic, the default of tables) or "float64" (the default of Tillotson and the ideal gas).
    """
    info = source.info
    _check_options(info, gamma, c_v, precision)
    eos = _model(source, gamma, c_v, precision)
    eos.info = info
    eos.path = source.path
    return eos


def _check_options(info: MaterialInfo, gamma: float | None, c_v: float | None, precision: str | None) -> None:
    """Refuse options the material would silently ignore."""
    if precision is not None and precision not in PRECISIONS:
        msg = f"unknown precision {precision!r}: choose one of {', '.join(PRECISIONS)}"
        raise MaterialError(msg, argument="precision")
    if info.kind != materials.IDEAL_GAS and (gamma is not None or c_v is not None):
        msg = f"gamma and c_v are options of the ideal gas (idg_def); {info.name} takes neither"
        raise MaterialError(msg)


def _warn_on_parameters(path: Any, params: TillotsonParams) -> None:
    """One warning line when ``eostool validate`` would reject a parameter file's values (the same
    rules, :func:`eostool.eos.tillotson_rules.parameter_problems`): SWIFT computes with them anyway."""
    from eostool.eos.tillotson_rules import parameter_problems

    errors = [message for _, severity, message in parameter_problems(params) if severity == "error"]
    if errors:
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        warn(None, f"{path}: Tillotson parameters that `eostool validate` rejects: {errors[0]}{more}")


def _model(source: Source, gamma: float | None, c_v: float | None, precision: str | None) -> Any:
    info = source.info
    if info.kind == materials.IDEAL_GAS:
        from eostool.eos.ideal_gas import IdealGas

        return IdealGas(5.0 / 3.0 if gamma is None else gamma, c_v=c_v, precision=precision or "float64")
    if info.kind == materials.TILLOTSON:
        from eostool.eos.tillotson import PARAMS, Tillotson
        from eostool.formats.cache import model_arrays

        analytic = precision or "float64"
        if not info.user_file:
            return Tillotson(PARAMS[info.name], store=model_arrays(), precision=analytic)
        from eostool.formats.tillotson_params import read_tillotson_params

        params = read_tillotson_params(source.path)
        _warn_on_parameters(source.path, params)
        return Tillotson(params, store=model_arrays(), precision=analytic)
    precision = precision or DEFAULT_PRECISION
    table = source.table()
    if info.kind == materials.HM80:
        from eostool.eos.hm80 import HM80

        if not isinstance(table, HM80Table):
            msg = f"{info.name} needs an HM80 table; this file holds a SESAME-style (rho, T) table"
            raise FormatError(msg, source.path)
        return HM80(table, info.name, precision=precision)
    from eostool.eos.sesame import Sesame

    if not isinstance(table, SesameTable):
        msg = f"{info.name} needs a SESAME-style table; this file holds an HM80 (rho, u) table"
        raise FormatError(msg, source.path)
    return Sesame(table, precision=precision, store=_derived_store(source))


def _derived_store(source: Source) -> Any:
    """Where the table's search buckets are kept between runs: beside its cached copy."""
    if source.path is None or not Path(source.path).is_file():
        return None
    from eostool.formats.cache import derived_arrays

    return derived_arrays(source.path)
