"""Convert EoS tables between formats, one file or a batch in worker processes: the library behind
``eostool convert``.

The conversions that make sense: SESAME-style (rho, T) tables between SWIFT text, HDF5 and LANL SESAME
(from LANL and Stewart files through ``LanlFile.to_sesame_table``, to LANL through
``from_sesame_table``; LANL -> LANL keeps every table), HM80 tables between HM80 text and HDF5, and a
SESAME-style table resampled onto an HM80 (ln rho, ln u) grid for a named HM80 material. An HM80 table
cannot become a (rho, T) table: it has no temperature axis. Every output is written under a temporary
name and renamed into place, and an existing one is replaced only with ``force``. Units stay SI (kg/m^3,
K, J/kg, Pa, m/s, J/K/kg). docs/formats.md says what each conversion keeps and loses.

In a batch (no explicit output), an input already in the target format is skipped (LANL -> LANL
converts only with a material ID, which selects that material), and when two inputs map to one output
the first wins and the others are skipped.
"""

from __future__ import annotations

import contextlib
import glob
import itertools
import logging
import re
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from eostool import materials
from eostool.convert.tabulate import resample_to_hm80, tabulate_hm80, tabulate_rho_T, uniform_log_grid
from eostool.eos.base import EoS
from eostool.errors import EosToolError, OutputExistsError, UnsupportedError
from eostool.files import GZIP_MAGIC
from eostool.formats.registry import detect, read_table, table_files_in, write_table
from eostool.model import HM80Table, SesameTable

log = logging.getLogger("eostool.convert")

#: Output format chosen by the table's kind: SWIFT text for (rho, T) tables, HM80 text for HM80 ones.
TEXT = "text"
WRITABLE_FORMATS = ("swift", "hm80", "hdf5", "lanl")
SUFFIX_FORMATS = {".h5": "hdf5", ".hdf5": "hdf5", ".ses": "lanl", ".txt": TEXT}
#: The SWIFT HM80 materials: an HM80 output stands in for one of them (it fixes the sound-speed rule).
HM80_MATERIALS = ("HM80_HHe", "HM80_ice", "HM80_rock")
OUTPUT_SUFFIXES = {"swift": ".txt", "hm80": ".txt", TEXT: ".txt", "hdf5": ".h5", "lanl": ".ses"}
_INPUT_SUFFIXES = (".txt", ".h5", ".hdf5", ".ses", ".dat")

#: Outcome states: planned ("convert"), then "converted", "skipped" or "failed".
CONVERT, CONVERTED, SKIPPED, FAILED = "convert", "converted", "skipped", "failed"

GridSpec = tuple[float, float, int]


@dataclass(frozen=True)
class ConvertOptions:
    """What to convert to and how; picklable, so that worker processes get the same options.

    ``to`` is a writable format or ``"text"`` (SWIFT or HM80 text by the table's kind).
    ``material_id`` selects a material of a multi-material LANL file, or numbers the material of a
    LANL output. ``rho_grid`` (kg/m^3) and ``u_grid`` (J/kg) are ``(min, max, n)`` of the uniform
    (ln rho, ln u) grid a SESAME-style table is resampled onto for ``to="hm80"``; a missing one spans the
    table. ``hm80_material`` (HM80_HHe, HM80_ice, HM80_rock) names an HM80 output's ``# Material``
    line; ``version_date`` (YYYYMMDD) overrides an HM80 output's.
    """

    to: str
    material_id: int | None = None
    rho_grid: GridSpec | None = None
    u_grid: GridSpec | None = None
    hm80_material: str | None = None
    version_date: int | None = None
    force: bool = False


@dataclass
class Outcome:
    """One input's conversion: planned, then converted, skipped or failed, with the reason."""

    source: Path
    output: Path | None
    status: str
    reason: str = ""
    source_format: str | None = None
    target_format: str | None = None
    warnings: list[str] = field(default_factory=list)

    def describe(self) -> str:
        """One line for a plan or a summary: ``IN (swift) -> OUT (hdf5)`` or ``IN: reason``."""
        if self.status in (CONVERT, CONVERTED):
            src = f" ({self.source_format})" if self.source_format else ""
            dst = f" ({self.target_format})" if self.target_format else ""
            return f"{self.source}{src} -> {self.output}{dst}"
        return f"{self.source}: {self.reason}"


# --- formats and names ----------------------------------------------------------------------------
def format_from_suffix(path: str | Path) -> str:
    """The output format a file name asks for: .h5/.hdf5 -> hdf5, .ses -> lanl, .txt -> text.

    A trailing ``.gz`` is looked through (``iron.txt.gz`` -> text): ``write_table`` gzips such a file.
    """
    name = Path(path).name
    if name.lower().endswith(".gz"):
        name = name[:-3]
    suffix = Path(name).suffix.lower()
    if suffix in SUFFIX_FORMATS:
        return SUFFIX_FORMATS[suffix]
    known = ", ".join(f"{s} ({f})" for s, f in SUFFIX_FORMATS.items())
    msg = f"cannot tell the output format from {Path(path).name!r}: give --to, or use {known} (+ .gz)"
    raise UnsupportedError(msg)


def target_format(to: str | None, output: str | Path | None) -> str:
    """The format to write: ``to`` if given (checked), else the one ``output``'s suffix names."""
    if to is not None:
        if to not in (*WRITABLE_FORMATS, TEXT):
            msg = f"eostool cannot write {to!r}; it writes {', '.join(WRITABLE_FORMATS)}"
            raise UnsupportedError(msg)
        return to
    if output is None:
        raise UnsupportedError("give the output format with --to (or an output file with -o)")
    return format_from_suffix(output)


def output_name(source: str | Path, to: str, source_format: str | None = None) -> str:
    """The file name an input converts to: its stem (without .gz and a table suffix) + the format's.

    A SESAME-style table resampled to HM80 gets ``_hm80`` added, so it does not collide with its source.
    """
    name = Path(source).name
    if name.lower().endswith(".gz"):
        name = name[:-3]
    stem = Path(name).stem if Path(name).suffix.lower() in _INPUT_SUFFIXES else name
    if to == "hm80" and source_format not in (None, "hm80", "hdf5"):
        stem += "_hm80"
    return stem + OUTPUT_SUFFIXES[to]


# --- one file -------------------------------------------------------------------------------------
def read_source(path: str | Path) -> tuple[Any, str]:
    """Read an input table in whatever format it is in (every material of a LANL file); return it and
    the format's name."""
    path = Path(path)
    spec = detect(path)
    return read_table(path, spec.name), spec.name


def _is_lanl_file(obj: Any) -> bool:
    return callable(getattr(obj, "to_sesame_table", None))


def _dropped_lanl_tables(lanl_file: Any, material_id: int | None) -> list[str]:
    """Notes on the LANL tables a SESAME-style table does not carry (all but 201 and 301)."""
    dropped = getattr(lanl_file, "dropped_tables", None)
    tables = sorted({int(t) for t in dropped(material_id)}) if callable(dropped) else []
    if not tables:
        return []
    listed = ", ".join(str(t) for t in tables)
    return [
        f"LANL tables {listed} are dropped: a SESAME-style table keeps only 301 (and 201 in "
        "its provenance, which an HDF5 output keeps); convert to lanl to keep them"
    ]


def _dropped_ext_arrays(lanl_file: Any) -> list[str]:
    """Notes on the arrays of a Stewart EXT table, which a LANL SESAME output has no table for."""
    held = sorted({q for m in getattr(lanl_file, "materials", {}).values() for q in m.extra})
    if not held:
        return []
    return [
        f"the EXT table's {', '.join(held)} are dropped: LANL SESAME has no standard table for them "
        "(convert to swift or hdf5 to use s and c_s)"
    ]


def default_lanl_material_id(table: SesameTable, given: int | None = None) -> int:
    """The LANL material ID for a SESAME-style table: ``given``, else one the table records (its LANL
    origin, or a SESAME number in its name such as 2140), else its SWIFT material ID."""
    if given is not None:
        return int(given)
    for key in ("material_id", "lanl_material_id"):
        value = str(table.meta.get(key, "")).strip()
        if value.isdigit():
            return int(value)
    candidates = [table.material or "", table.meta.get("source_file", "")]
    info = None
    with contextlib.suppress(EosToolError):
        info = materials.lookup(table.material) if table.material else None
    if info is not None and info.table_file:
        candidates.insert(0, info.table_file)
    for text in candidates:
        match = re.search(r"_(\d{4,6})(?:\.|$)", str(text))
        if match:
            return int(match.group(1))
    if info is not None:
        return info.id
    msg = "cannot tell which LANL material ID to write; give --material-id"
    raise UnsupportedError(msg)


def coerce(obj: Any, to: str, options: ConvertOptions) -> tuple[Any, str, list[str]]:
    """Bring what a reader returned to the table type ``to`` writes.

    Returns the table, the concrete format (``text`` resolved to swift or hm80) and notes for the user
    (dropped LANL tables, a resampling). A conversion that makes no sense is an UnsupportedError that
    says why.
    """
    notes: list[str] = []
    if _is_lanl_file(obj):
        if to == "lanl":
            if options.material_id is not None and hasattr(obj, "select"):
                others = [m for m in getattr(obj, "material_ids", []) if m != options.material_id]
                obj = obj.select(options.material_id)
                if others:
                    notes.append(
                        f"only material {options.material_id} is written; the input also holds "
                        f"{', '.join(map(str, others))}"
                    )
            notes += _dropped_ext_arrays(obj)
            return obj, "lanl", notes
        extra = {} if options.version_date is None else {"version_date": options.version_date}
        table = obj.to_sesame_table(options.material_id, **extra)
        notes += _dropped_lanl_tables(obj, options.material_id)
        obj = table
    if isinstance(obj, HM80Table):
        if to in ("hm80", "hdf5", TEXT):
            if options.rho_grid or options.u_grid:
                notes.append("the grid options are ignored: the input is already an HM80 table")
            return _relabel_hm80(obj, options, notes), ("hm80" if to == TEXT else to), notes
        msg = (
            f"cannot convert an HM80 table to {to}: an HM80 table is on (rho, u) with no "
            "temperature axis, and a SESAME-style table needs (rho, T); use --to hm80 or --to text "
            "(HM80 text), or --to hdf5"
        )
        raise UnsupportedError(msg)
    if isinstance(obj, SesameTable):
        if to in ("swift", "hdf5", TEXT):
            return obj, ("swift" if to == TEXT else to), notes
        if to == "hm80":
            return _resample(obj, options), "hm80", notes
        if to == "lanl":
            from eostool.convert.lanl import from_sesame_table

            material_id = default_lanl_material_id(obj, options.material_id)
            return from_sesame_table(obj, material_id), "lanl", notes
    msg = f"eostool cannot convert a {type(obj).__name__} to {to}"
    raise UnsupportedError(msg)


def hm80_material_needed(doing: str) -> str:
    """The message for an HM80 output that names no HM80 material; ``doing`` says what makes it."""
    return (
        f"{doing} needs the SWIFT HM80 material the table stands in for (its # Material line fixes "
        "the sound-speed rule; without it neither SWIFT nor eostool can use the table): give "
        f"--hm80-material {'|'.join(HM80_MATERIALS)}"
    )


def hm80_material_of(name: str | None) -> str | None:
    """``name`` if it is one of the SWIFT HM80 materials (by name or ID), else None."""
    if not name:
        return None
    info = None
    with contextlib.suppress(EosToolError):
        info = materials.lookup(name)
    return info.name if info is not None and info.kind == materials.HM80 else None


def _relabel_hm80(table: HM80Table, options: ConvertOptions, notes: list[str]) -> HM80Table:
    """The HM80 table standing in for ``options.hm80_material`` (its # Material line), when given:
    the way to mend a table whose material line names no HM80 material."""
    if options.hm80_material is None:
        return table
    chosen = hm80_material_of(options.hm80_material)
    if chosen is None:
        raise UnsupportedError(hm80_material_needed(f"relabelling an HM80 table as {options.hm80_material}"))
    if chosen == table.material:
        return table
    if table.material is not None:
        notes.append(f"the HM80 table of {table.material} now stands in for {chosen} (its # Material line)")
    header = (f"# Material {chosen}", *table.header[1:]) if table.header else ()
    return replace(table, header=header, material=chosen)


def _resample(table: SesameTable, options: ConvertOptions) -> HM80Table:
    if hm80_material_of(options.hm80_material) is None:
        raise UnsupportedError(hm80_material_needed("resampling a SESAME-style table onto an HM80 grid"))
    log_rho = uniform_log_grid(*options.rho_grid) if options.rho_grid else None
    log_u = uniform_log_grid(*options.u_grid) if options.u_grid else None
    return resample_to_hm80(
        table, log_rho, log_u, material=options.hm80_material, version_date=options.version_date
    )


def convert_file(source: str | Path, output: str | Path, options: ConvertOptions) -> Outcome:
    """Convert one file; errors propagate (EosToolError subclasses), warnings go to the log."""
    source, output = Path(source), Path(output)
    if output.exists() and not options.force:
        msg = f"{output} exists; use --force to overwrite it"
        raise OutputExistsError(msg)
    obj, source_format = read_source(source)
    table, fmt, notes = coerce(obj, options.to, options)
    write_table(table, output, fmt, force=options.force)
    for note in notes:
        log.warning("%s", note)
    return Outcome(source, output, CONVERTED, source_format=source_format, target_format=fmt)


def write_converted(table: Any, output: str | Path, options: ConvertOptions) -> Outcome:
    """Write an in-memory table (e.g. a tabulation) in ``options.to``, coercing it as files are."""
    output = Path(output)
    converted, fmt, notes = coerce(table, options.to, options)
    write_table(converted, output, fmt, force=options.force)
    for note in notes:
        log.warning("%s", note)
    return Outcome(Path(table.material or "table"), output, CONVERTED, target_format=fmt)


def tabulate_material(
    eos: EoS,
    output: str | Path,
    options: ConvertOptions,
    *,
    rho_T: tuple[Sequence[float], Sequence[float]] | None = None,
    hm80_grid: tuple[GridSpec, GridSpec] | None = None,
    material: str | None = None,
    version_date: int | None = None,
) -> Outcome:
    """Tabulate ``eos`` and write the table in ``options.to``.

    ``rho_T`` = (rho nodes kg/m^3, T nodes K) makes a SESAME-style (rho, T) table (a SWIFT custom
    table); ``hm80_grid`` = ((rho min, max, n), (u min, max, n)) in kg/m^3 and J/kg makes an HM80 table
    on the uniform (ln rho, ln u) grid between them, for the SWIFT HM80 material
    ``options.hm80_material`` (or ``eos``'s own, when it is one; else an UnsupportedError). (rho, T)
    nodes are rounded to the 9 significant digits SWIFT text keeps, and HM80 grid ends to the 7 HM80
    text keeps, so that a file's nodes are the nodes that were evaluated.
    """
    if (rho_T is None) == (hm80_grid is None):
        raise UnsupportedError("give either a (rho, T) grid or an HM80 (rho, u) grid")
    if hm80_grid is not None:
        # an HM80 material tabulated again keeps its own name; anything else must be given one
        chosen = hm80_material_of(options.hm80_material or material or eos.name)
        if chosen is None:
            raise UnsupportedError(hm80_material_needed(f"tabulating {material or eos.name} on an HM80 grid"))
        options = replace(options, hm80_material=chosen)
    if rho_T is not None:
        table = tabulate_rho_T(
            eos, round_grid(rho_T[0]), round_grid(rho_T[1]), material, version_date=version_date
        )
    else:
        rho_spec, u_spec = hm80_grid  # type: ignore[misc]
        table = tabulate_hm80(
            eos,
            uniform_log_grid(*rho_spec),
            uniform_log_grid(*u_spec),
            material=options.hm80_material or material,
            version_date=version_date,
            source=material or eos.name,
        )
    return write_converted(table, output, options)


def round_grid(values: Sequence[float], digits: int = 9) -> list[float]:
    """Grid values rounded to ``digits`` significant digits (the 9 of SWIFT's ``%.8e``)."""
    rounded = [float(f"{float(v):.{digits - 1}e}") for v in values]
    if any(b <= a for a, b in itertools.pairwise(rounded)):
        msg = f"the grid is too fine to keep its nodes distinct in {digits} significant digits"
        raise UnsupportedError(msg)
    return rounded


# --- batches --------------------------------------------------------------------------------------
def expand_inputs(patterns: Iterable[str | Path]) -> tuple[list[Path], list[Outcome]]:
    """Files named by ``patterns``: paths, globs, and directories (the table files directly in them).

    Returns the files (in order, each once) and a failed Outcome for each pattern that names nothing.
    """
    files: list[Path] = []
    missing: list[Outcome] = []
    for pattern in patterns:
        text = str(pattern)
        path = Path(text)
        if path.is_dir():
            found = table_files_in(path)
            if not found:
                missing.append(Outcome(path, None, FAILED, "no table files in this directory"))
            files += found
        elif path.exists():
            files.append(path)
        elif glob.has_magic(text):
            found = sorted(Path(p) for p in glob.glob(text) if Path(p).is_file())
            if not found:
                missing.append(Outcome(path, None, FAILED, "no file matches this pattern"))
            files += found
        else:
            missing.append(Outcome(path, None, FAILED, "no such file"))
    unique = list(dict.fromkeys(files))
    return unique, missing


def plan_batch(
    inputs: Iterable[str | Path],
    options: ConvertOptions,
    *,
    out_dir: str | Path | None = None,
    output: str | Path | None = None,
) -> list[Outcome]:
    """What a conversion would do, per input: ``convert`` (with the output), ``skipped`` or ``failed``.

    ``output`` names the output of a single input (an existing one is a failure without ``force``);
    else each goes to ``out_dir`` (default: beside its input) under :func:`output_name`, and an input
    already in the target format is skipped (see :func:`already_in_format`), as is an existing output
    without ``force``, and an input whose output an earlier input already claims (the first wins).
    Nothing is read beyond each file's first bytes.
    """
    files, plan = expand_inputs(inputs)
    if output is not None and len(files) + len(plan) != 1:
        raise UnsupportedError("-o names the output of one input; use --out-dir for several")
    claimed: dict[Path, Path] = {}
    for source in files:
        try:
            source_format = detect(source).name
        except EosToolError as err:
            plan.append(Outcome(source, None, FAILED, _reason(err, source)))
            continue
        if output is not None:
            dest = Path(output)
        else:
            base = Path(out_dir) if out_dir is not None else source.parent
            dest = base / output_name(source, options.to, source_format)
        shown = options.to
        if shown == TEXT:  # an HDF5 file may hold either kind; it is read only when converted
            shown = {"hm80": "hm80", "hdf5": TEXT}.get(source_format, "swift")
        item = Outcome(source, dest, CONVERT, source_format=source_format, target_format=shown)
        plan.append(item)
        problem = _planned_failure(source_format, options)
        if problem:
            item.status, item.reason = FAILED, problem
        elif _same_file(dest, source):
            item.status, item.reason = FAILED, "the output would overwrite the input; use --out-dir"
        elif output is not None:
            if dest.exists() and not options.force:
                item.status, item.reason = FAILED, f"{dest} exists; use --force to overwrite it"
        elif already_in_format(source, source_format, options):
            item.status = SKIPPED
            item.reason = f"already in {_format_label(source_format, options.to)} format"
        elif dest.resolve() in claimed:
            item.status = SKIPPED
            item.reason = f"{claimed[dest.resolve()]} converts to {dest} already (the first input wins)"
        else:
            claimed[dest.resolve()] = source
            if dest.exists() and not options.force:
                item.status, item.reason = SKIPPED, f"{dest} exists; use --force to overwrite it"
    return plan


def already_in_format(source: str | Path, source_format: str, options: ConvertOptions) -> bool:
    """Whether converting ``source`` (in ``source_format``) to ``options.to`` would only copy it.

    True when the formats match (``text`` matches SWIFT and HM80 text) and the file is not
    gzip-compressed (a batch output never is, so a gzipped input is worth decompressing). LANL -> LANL
    is a conversion only with ``options.material_id``: it then writes just that material.
    """
    same = source_format == options.to or (options.to == TEXT and source_format in ("swift", "hm80"))
    if not same or (source_format == "lanl" and options.material_id is not None):
        return False
    try:
        with Path(source).open("rb") as stream:
            return stream.read(2) != GZIP_MAGIC
    except OSError:
        return False


def _format_label(source_format: str, to: str) -> str:
    return {
        "swift": "SWIFT SESAME-style text",
        "hm80": "HM80 text",
        "hdf5": "HDF5",
        "lanl": "LANL SESAME",
    }.get(source_format, to)


def _planned_failure(source_format: str, options: ConvertOptions) -> str:
    """Why a conversion is bound to fail, when the input's format alone says so ("" otherwise)."""
    resamples = options.to == "hm80" and source_format in ("swift", "lanl", "stewart")
    if resamples and hm80_material_of(options.hm80_material) is None:
        return hm80_material_needed("resampling a SESAME-style table onto an HM80 grid")
    return ""


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve()
    except OSError:
        return False


def _reason(err: BaseException, source: Path) -> str:
    text = str(err) or type(err).__name__
    if not isinstance(err, EosToolError | OSError):
        text = f"unexpected {type(err).__name__}: {text}"
    return text if str(source) in text else f"{source}: {text}"


class _Collect(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


@contextlib.contextmanager
def _captured_warnings() -> Iterator[list[str]]:
    """Collect the eostool logger's warnings instead of printing them, so the caller can name the file."""
    root = logging.getLogger("eostool")
    saved = (root.handlers[:], root.propagate, root.level)
    collect = _Collect()
    root.handlers[:] = [collect]
    root.propagate = False
    if root.level == logging.NOTSET or root.level > logging.WARNING:
        root.setLevel(logging.WARNING)
    try:
        yield collect.messages
    finally:
        root.handlers[:], root.propagate = saved[0], saved[1]
        root.setLevel(saved[2])


def run_one(item: Outcome, options: ConvertOptions) -> Outcome:
    """Carry out one planned conversion, never raising: a failure becomes a ``failed`` Outcome."""
    if item.status != CONVERT or item.output is None:
        return item
    done = replace(item, warnings=[])
    with _captured_warnings() as warnings:
        try:
            result = convert_file(item.source, item.output, options)
            done.status, done.target_format = CONVERTED, result.target_format
        except OutputExistsError as err:
            done.status, done.reason = SKIPPED, str(err)
        except Exception as err:  # a batch goes on past any bad file
            done.status, done.reason = FAILED, _reason(err, item.source)
    done.warnings = list(warnings)
    return done


def run_batch(
    plan: Sequence[Outcome],
    options: ConvertOptions,
    *,
    jobs: int = 1,
    on_result: Callable[[Outcome], None] | None = None,
) -> list[Outcome]:
    """Carry out a plan with ``jobs`` worker processes (1: in this process); results in plan order.

    ``on_result`` is called with each finished Outcome as it completes (for a progress bar).
    """
    results: list[Outcome | None] = list(plan)
    todo = [i for i, item in enumerate(plan) if item.status == CONVERT]
    if jobs <= 1 or len(todo) <= 1:
        for i in todo:
            results[i] = run_one(plan[i], options)
            if on_result is not None:
                on_result(results[i])
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, len(todo))) as pool:
            futures = {pool.submit(run_one, plan[i], options): i for i in todo}
            for future in as_completed(futures):
                i = futures[future]
                try:
                    results[i] = future.result()
                except Exception as err:  # a dead worker fails its file only
                    results[i] = replace(plan[i], status=FAILED, reason=_reason(err, plan[i].source))
                if on_result is not None:
                    on_result(results[i])
    return [r for r in results if r is not None]


def summarise(outcomes: Sequence[Outcome], *, dry_run: bool = False) -> tuple[str, list[str]]:
    """The summary line (``converted 3, skipped 1, failed 1``) and one line per skip or failure."""
    counts = {CONVERTED: 0, SKIPPED: 0, FAILED: 0}
    for item in outcomes:
        key = CONVERTED if item.status in (CONVERT, CONVERTED) else item.status
        counts[key] = counts.get(key, 0) + 1
    verb = "would convert" if dry_run else "converted"
    skip = "would skip" if dry_run else "skipped"
    fail = "would fail" if dry_run else "failed"
    line = f"{verb} {counts[CONVERTED]}, {skip} {counts[SKIPPED]}, {fail} {counts[FAILED]}"
    details = []
    for item in outcomes:
        if item.status in (SKIPPED, FAILED):
            reason = item.reason if str(item.source) in item.reason else f"{item.source}: {item.reason}"
            details.append(f"{item.status}: {reason}")
    return line, details
