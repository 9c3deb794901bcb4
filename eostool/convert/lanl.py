"""Conversions between LANL / Stewart SESAME tables (:class:`LanlFile`) and SWIFT-style tables.

LANL -> SWIFT (:func:`to_sesame_table`) converts table 301 to SI (rho x1e3, P x1e9, u x1e6; EXT
entropy x1e6 and sound speed x1e-2) and fills what SWIFT needs and the source lacks:

- c: the EXT table's c_s when there is one, else the thermodynamic sound speed of the table itself
  (:func:`eostool.eos.thermo.thermodynamic_sound_speed`). SWIFT needs finite numbers, so grid
  points where c^2 <= 0 or (du/dT)_rho <= 0 (NaN there) are filled: by default with the value at
  the nearest valid temperature node of the same density (then the nearest valid density node of
  the same temperature); ``c_fill="floor"`` uses 1e-3 x the smallest valid c instead, as SWIFT's
  own ``c_tiny`` does.
- s: the EXT table's S when there is one, else s = (u - A)/T from the free energy A when the table
  has an A that is not all zero (points at T <= 0 take the value at the nearest T > 0 of the same
  density), else s = 0 with a warning.

The 12 header lines say where the table came from and what was derived; ``meta`` says the same in
more detail. ``version_date`` defaults to the date of the conversion (YYYYMMDD); SWIFT checks it
only for its own published tables, and a converted table is a custom one (900-909).

SWIFT -> LANL (:func:`from_sesame_table`) writes table 301 with A = u - T s (omitted when s is all
zero) and a table 201 whose normal density and bulk modulus are derived from the isotherm nearest
298 K (0 where P never rises through zero there); mean Z, mean A and the exchange coefficient are 0
unless given. The sound speed has no place in table 301 and is dropped, as is s when it is all zero
(no A is written then), and the SWIFT header lines and version_date; a warning on the ``eostool``
logger and a 101 comment say so.
"""

from __future__ import annotations

import datetime
import logging

import numpy as np

from eostool import materials
from eostool.errors import FormatError, MaterialError, UnsupportedError, warn
from eostool.formats.lanl import (
    END_CARD,
    FloatArray,
    LanlFile,
    LanlMaterial,
    LanlRecord,
    encode_grid_table,
)
from eostool.formats.swift import header_with_notes
from eostool.model import SesameTable, today_version_date

LOG = logging.getLogger("eostool")

RHO_TO_SI = 1.0e3  # g/cm^3 -> kg/m^3
P_TO_SI = 1.0e9  # GPa -> Pa
E_TO_SI = 1.0e6  # MJ/kg -> J/kg, and MJ/K/kg -> J/K/kg
C_TO_SI = 1.0e-2  # cm/s -> m/s
T_REFERENCE = 298.0  # K, the isotherm on which from_sesame_table finds rho0 and the bulk modulus
C_FILLS = ("nearest", "floor")


def fill_invalid(values: FloatArray, valid: np.ndarray) -> tuple[FloatArray, int]:
    """Replace invalid entries of a (num_rho, num_T) array by the nearest valid entry along T at
    the same density, else along rho at the same temperature. Returns (filled, number filled).
    Entries with no valid neighbour on either line stay as they were."""
    out = np.array(values, dtype=np.float64)
    ok = np.array(valid, dtype=bool)
    n_bad = int((~ok).sum())
    for axis in (1, 0):
        if ok.all():
            break
        moved_out, moved_ok = np.moveaxis(out, axis, -1), np.moveaxis(ok, axis, -1)
        for line, line_ok in zip(moved_out, moved_ok, strict=True):
            good = np.flatnonzero(line_ok)
            if good.size == 0 or good.size == line.size:
                continue
            j = np.arange(line.size)
            pos = np.searchsorted(good, j)
            above = good[np.minimum(pos, good.size - 1)]
            below = good[np.maximum(pos - 1, 0)]
            nearest = np.where(np.abs(above - j) <= np.abs(j - below), above, below)
            line[~line_ok] = line[nearest[~line_ok]]
            line_ok[:] = True
    return out, n_bad - int((~ok).sum())


def _check_increasing(grid: FloatArray, what: str, lanl_file: LanlFile, line: int | None) -> None:
    steps = np.diff(grid)
    if (steps <= 0).any():
        i = int(np.flatnonzero(steps <= 0)[0])
        msg = (
            f"table 301 {what} grid is not strictly increasing "
            f"(node {i + 1} = {grid[i + 1]:g} after {grid[i]:g})"
        )
        raise FormatError(msg, lanl_file.path, line)


def _sound_speed(
    material: LanlMaterial, rho: FloatArray, T: FloatArray, P: FloatArray, u: FloatArray, c_fill: str
) -> tuple[FloatArray, str, str, bool]:
    """(c in m/s, a header note, a longer note for ``meta``, whether c was derived)."""
    if "c_s" in material.extra:
        note = "c from the EXT table's c_s (cm/s -> m/s)"
        return material.extra["c_s"] * C_TO_SI, note, note, False
    from eostool.eos.thermo import thermodynamic_sound_speed

    c = thermodynamic_sound_speed(rho, T, P, u)
    valid = np.isfinite(c)
    if not valid.any():
        msg = (
            f"material {material.material_id}: no grid point has c^2 > 0 and (du/dT)_rho > 0, "
            "so no sound speed can be derived from the table"
        )
        raise UnsupportedError(msg)
    n_bad = int((~valid).sum())
    if c_fill == "floor":
        c = np.where(valid, c, 1.0e-3 * float(c[valid].min()))
        rule, short = "1e-3 x the smallest valid c", "floor"
    else:
        c, _ = fill_invalid(c, valid)
        rule, short = "the nearest valid T node of the same rho, else rho node", "nearest"
    note = f"c derived from the table's P and u; {n_bad}/{c.size} points filled ({short})"
    long_note = (
        "c^2 = (dP/drho)_T + T (dP/dT)_rho^2 / (rho^2 (du/dT)_rho) from the table; "
        f"{n_bad} of {c.size} points with c^2 <= 0 or (du/dT)_rho <= 0 filled with {rule}"
    )
    if n_bad:
        LOG.info(
            "material %s: c^2 <= 0 or (du/dT)_rho <= 0 at %d of %d grid points; filled with %s",
            material.material_id,
            n_bad,
            c.size,
            rule,
        )
    return c, note, long_note, True


def _entropy(
    material: LanlMaterial,
    T: FloatArray,
    u: FloatArray,
    A: FloatArray | None,
    source: str,
    warnings: list[str] | None,
) -> tuple[FloatArray, str, bool]:
    """(s in J/K/kg, a note saying where it came from, whether it was derived)."""
    if "s" in material.extra:
        return material.extra["s"] * E_TO_SI, "s from the EXT table's S (MJ/K/kg -> J/K/kg)", False
    if A is not None and np.any(A != 0):
        from eostool.eos.thermo import entropy_from_free_energy

        s = entropy_from_free_energy(T, u, A * E_TO_SI)
        valid = np.isfinite(s)
        s, n_filled = fill_invalid(s, valid)
        s = np.where(np.isfinite(s), s, 0.0)
        return s, f"s = (u - A)/T from the free energy A; {n_filled} points at T <= 0 filled", True
    warn(
        warnings,
        f"{source}: material {material.material_id} has no free energy A in table 301; writing s = 0, "
        "which is not a real entropy",
    )
    return np.zeros_like(u), "s = 0: the table has no free energy A (not a real entropy)", True


def to_sesame_table(
    lanl_file: LanlFile,
    material_id: int | str | None = None,
    *,
    name: str | None = None,
    version_date: int | None = None,
    c_fill: str = "nearest",
    warnings: list[str] | None = None,
) -> SesameTable:
    """One material of a LANL or Stewart table as a SWIFT-style SesameTable in SI units.

    ``name`` goes on the ``# Material`` line (default ``LANL_<id>`` or ``Stewart_<id>``);
    ``version_date`` (YYYYMMDD) defaults to today; ``c_fill`` is "nearest" or "floor" (see the
    module docstring). rho in kg/m^3, T in K, u in J/kg, P in Pa, c in m/s, s in J/K/kg. Warnings
    go to ``warnings`` when given, else to the log.
    """
    if c_fill not in C_FILLS:
        msg = f"c_fill must be one of {', '.join(C_FILLS)}, not {c_fill!r}"
        raise UnsupportedError(msg)
    material = lanl_file.material(material_id)
    mat_id = material.material_id
    record = material.record(301)
    table = material.table_301()
    source = str(lanl_file.path) if lanl_file.path else "LANL table"
    if table is None or record is None:
        present = ", ".join(map(str, material.table_ids)) or "none"
        msg = f"{source}: material {mat_id} has no table 301 (tables present: {present})"
        raise UnsupportedError(msg)
    _check_increasing(table.rho, "density", lanl_file, record.line)
    _check_increasing(table.T, "temperature", lanl_file, record.line)
    rho = table.rho * RHO_TO_SI
    T = table.T.copy()
    u = table.E * E_TO_SI
    P = table.P * P_TO_SI
    c, c_note, c_long_note, c_derived = _sound_speed(material, rho, T, P, u, c_fill)
    s, s_note, s_derived = _entropy(material, T, u, table.A, source, warnings)

    kind = "Stewart" if lanl_file.source_format == "stewart" else "LANL"
    name = name or f"{kind}_{mat_id}"
    date_note = "given"
    if version_date is None:
        version_date, date_note = today_version_date(), "date of conversion"
    version_date = int(version_date)
    file_name = lanl_file.path.name if lanl_file.path else "memory"
    header = header_with_notes(
        name, [f"{kind} SESAME material {mat_id}, table 301 of {file_name}, in SI units", c_note, s_note]
    )
    known = materials.by_material_line(header[0])
    meta = _provenance(lanl_file, material, source, f"{version_date} ({date_note})")
    meta.update(c=c_long_note, s=s_note)
    meta["derived"] = ", ".join(q for q, d in (("c", c_derived), ("s", s_derived)) if d)
    return SesameTable(
        rho=rho,
        T=T,
        u=u,
        P=P,
        c=c,
        s=s,
        version_date=version_date,
        header=header,
        material=known.name if known else None,
        meta=meta,
    )


def _provenance(
    lanl_file: LanlFile, material: LanlMaterial, source: str, version_date: str
) -> dict[str, str]:
    """Where a converted table came from and what it left behind, for its ``meta``."""
    mat_id = material.material_id
    record = material.record(301)
    dropped = [f"table {t}" for t in lanl_file.dropped_tables(mat_id)]
    dropped += [f"EXT {q}" for q in ("c_v", "phase") if q in material.extra]
    meta = {
        "source": source,
        "source_format": lanl_file.source_format,
        "material_id": str(mat_id),
        "units": "from g/cm^3, K, GPa, MJ/kg (x1e3, x1, x1e9, x1e6) to kg/m^3, K, Pa, J/kg",
        "dropped": ", ".join(dropped),
        "version_date": version_date,
        "source_dates": f"created {record.created or '?'}, updated {record.updated or '?'}" if record else "",
    }
    t201 = material.table_201()
    if t201 is not None:
        meta["table_201"] = (
            f"Z = {t201.z_mean:g}, A = {t201.a_mean:g}, rho0 = {t201.rho0:g}, "
            f"bulk modulus = {t201.bulk_modulus:g}, "
            f"5th word = {t201.exchange_coefficient:g}"
        )
    if dropped:
        LOG.info(
            "%s: material %s: not carried into the SWIFT-style table: %s", source, mat_id, ", ".join(dropped)
        )
    return meta


def reference_state(
    rho: FloatArray, T: FloatArray, P: FloatArray, T_ref: float = T_REFERENCE
) -> tuple[float, float]:
    """(rho0, K0) on the isotherm nearest ``T_ref`` with T > 0: the highest density at which P
    rises through zero (linear between nodes), and the isothermal bulk modulus rho dP/drho there.

    Units follow the inputs (g/cm^3 and GPa give g/cm^3 and GPa); (0, 0) when P never rises
    through zero on that isotherm.
    """
    warm = np.flatnonzero(T > 0)
    if warm.size == 0 or rho.size < 2:
        return 0.0, 0.0
    j = int(warm[np.argmin(np.abs(T[warm] - T_ref))])
    p = P[:, j]
    rises = np.flatnonzero((p[:-1] <= 0) & (p[1:] > 0))
    if rises.size == 0:
        return 0.0, 0.0
    i = int(rises[-1])
    slope = (p[i + 1] - p[i]) / (rho[i + 1] - rho[i])
    rho0 = float(rho[i] - p[i] / slope)
    return rho0, float(rho0 * slope)


def _lanl_date(day: datetime.date) -> str:
    """A date as LANL's cards write it: mmddyy without a leading zero (2/24/81 -> 22481)."""
    return str(int(day.strftime("%m%d%y")))


def _lanl_material_id(table: SesameTable, material_id: int | str | None) -> int:
    """The LANL material ID to write: the one given, else the one the table's meta records."""
    if material_id is None:
        material_id = table.meta.get("material_id")
    if material_id is None:
        msg = (
            "a LANL SESAME file needs a material ID for this table; give one as material_id=ID, "
            "e.g. the SESAME number of the material"
        )
        raise UnsupportedError(msg, argument="material_id")
    try:
        return int(material_id)
    except (TypeError, ValueError) as err:
        msg = f"material ID must be an integer, got {material_id!r}"
        raise MaterialError(msg) from err


def _comment_101(table: SesameTable, source: str, notes: str) -> str:
    """The text of comment table 101 of a LANL file converted from a SWIFT-style table."""
    name = table.material or (
        table.header[0].removeprefix("# Material").strip() if table.header else "unknown"
    )
    return (
        f"material. {name} /source. converted by eostool from a SWIFT-style table"
        f"{' (' + source + ')' if source else ''} /notes. SI converted to g/cm3, K, GPa, "
        f"MJ/kg; the sound speed c is not stored; {notes} /"
    )


def from_sesame_table(
    table: SesameTable,
    material_id: int | str | None = None,
    *,
    z_mean: float = 0.0,
    a_mean: float = 0.0,
    exchange_coefficient: float = 0.0,
    rho0: float | None = None,
    bulk_modulus: float | None = None,
    day: datetime.date | None = None,
    warnings: list[str] | None = None,
) -> LanlFile:
    """A SWIFT-style SesameTable as a one-material LanlFile: comment 101, tables 201 and 301.

    ``material_id`` defaults to ``table.meta["material_id"]`` (set when the table came from a
    LANL file). ``rho0`` (g/cm^3) and ``bulk_modulus`` (GPa) default to :func:`reference_state`
    of the table; ``day`` (default today) dates the cards. c is not stored (301 has no place for it).
    """
    mat_id = _lanl_material_id(table, material_id)
    R = np.asarray(table.rho, dtype=np.float64) / RHO_TO_SI
    T = np.asarray(table.T, dtype=np.float64)
    P = np.asarray(table.P, dtype=np.float64) / P_TO_SI
    u = np.asarray(table.u, dtype=np.float64)
    s = np.asarray(table.s, dtype=np.float64)
    arrays = [P, u / E_TO_SI]
    has_entropy = bool(np.any(s != 0))
    if has_entropy:
        arrays.append((u - T[None, :] * s) / E_TO_SI)
    dropped = ["the sound speed c (table 301 has no place for it)"]
    if not has_entropy:
        dropped.append("the entropy s (all zero, so no free energy A = u - T s is written)")
    warn(
        warnings,
        f"SWIFT-style -> LANL: dropping {' and '.join(dropped)}; the header lines and version_date are "
        "not kept either",
    )
    derived_rho0, derived_k = reference_state(R, T, P)
    notes = []
    if rho0 is None or bulk_modulus is None:
        notes.append(
            f"rho0 and bulk modulus from the {T_REFERENCE:g} K isotherm (0 where P does not rise through 0)"
        )
    rho0 = derived_rho0 if rho0 is None else float(rho0)
    bulk_modulus = derived_k if bulk_modulus is None else float(bulk_modulus)
    source = table.meta.get("source", "")
    extras = "A = u - T s" if has_entropy else "no A (s was all zero)"
    extras += f"; table 201: Z and A {'given' if z_mean or a_mean else 'set to 0'}"
    comment = _comment_101(table, source, extras + (f"; {notes[0]}" if notes else ""))
    date = _lanl_date(day or datetime.date.today())
    common = {"kind": "r", "created": date, "updated": date, "version": "1"}
    records = [
        LanlRecord(mat_id, 101, text=comment, flag=0, tail="0", **common),
        LanlRecord(
            mat_id,
            201,
            words=np.array([z_mean, a_mean, rho0, bulk_modulus, exchange_coefficient], dtype=np.float64),
            **common,
        ),
        LanlRecord(mat_id, 301, words=encode_grid_table(R, T, arrays), **common),
    ]
    meta = {
        "source": source or "SWIFT-style table",
        "dropped": "c (sound speed)" + ("" if has_entropy else ", s (all zero)"),
        "rho0_bulk_modulus": "derived" if notes else "given",
    }
    material = LanlMaterial(mat_id, records=records, meta=meta)
    return LanlFile({mat_id: material}, path=None, source_format="lanl", end_card=END_CARD)
