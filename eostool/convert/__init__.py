"""Conversions between table formats: one file (:mod:`.core`) or a batch (:mod:`.batch`), tabulation of
analytic materials (:mod:`.tabulate`), and the LANL/Stewart <-> SWIFT conversions (:mod:`.lanl`).
Units stay SI (kg/m^3, K, J/kg, Pa, m/s, J/K/kg)."""

from eostool.convert.batch import expand_inputs, plan_batch, run_batch, run_one, summarise
from eostool.convert.core import (
    CONVERT,
    CONVERTED,
    FAILED,
    OUTPUT_SUFFIXES,
    SKIPPED,
    TEXT,
    WRITABLE_FORMATS,
    ConvertOptions,
    GridSpec,
    Outcome,
    Tabulation,
    coerce,
    convert_file,
    output_name,
    tabulate_material,
    tabulate_named,
    target_format,
    targets_of,
    write_converted,
)

__all__ = [
    "CONVERT",
    "CONVERTED",
    "FAILED",
    "OUTPUT_SUFFIXES",
    "SKIPPED",
    "TEXT",
    "WRITABLE_FORMATS",
    "ConvertOptions",
    "GridSpec",
    "Outcome",
    "Tabulation",
    "coerce",
    "convert_file",
    "expand_inputs",
    "output_name",
    "plan_batch",
    "run_batch",
    "run_one",
    "summarise",
    "tabulate_material",
    "tabulate_named",
    "target_format",
    "targets_of",
    "write_converted",
]
