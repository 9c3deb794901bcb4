"""Validation of EoS table files, the way SWIFT will read them (v2026.04 or an older release) and the
way a physicist would.

>>> from eostool.validate import validate_file
>>> report = validate_file("SESAME_iron_2140.txt")            # doctest: +SKIP
>>> report.status, report.swift_loads, report.material_id     # doctest: +SKIP
('warning', True, 300)

Every check, its ID and what it means are in ``docs/validation.md``; :data:`CHECKS` lists them.
:func:`run_validation` does what the command line does (settings from :func:`load_settings`,
baselines from :mod:`eostool.validate.baseline`).
"""

from eostool.validate.core import (
    chosen_checks,
    exit_status,
    expand_paths,
    validate_file,
    validate_files,
)
from eostool.validate.findings import (
    CHECKS,
    DEFAULT_THRESHOLDS,
    GROUPS,
    SWIFT_VERSION,
    CheckInfo,
    FileReport,
    Finding,
)
from eostool.validate.releases import RELEASES, SwiftRelease, swift_release
from eostool.validate.report import FORMATS, render

__all__ = [
    "CHECKS",
    "DEFAULT_THRESHOLDS",
    "FORMATS",
    "GROUPS",
    "RELEASES",
    "SWIFT_VERSION",
    "CheckInfo",
    "FileReport",
    "Finding",
    "Settings",
    "SwiftRelease",
    "ValidationRun",
    "apply_baseline",
    "chosen_checks",
    "exit_status",
    "expand_paths",
    "load_settings",
    "render",
    "run_validation",
    "swift_release",
    "validate_file",
    "validate_files",
    "write_baseline",
]


def __getattr__(name: str):  # the CI layer loads lazily: config imports tomllib, run the fetch code
    if name in ("Settings", "load_settings"):
        from eostool.validate import config

        return getattr(config, name)
    if name in ("ValidationRun", "run_validation"):
        from eostool.validate import run

        return getattr(run, name)
    if name in ("apply_baseline", "write_baseline"):
        from eostool.validate import baseline

        return getattr(baseline, name)
    msg = f"module {__name__!r} has no attribute {name!r}"
    raise AttributeError(msg)
