"""Checks of a custom Tillotson parameter file (SWIFT materials Til_custom_0..9, IDs 190-199).

Two checks, with line numbers:

- ``tillotson-read``: the file as SWIFT v2026.04's ``set_Til_custom`` (``tillotson.h``) reads it,
  through the one grammar eostool reads it with (:func:`eostool.formats.tillotson_params.
  scan_tillotson_params`): 5 skipped lines, then 4 ``fscanf`` calls taking 5, 5, 4 and 4 numbers.
  Where fscanf stops, SWIFT aborts ("Failed to read the Tillotson EoS file"). Values beyond float32
  (SWIFT reads them into floats) and lines SWIFT never reads are reported too.
- ``tillotson-physics``: what the parameters must be for SWIFT's formulas to make sense: rho_0 > 0,
  A > 0, B > 0, u_0 > 0, u_iv < u_cv, 0 <= eta_zero <= eta_min <= 1, P_min >= 0, C_V > 0, finite
  values, rho_cold_min < rho_cold_max, 0 < rho_min < rho_max; and a warning where the cold-curve
  range is not SWIFT's 100..1e5 kg/m^3 (``set_Til_u_cold`` integrates on those nodes whatever the
  file says, and ``compute_fast_u_cold`` then looks them up as if on the file's range).
"""

from __future__ import annotations

import math
import re

import numpy as np

from eostool.formats.tillotson_params import FIELDS, HEADER_LINES, Scan, scan_tillotson_params
from eostool.validate.findings import Finding

READ = "tillotson-read"
PHYSICS = "tillotson-physics"
#: The format name the validation reports for a parameter file (the registry's).
FORMAT = "tillotson_params"
#: SWIFT's cold-curve nodes (tillotson.h set_Til_u_cold: rho_min = 100.f, rho_max = 100000.f).
COLD_NODES = (100.0, 1.0e5)
_NUMBER_START = re.compile(rb"\s*[+-]?(?:\d|\.\d)")
_FLOAT32_MAX = float(np.finfo(np.float32).max)


def looks_like_params(data: bytes) -> bool:
    """Whether a file is meant as a Tillotson parameter file: a short file whose sixth line starts
    with a number after five lines that do not (SWIFT's tables have 11 or 12 header lines)."""
    lines = data[:8192].split(b"\n")
    if len(lines) < HEADER_LINES + 1 or not _NUMBER_START.match(lines[HEADER_LINES]):
        return False
    if any(_NUMBER_START.match(line) and not line.strip().startswith(b"#") for line in lines[:HEADER_LINES]):
        return False
    numbers = sum(len(line.split()) for line in lines[HEADER_LINES:] if _NUMBER_START.match(line))
    return numbers < 3 * len(FIELDS)


def check_params(data: bytes) -> tuple[list[Finding], Scan]:
    """The findings of both checks for a parameter file's bytes, and what SWIFT read from it."""
    scan = scan_tillotson_params(data.decode("latin-1"))
    findings = _read_findings(scan)
    if scan.error is None:
        findings += _physics_findings(scan)
    return findings, scan


def _read_findings(scan: Scan) -> list[Finding]:
    if scan.error is not None:
        message, line = scan.error
        return [Finding(READ, "error", message + ': SWIFT stops with "Failed to read the Tillotson EoS file"',
                        line=line, swift_fails=True)]  # fmt: skip
    found = []
    for (name, _), value, line in zip(FIELDS, scan.values, scan.lines, strict=True):
        if math.isfinite(value) and abs(value) > _FLOAT32_MAX:
            found.append(Finding(READ, "error", f"{name} = {value:g} is beyond float32, which SWIFT "
                                 "reads it into: it becomes inf", line=line))  # fmt: skip
    if scan.ignored:
        lines = "line" if scan.ignored == 1 else "lines"
        found.append(Finding(READ, "info", f"{scan.ignored} more {lines} after the 18th number: SWIFT never "
                             "reads them", line=scan.lines[-1]))  # fmt: skip
    return found


def _physics_findings(scan: Scan) -> list[Finding]:
    v = dict(zip((name for name, _ in FIELDS), scan.values, strict=True))
    line = dict(zip((name for name, _ in FIELDS), scan.lines, strict=True))
    rules = [
        ("rho_0", v["rho_0"] > 0, "rho_0 must be > 0 (eta = rho / rho_0)"),
        ("A", v["A"] > 0, "A must be > 0 (the bulk modulus; c^2 is floored at A / rho_0)"),
        ("B", v["B"] > 0, "B must be > 0"),
        ("u_0", v["u_0"] > 0, "u_0 must be > 0 (w = u / (u_0 eta^2) + 1)"),
        (
            "u_cv",
            v["u_iv"] < v["u_cv"],
            "u_iv must be less than u_cv (the hybrid state divides by u_cv - u_iv)",
        ),
        ("eta_zero", 0 <= v["eta_zero"] <= v["eta_min"] <= 1, "need 0 <= eta_zero <= eta_min <= 1"),
        ("P_min", v["P_min"] >= 0, "P_min must be >= 0 (SWIFT floors P at it)"),
        ("C_V", v["C_V"] > 0, "C_V must be > 0 (T = (u - u_cold) / C_V)"),
        (
            "rho_cold_max",
            v["rho_cold_min"] < v["rho_cold_max"],
            "rho_cold_min must be less than rho_cold_max",
        ),
        ("rho_min", v["rho_min"] > 0, "rho_min must be > 0 (the rho(P, T) bisection starts there)"),
        ("rho_max", v["rho_min"] < v["rho_max"], "rho_min must be less than rho_max"),
    ]
    found = [
        Finding(PHYSICS, "error", f"{name} = {v[name]:g}: value is not finite", line=line[name])
        for name in v
        if not math.isfinite(v[name])
    ]
    for name, ok, message in rules:
        if not ok and all(math.isfinite(x) for x in v.values()):
            found.append(
                Finding(PHYSICS, "error", f"{message}; found {_values(v, name, message)}", line=line[name])
            )
    if (v["rho_cold_min"], v["rho_cold_max"]) != COLD_NODES:
        message = (
            f"rho_cold_min, rho_cold_max = {v['rho_cold_min']:g}, {v['rho_cold_max']:g}: SWIFT integrates "
            "the cold curve on 100..1e5 kg/m^3 whatever they say and looks it up as if on this range, so T "
            "is off unless they are 100 and 1e5"
        )
        found.append(Finding(PHYSICS, "warning", message, line=line["rho_cold_min"]))
    return found


def _values(v: dict[str, float], name: str, message: str) -> str:
    named = [key for key in v if re.search(rf"\b{re.escape(key)}\b", message)] or [name]
    return ", ".join(f"{key} = {v[key]:g}" for key in named)
