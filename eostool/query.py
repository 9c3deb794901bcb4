"""Evaluate a material at many points and render the results: the library behind ``eostool query``.

Inputs are SI: rho (kg/m^3) with either u (J/kg) or T (K). Outputs are SI too: P (Pa), c (m/s),
T (K), u (J/kg), s (J/K/kg).
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from eostool.eos.base import EoS, Flag
from eostool.errors import EosToolError, FormatError, InputError

UNITS = {"rho": "kg/m^3", "u": "J/kg", "T": "K", "P": "Pa", "c": "m/s", "s": "J/K/kg"}
UNITS |= {"u_p": "m/s", "U_s": "m/s"}  # particle and shock velocities of eostool.shock curves
UNITS.update(rho_ref="kg/m^3", rho_sph="kg/m^3")  # the inputs of rho(P, u): density_points
NAMES = {
    "rho": "density",
    "u": "specific internal energy",
    "T": "temperature",
    "P": "pressure",
    "c": "sound speed",
    "s": "specific entropy",
    "rho_ref": "reference density",
    "rho_sph": "fall-back density",
}


@dataclass
class QueryResult:
    """Input columns, then output columns, all 1-D arrays of one length; ``flags`` as Flag ints.

    ``inputs`` holds the two evaluated inputs (rho and u or T) as float arrays; ``extra`` holds other
    columns of an input file as text, carried through to the output unchanged; ``order`` is the order
    of the input columns (extra ones included) as the input file had them.
    """

    material: str
    inputs: dict[str, NDArray[np.float64]]
    outputs: dict[str, NDArray[np.float64]]
    flags: NDArray[np.int64] | None = None
    extra: dict[str, list[str]] = field(default_factory=dict)
    order: list[str] | None = None

    def __len__(self) -> int:
        return len(next(iter(self.inputs.values())))

    @property
    def second(self) -> str:
        """The input paired with rho: ``u`` or ``T``."""
        return "u" if "u" in self.inputs else "T"

    def input_names(self) -> list[str]:
        """The input column names in output order."""
        names = [*self.extra, *self.inputs]
        if self.order and sorted(self.order) == sorted(names):
            return list(self.order)
        return names

    def flag_names(self) -> list[str]:
        """Each point's flags as ``|``-joined names (empty when none)."""
        assert self.flags is not None
        return [Flag.describe(f, self.second) for f in self.flags.tolist()]


def evaluate_points(
    eos: EoS,
    rho: NDArray[np.float64],
    *,
    u: NDArray[np.float64] | None = None,
    T: NDArray[np.float64] | None = None,
    quantities: Sequence[str] | None = None,
    with_flags: bool = False,
) -> QueryResult:
    """Evaluate ``eos`` at the points (rho, u) or (rho, T) (1-D arrays of one length)."""
    if (u is None) == (T is None):
        raise InputError("give exactly one of u and T")
    second, values = ("u", u) if u is not None else ("T", T)
    available = eos.quantities_rho_u if second == "u" else eos.quantities_rho_T
    if not available:
        msg = f"{eos.name} provides no look-ups from (rho, {second})"
        raise EosToolError(msg)
    chosen = tuple(quantities) if quantities else available
    unknown = [q for q in chosen if q not in available]
    if unknown:
        msg = (
            f"{eos.name} does not provide {', '.join(unknown)} from (rho, {second}); "
            f"it provides {', '.join(available)}"
        )
        raise EosToolError(msg)
    kwargs = {"u": values} if second == "u" else {"T": values}
    outputs = {
        k: np.asarray(v, dtype=np.float64) for k, v in eos.evaluate(rho, quantities=chosen, **kwargs).items()
    }
    flags = None
    if with_flags:
        flags = np.asarray(
            eos.flags(rho, values) if second == "u" else eos.flags_rho_T(rho, values), dtype=np.int64
        )
    return QueryResult(eos.name, {"rho": rho, second: values}, outputs, flags)


def parse_values(text: str, name: str) -> NDArray[np.float64]:
    """A comma-separated list of numbers (``1000,2000`` or ``1e3``) as a float array.

    Raises ValueError with a message that names the option and the offending item.
    """
    items = [item.strip() for item in text.split(",")]
    if not text.strip() or any(not item for item in items):
        msg = f"--{name} needs numbers separated by commas, got {text!r}"
        raise ValueError(msg)
    values = []
    for item in items:
        try:
            values.append(float(item))
        except ValueError:
            msg = f"--{name}: {item!r} is not a number"
            raise ValueError(msg) from None
    return np.asarray(values, dtype=np.float64)


def check_domain(name: str, values: NDArray[np.float64], where: str = "") -> None:
    """Reject NaN/inf, negative values, and a non-positive density, with a message naming ``name``."""
    prefix = where or f"--{name}"
    bad = ~np.isfinite(values)
    if bad.any():
        msg = f"{prefix}: {name} must be finite, got {values[bad][0]}"
        raise ValueError(msg)
    if name in ("rho", "rho_ref") and (values <= 0).any():
        msg = f"{prefix}: density must be positive (kg/m^3), got {values[values <= 0][0]:g}"
        raise ValueError(msg)
    if (values < 0).any():
        msg = (
            f"{prefix}: {NAMES.get(name, name)} must not be negative ({UNITS[name]}), "
            f"got {values[values < 0][0]:g}"
        )
        raise ValueError(msg)


def read_points_csv(
    path: str | Path,
) -> tuple[dict[str, NDArray[np.float64]], dict[str, list[str]], list[str]]:
    """Read a CSV of points with a header naming ``rho`` and ``u``, or ``rho`` and ``T``.

    Returns the two numeric columns, every other column as text, and the header's column order.
    Errors name the file and line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as err:
        msg = f"cannot read points file: {err.strerror or err}"
        raise FormatError(msg, path) from err
    rows = list(csv.reader(io.StringIO(text)))
    while rows and not any(cell.strip() for cell in rows[-1]):
        rows.pop()
    if not rows:
        msg = "empty points file; expected a header row naming rho and u (or rho and T)"
        raise FormatError(msg, path, 1)
    header = [cell.strip() for cell in rows[0]]
    if "rho" not in header or (("u" in header) == ("T" in header)):
        msg = f"header must name columns rho and u, or rho and T; found {', '.join(header) or 'none'}"
        raise FormatError(msg, path, 1)
    repeated = sorted({h for h in header if header.count(h) > 1})
    if repeated:
        msg = f"the header names column {', '.join(repeated)} more than once"
        raise FormatError(msg, path, 1)
    if len(rows) == 1:
        raise FormatError("no points after the header row", path, 2)
    for line_no, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            msg = f"expected {len(header)} columns as in the header, found {len(row)}"
            raise FormatError(msg, path, line_no)
    columns = dict(zip(header, (list(c) for c in zip(*rows[1:], strict=True)), strict=True))
    second = "u" if "u" in header else "T"
    numeric = {name: _numeric_column(name, columns.pop(name), path) for name in ("rho", second)}
    return numeric, columns, header


def _numeric_column(name: str, cells: list[str], path: Path) -> NDArray[np.float64]:
    """A column of a points file as floats; the first bad cell is an error naming its line."""
    try:
        values = np.asarray(cells, dtype=np.float64)
    except ValueError:
        for i, cell in enumerate(cells):
            try:
                float(cell)
            except ValueError:
                msg = f"column {name}: {cell.strip()!r} is not a number"
                raise FormatError(msg, path, i + 2) from None
        raise
    try:
        check_domain(name, values, where=f"column {name}")
    except ValueError as err:
        bad = ~np.isfinite(values) | (values < 0) | ((values <= 0) if name == "rho" else False)
        raise FormatError(str(err), path, int(np.flatnonzero(bad)[0]) + 2) from None
    return values


def _text_columns(result: QueryResult, number: Callable[[float], str]) -> list[tuple[str, list[str]]]:
    """(name, cells) for every column: inputs in input order, outputs, then flags when asked for."""
    cols = []
    for name in result.input_names():
        if name in result.extra:
            cols.append((name, result.extra[name]))
        else:
            cols.append((name, [number(x) for x in result.inputs[name].tolist()]))
    cols += [(k, [number(x) for x in v.tolist()]) for k, v in result.outputs.items()]
    if result.flags is not None:
        cols.append(("flags", result.flag_names()))
    return cols


def render_csv(result: QueryResult) -> str:
    """CSV: the input columns, then the outputs (P, c, T, s or P, u, s), then ``flags``; SI units and
    every digit of the float64 result."""
    cols = _text_columns(result, repr)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([name for name, _ in cols])
    writer.writerows(zip(*(values for _, values in cols), strict=True))
    return out.getvalue()


def render_json(result: QueryResult) -> str:
    """JSON: the material, the units and one object per point (null for NaN, flags as a list)."""

    def value(x: float) -> float | None:
        return x if math.isfinite(x) else None

    columns: dict[str, list[object]] = {}
    for name in result.input_names():
        columns[name] = (
            list(result.extra[name])
            if name in result.extra
            else [value(x) for x in result.inputs[name].tolist()]
        )
    columns.update({k: [value(x) for x in v.tolist()] for k, v in result.outputs.items()})
    if result.flags is not None:
        columns["flags"] = [names.split("|") if names else [] for names in result.flag_names()]
    points = [dict(zip(columns, row, strict=True)) for row in zip(*columns.values(), strict=True)]
    document = {
        "material": result.material,
        "units": {k: UNITS[k] for k in columns if k in UNITS},
        "points": points,
    }
    return json.dumps(document, indent=2) + "\n"


def render_table(result: QueryResult) -> str:
    """An aligned text table with units in the header; 9 significant digits."""
    cols = []
    for name, cells in _text_columns(result, lambda x: f"{x:.9g}"):
        if name in UNITS:
            name = f"{name} [{UNITS[name]}]"
        if name == "flags":
            cells = [c or "-" for c in cells]
        cols.append((name, cells))
    widths = [max(len(title), *(len(v) for v in values)) for title, values in cols]
    lines = ["  ".join(title.rjust(w) for (title, _), w in zip(cols, widths, strict=True))]
    for i in range(len(result)):
        lines.append("  ".join(values[i].rjust(w) for (_, values), w in zip(cols, widths, strict=True)))
    return "\n".join(lines) + "\n"


RENDERERS = {"table": render_table, "csv": render_csv, "json": render_json}


def density_points(
    eos: EoS,
    P: NDArray[np.float64],
    u: NDArray[np.float64],
    rho_ref: NDArray[np.float64],
    rho_sph: NDArray[np.float64] | None = None,
    *,
    with_flags: bool = False,
) -> QueryResult:
    """rho (kg/m^3) at the points (P in Pa, u in J/kg), searched from rho_ref (kg/m^3) as SWIFT's
    gas_density_from_pressure_and_internal_energy does; rho_sph (kg/m^3, default NaN) where SWIFT
    returns it. 1-D arrays of one length; flags say which edge rule decided each point."""
    inputs = {"P": P, "u": u, "rho_ref": rho_ref}
    fallback = np.full(P.shape, np.nan) if rho_sph is None else rho_sph
    if rho_sph is not None:
        inputs["rho_sph"] = rho_sph
    rho = np.asarray(eos.density_from_pressure_internal_energy(P, u, rho_ref, fallback), dtype=np.float64)
    flags = None
    if with_flags:
        flags = np.asarray(eos.density_flags_from_pressure_internal_energy(P, u, rho_ref), dtype=np.int64)
    return QueryResult(eos.name, inputs, {"rho": rho}, flags)
