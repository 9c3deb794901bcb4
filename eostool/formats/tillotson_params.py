"""SWIFT's parameter file for custom Tillotson materials (IDs 190-199).

Layout, as SWIFT's ``set_Til_custom`` reads it (SWIFT v2026.04 ``tillotson.h``; its ``skip_lines``
is in ``sesame.h``): five header lines that are skipped whatever they say, then 18 numbers
in SI units, conventionally four lines of them::

    rho_0 (kg/m^3)  a  b  A (Pa)  B (Pa)
    u_0 (J/kg)  u_iv (J/kg)  u_cv (J/kg)  alpha  beta
    eta_min  eta_zero  P_min (Pa)  C_V (J/K/kg)
    rho_cold_min (kg/m^3)  rho_cold_max (kg/m^3)  rho_min (kg/m^3)  rho_max (kg/m^3)

SWIFT reads the numbers with ``fscanf``, so line breaks between them do not matter and anything
after the 18th is ignored; eostool reads them the same way but is stricter about each token (a
whole decimal number, finite) and about values that make the EoS unusable, and names the line.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from eostool.errors import EosToolError, FormatError
from eostool.files import atomic_path, read_bytes
from eostool.model import TillotsonParams

HEADER_LINES = 5

#: (field, unit) in file order.
FIELDS: tuple[tuple[str, str], ...] = (
    ("rho_0", "kg/m^3"),
    ("a", "-"),
    ("b", "-"),
    ("A", "Pa"),
    ("B", "Pa"),
    ("u_0", "J/kg"),
    ("u_iv", "J/kg"),
    ("u_cv", "J/kg"),
    ("alpha", "-"),
    ("beta", "-"),
    ("eta_min", "-"),
    ("eta_zero", "-"),
    ("P_min", "Pa"),
    ("C_V", "J/K/kg"),
    ("rho_cold_min", "kg/m^3"),
    ("rho_cold_max", "kg/m^3"),
    ("rho_min", "kg/m^3"),
    ("rho_max", "kg/m^3"),
)
#: Numbers on each conventional line (5, 5, 4, 4).
LINE_GROUPS = (5, 5, 4, 4)

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_C_SPACE = re.compile(r"[ \t\n\v\f\r]+")  # what C's isspace() skips between numbers


def _describe(index: int) -> str:
    name, unit = FIELDS[index]
    return name if unit == "-" else f"{name} ({unit})"


def read_tillotson_params(path: str | Path) -> TillotsonParams:
    """Read a SWIFT custom-Tillotson parameter file into :class:`TillotsonParams` (SI units).

    Raises :class:`FormatError` naming the file and line for a missing header, a token that is not
    a number, too few numbers, or values that make the EoS unusable (rho_0, u_0 or C_V <= 0,
    u_cv <= u_iv, rho_cold_max <= rho_cold_min, rho_min <= 0 or rho_max <= rho_min).
    """
    path = Path(path)
    text = read_bytes(path).decode("latin-1")
    lines = text.split("\n")  # SWIFT's skip_line stops at '\n' only
    if len(lines) <= HEADER_LINES:
        complete = text.count("\n")
        msg = (
            f"expected {HEADER_LINES} header lines and then {len(FIELDS)} numbers, "
            f"but the file ends after line {complete}"
            if text
            else "empty file"
        )
        raise FormatError(msg, path, complete or None)
    values: list[float] = []
    where: list[int] = []
    last_line = HEADER_LINES + 1
    for number, line in enumerate(lines[HEADER_LINES:], start=HEADER_LINES + 1):
        for token in _C_SPACE.split(line):
            if not token:
                continue
            if len(values) == len(FIELDS):
                break
            expected = _describe(len(values))
            if not _NUMBER.fullmatch(token):
                msg = f"expected a number for {expected}, found {token!r}"
                raise FormatError(msg, path, number)
            value = float(token)
            if not math.isfinite(value):
                msg = f"{expected} must be finite, found {token!r}"
                raise FormatError(msg, path, number)
            values.append(value)
            where.append(number)
        if _C_SPACE.sub("", line):
            last_line = number
        if len(values) == len(FIELDS):
            break
    if len(values) < len(FIELDS):
        layout = " / ".join(" ".join(name for name, _ in _groups()[i]) for i in range(4))
        msg = (
            f"expected {len(FIELDS)} numbers after the {HEADER_LINES} header lines "
            f"({layout}), found {len(values)}: {_describe(len(values))} is missing"
        )
        raise FormatError(msg, path, last_line)
    params = TillotsonParams(*values, name=path.stem)
    _check_usable(params, path, dict(zip((f for f, _ in FIELDS), where, strict=True)))
    return params


def _groups() -> list[tuple[tuple[str, str], ...]]:
    groups, start = [], 0
    for size in LINE_GROUPS:
        groups.append(FIELDS[start : start + size])
        start += size
    return groups


def _check_usable(p: TillotsonParams, path: Path, line_of: dict[str, int]) -> None:
    problems = (
        ("rho_0", p.rho_0 > 0, "rho_0 must be > 0"),
        ("u_0", p.u_0 > 0, "u_0 must be > 0"),
        ("C_V", p.C_V > 0, "C_V must be > 0"),
        ("u_cv", p.u_cv > p.u_iv, "u_cv must be greater than u_iv"),
        ("rho_cold_max", p.rho_cold_max > p.rho_cold_min, "rho_cold_max must be greater than rho_cold_min"),
        ("rho_min", p.rho_min > 0, "rho_min must be > 0"),
        ("rho_max", p.rho_max > p.rho_min, "rho_max must be greater than rho_min"),
    )
    for field, ok, message in problems:
        if not ok:
            raise FormatError(message, path, line_of[field])


def _format_number(value: float) -> str:
    """The shortest %g text that reads back (as a double) to exactly ``value``."""
    for digits in range(1, 18):
        text = f"{value:.{digits}g}"
        if float(text) == value:
            return text
    return repr(value)


def default_header(params: TillotsonParams) -> list[str]:
    """Five header lines that say what the file is and name the columns."""
    label = params.name or "custom Tillotson material"
    return [
        f"# Tillotson EoS parameters for SWIFT (custom Til material): {label}",
        "# SI units; SWIFT skips these 5 lines and reads the 18 numbers below",
        "# rho_0 (kg/m^3)  a (-)  b (-)  A (Pa)  B (Pa) / u_0 (J/kg)  u_iv (J/kg)  u_cv (J/kg)"
        "  alpha (-)  beta (-)",
        "# eta_min (-)  eta_zero (-)  P_min (Pa)  C_V (J/K/kg)",
        "# rho_cold_min (kg/m^3)  rho_cold_max (kg/m^3)  rho_min (kg/m^3)  rho_max (kg/m^3)",
    ]


def write_tillotson_params(
    params: TillotsonParams, path: str | Path, *, force: bool = False, header: list[str] | None = None
) -> Path:
    """Write ``params`` as a SWIFT custom-Tillotson parameter file (five header lines, then the
    numbers in SWIFT's four lines). Written to a temporary name and renamed into place; an
    existing file is replaced only with ``force``. Returns the path."""
    header = default_header(params) if header is None else list(header)
    if len(header) != HEADER_LINES or any("\n" in line or "\r" in line for line in header):
        msg = f"the header must be exactly {HEADER_LINES} lines without line breaks"
        raise EosToolError(msg)
    row = [getattr(params, name) for name, _ in FIELDS]
    body, start = [], 0
    for size in LINE_GROUPS:
        body.append(" ".join(_format_number(float(v)) for v in row[start : start + size]))
        start += size
    text = "\n".join([*header, *body]) + "\n"
    path = Path(path)
    with atomic_path(path, force=force) as tmp:
        tmp.write_text(text, encoding="latin-1")
    return path
