"""Helpers of ``eostool query``: options into library arguments, and misuse into usage errors.

Kept apart from the command so that it stays a parse-call-render function; the library below knows
no flags, so every flag name in a message is chosen here.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import click
import numpy as np

from eostool.bulk.dispatch import MaterialSet
from eostool.eos.inverse import pair_of
from eostool.errors import EosToolError
from eostool.files import check_output
from eostool.query import check_domain

#: The inputs a query takes, as option names (``--rho``, ``--u``, ``--T``, ``--P``, ``--s``).
INPUTS = ("rho", "u", "T", "P", "s")

#: Output formats of each mode.
POINT_FORMATS = ("table", "csv", "json", "parquet", "h5", "npz", "npy")
SNAPSHOT_FORMATS = ("hdf5", "csv", "npy", "parquet")


def values_callback(ctx: click.Context, param: click.Parameter, text: str | None) -> np.ndarray | None:
    """``--rho 1,2,3`` into an array; bad lists are usage errors naming the flag."""
    if text is None:
        return None
    try:
        values = parse_values(text, param.name)
        check_domain(param.name, values, where=f"--{param.name}")
    except ValueError as err:
        raise click.BadParameter(str(err).split(": ", 1)[-1], ctx=ctx, param=param) from None
    return values


def parse_values(text: str, name: str) -> np.ndarray:
    """A comma-separated list of numbers and ranges as a float array: ``1000,2000``, ``1e3``,
    ``3000:5000:5`` (5 values from 3000 to 5000, linearly spaced) or ``log:1e3:1e5:3`` (log-spaced).

    A range is ``convert --rho-grid``'s MIN:MAX:N; its spacing is linear unless ``log:`` (or ``lin:``)
    says otherwise (``convert``'s tables default to log spacing, a query's ranges to linear: the
    range is read as written). Raises ValueError with a message that names the option and the item.
    """
    items = [item.strip() for item in text.split(",")]
    if not text.strip() or any(not item for item in items):
        msg = f"--{name} needs numbers or MIN:MAX:N ranges separated by commas, got {text!r}"
        raise ValueError(msg)
    values: list[float] = []
    for item in items:
        if ":" in item:
            from eostool.convert.tabulate import GridError, parse_grid  # (a range only: 40 ms of imports)

            spacing, _, grid = (
                item.partition(":") if item.split(":")[0] in ("log", "lin") else ("lin", "", item)
            )
            try:
                values += parse_grid(grid, spacing, name=f"--{name}").tolist()
            except GridError as err:
                raise ValueError(str(err).replace("use spacing=lin", "drop the log: prefix")) from None
            continue
        try:
            values.append(float(item))
        except ValueError:
            msg = f"--{name}: {item!r} is not a number (nor a MIN:MAX:N range)"
            raise ValueError(msg) from None
    return np.asarray(values, dtype=np.float64)


def mode_of(material: str | None, o: dict[str, Any]) -> str:
    """``snapshot``, ``input`` or ``points``, after the checks of which options go together."""
    given = [m for m in ("snapshot", "input_path") if o[m] is not None]
    points = any(o[k] is not None for k in INPUTS)
    if len(given) > 1 or (given and points):
        raise click.UsageError("give one of --snapshot, --input, or two of --rho, --u, --T, --P, --s")
    if o["output"] is not None:
        check_output(o["output"], force=o["force"])  # before any work is done
    if o["scheduler"] and not o["snapshot"]:
        raise click.UsageError("--scheduler applies to --snapshot")
    if (o["jobs"] or 1) > 1 and not (o["snapshot"] or o["input_path"]):
        raise click.UsageError("-j applies to --snapshot and --input")
    if o["snapshot"] is not None:
        if o["fmt"] is not None and o["fmt"] not in SNAPSHOT_FORMATS:
            msg = f"snapshots write {', '.join(SNAPSHOT_FORMATS)}"
            raise click.BadParameter(msg, param_hint="--format")
        if o["output"] is None and not o.get("to_stdout"):
            raise click.UsageError(
                "--snapshot needs -o OUT.hdf5 (or .csv, .npy, .parquet; - for CSV on stdout)"
            )
        if o["output"] is None and o["fmt"] not in (None, "csv"):
            raise click.UsageError("standard output (-o -) takes --format csv; give -o OUT for the others")
        return "snapshot"
    for name in ("keep", "centre", "radius", "compare_pressures"):
        if o[name] not in (None, False):
            msg = f"--{name.replace('_', '-')} applies to --snapshot"
            raise click.UsageError(msg)
    if o["fmt"] == "hdf5":
        o["fmt"] = "h5"
    if o["input_path"] is not None:
        return "input"
    named = [k for k in INPUTS if o[k] is not None]
    if not named:
        raise click.UsageError(
            "give --rho with --u or --T (or another pair of --rho, --u, --T, --P, --s), "
            "or --input FILE, or --snapshot FILE"
        )
    if named == ["rho"] or {"rho", "u", "T"} <= set(named):
        raise click.UsageError("give exactly one of --u and --T")
    try:
        pair_of(named)
    except EosToolError:
        msg = (
            f"{' and '.join('--' + n for n in named)} do not make a pair: give --rho with one of --u, --T, "
            "--P, --s, or --P with one of --T, --u, --s"
        )
        raise click.UsageError(msg) from None
    if material is None:
        raise click.UsageError("give MATERIAL (a name, an ID or a table file)")
    return "points"


def material_set(material: str | None, o: dict[str, Any], mode: str) -> MaterialSet:
    """The materials of a query: MATERIAL (or a file and --material) and ``--table [ID=]FILE``."""
    tables: dict[str, str] = {}
    plain: list[Path] = []
    for item in o["tables"]:
        key, sep, path = item.partition("=")
        if not sep:
            plain.append(Path(item))
            continue
        tables[key.strip()] = path
    for path in [*plain, *map(Path, tables.values())]:
        if not path.is_file():
            msg = f"{path}: {'not a regular file' if path.exists() else 'no such file'}"
            raise click.BadParameter(msg, param_hint="--table")
    if len(plain) > 1 or (plain and material is None):
        raise click.BadParameter(
            "a FILE without ID= is MATERIAL's table: give MATERIAL and one FILE", param_hint="--table"
        )
    if plain and o["material_name"] is not None:
        raise click.UsageError("--material names the material of MATERIAL's file; use one of them")
    default = material
    if o["material_name"] is not None:
        if material is None:
            raise click.UsageError("--material names the material of MATERIAL's file; give MATERIAL")
        default = o["material_name"]
        plain = [Path(material)]
    if default is not None and plain:
        tables[str(default).strip()] = str(plain[0])
    if mode == "snapshot" and default is not None:
        raise click.UsageError(
            "a snapshot names each particle's material; give --table ID=FILE, not MATERIAL"
        )
    data_dir = None if o["data_dir"] is None else str(o["data_dir"])
    return MaterialSet(default, tables, data_dir, o["precision"], o["gamma"], o["c_v"])


def chosen_quantities(text: str | None) -> list[str] | None:
    return [q.strip() for q in text.split(",")] if text else None


def snapshot_options(o: dict[str, Any]) -> dict[str, Any]:
    """The keyword arguments of ``query_snapshot`` from the options."""
    keys = {
        "fmt": "fmt",
        "force": "force",
        "chunk_rows": "chunk_rows",
        "scheduler": "scheduler",
        "with_phase": "with_phase",
        "release_to": "release_to",
        "scheduler_timeout": "scheduler_timeout",
    }
    options = {name: o[key] for name, key in keys.items()}
    if o["jobs"] is not None:  # what -j asks for (the default, one worker, is the file's own chunking)
        check_in_flight(o["jobs"], o["chunk_rows"])
    keep = [] if o["keep"] is None else [n.strip() for n in o["keep"].split(",") if n.strip()]
    if "all" in keep and len(keep) > 1:
        raise click.BadParameter("give all alone, or dataset names", param_hint="--keep")
    centre = parse_centre(o["centre"])
    options |= {"keep": keep, "radius": o["radius"], "centre": centre}
    options |= {
        "compare_pressures": o["compare_pressures"],
        "stream": stdout() if o["output"] is None else None,
    }
    return options | {"jobs": o["jobs"] or 1, "progress": not is_quiet()}


def parse_centre(text: str | None) -> Any:
    """``--centre X,Y,Z`` as three floats, ``com`` as itself, None as None."""
    if text is None or text.strip().lower() == "com":
        return None if text is None else "com"
    try:
        values = parse_values(text, "centre")
    except ValueError as err:
        raise click.BadParameter(str(err).split(": ", 1)[-1], param_hint="--centre") from None
    if values.size != 3:
        msg = f"expected X,Y,Z or com, got {text!r}"
        raise click.BadParameter(msg, param_hint="--centre")
    return tuple(values.tolist())


def report_equilibrium(rows: list[dict[str, Any]] | None) -> None:
    """The equilibrium check, one line per material, on stderr."""
    if not rows:
        return
    click.echo("SWIFT's pressures against the file's, (P - P_file)/|P_file|:", err=True)
    for row in rows:
        extra = f", {row['unusable']} without a usable pair" if row["unusable"] else ""
        click.echo(
            f"  {row['material']} ({row['id']}): median {100 * row['median']:+.2f} %, largest "
            f"{100 * row['largest']:+.2f} % ({row['particles']} particles{extra})",
            err=True,
        )


#: What one row costs while it is evaluated and waits to be written: its inputs, ID and material, the
#: four outputs and the flags (float64 and int64), about twice over.
BYTES_IN_FLIGHT = 128


def check_in_flight(jobs: int, chunk_rows: int) -> None:
    """Refuse ``-j`` x ``--chunk-size`` when the chunks in flight (two per worker) would need more than
    EOSTOOL_MAX_BYTES, before any is read."""
    from eostool.files import check_allocation

    check_allocation(
        2 * jobs * chunk_rows,
        BYTES_IN_FLIGHT,
        f"-j {jobs} x --chunk-size {chunk_rows} (2 chunks a worker)",
        items="rows",
    )


def points_options(o: dict[str, Any], to_stdout: bool = False) -> dict[str, Any]:
    """The keyword arguments of ``query_file`` (or, with ``to_stdout``, ``query_arrays``)."""
    options = {"fmt": o["fmt"], "force": o["force"], "quantities": chosen_quantities(o["quantities"])}
    options["with_flags"] = o["with_flags"]
    options["with_phase"], options["release_to"] = o["with_phase"], o["release_to"]
    if to_stdout:
        options["stream"] = stdout()
    else:
        options["chunk_rows"] = o["chunk_rows"]
        options["threads"] = o["jobs"] or default_threads()
        if o["jobs"] is not None:
            check_in_flight(o["jobs"], o["chunk_rows"])
    return options


def default_threads() -> int:
    """Threads of ``query --input`` by default: the cores this process may use, at most 4."""
    import os

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(4, cores or 1))


def point_arrays(o: dict[str, Any], materials: MaterialSet) -> dict[str, np.ndarray]:
    """The two inputs given (rho with u or T, or any other pair), paired or, with --grid, every
    combination; the --quantities are checked against MATERIAL first."""
    first, second = pair_of([k for k in INPUTS if o[k] is not None])
    a, b = o[first], o[second]
    check_quantities(materials.eos(materials.default), (first, second), chosen_quantities(o["quantities"]))
    if o["grid"]:
        from eostool.files import check_allocation

        check_allocation(a.size * b.size, 256, f"the grid of {first} and {second}")
        a, b = (v.ravel() for v in np.meshgrid(a, b, indexing="ij"))
    elif a.size != b.size and 1 not in (a.size, b.size):
        msg = (
            f"--{first} has {a.size} values and --{second} has {b.size}; give lists of one "
            "length, a single value, or --grid"
        )
        raise click.UsageError(msg)
    a, b = np.broadcast_arrays(a, b)
    return {first: np.ascontiguousarray(a), second: np.ascontiguousarray(b)}


def check_quantities(eos: Any, pair: tuple[str, str], chosen: list[str] | None) -> None:
    """--quantities that ``eos`` does not give from ``pair`` are a usage error listing what it gives."""
    from eostool.bulk.dispatch import available_from

    available = available_from(eos, *pair)
    chosen = [q for q in chosen or () if q not in pair]  # the inputs are columns already
    if chosen and any(q not in available for q in chosen):
        msg = (
            f"{', '.join(q for q in chosen if q not in available)}: {eos.name} gives "
            f"{', '.join(available) or 'nothing'} from ({', '.join(pair)})"
        )
        raise click.BadParameter(msg, param_hint="--quantities")


def warn_non_finite(points: int, total: int, float32: bool) -> None:
    """One warning when any output is inf or NaN: far extrapolation, or beyond float32's range."""
    if not points:
        return
    hint = "far outside the table, or values beyond float32's range"
    if float32:
        hint += " (SWIFT computes in float32 too; --precision float64 shows the double-precision values)"
    logging.getLogger("eostool").warning("%d of %d points give inf or nan: %s", points, total, hint)


def report(rows: int, output: Path | None, what: str = "point") -> None:
    if output is not None:
        click.echo(f"wrote {rows} {what}{'' if rows == 1 else 's'} to {output}", err=True)


def stdout() -> Any:
    """Standard output as it is now (CliRunner replaces it)."""
    import sys

    return sys.stdout


def is_quiet() -> bool:
    from eostool.cli.options import is_quiet as quiet

    ctx = click.get_current_context(silent=True)
    return ctx is None or quiet(ctx)


def warn_table_non_finite(materials: MaterialSet) -> None:
    """One warning when the default material's table holds inf or NaN, naming the file and where."""
    from eostool.query import table_non_finite

    if materials.default is None:
        return
    eos = materials.eos(materials.default)
    where = table_non_finite(eos)
    if where is not None:
        source = getattr(getattr(eos, "table", None), "meta", {}).get("source", eos.name)
        logging.getLogger("eostool").warning("%s: the table has non-finite values: %s", source, where)
