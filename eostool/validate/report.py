"""Renderers of validation reports: text (for people), json, junit (CI dashboards), github (annotations).

Each renderer takes a list of :class:`~eostool.validate.findings.FileReport` and returns a string;
none of them knows about click or the terminal (the caller says whether to use colour).
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence

from eostool.model import HM80Table, SesameTable
from eostool.validate.findings import CHECKS, FORMAT_NAMES, SWIFT_VERSION, FileReport, Finding

FORMATS = ("text", "json", "junit", "github")
_COLOURS = {
    "error": "\033[1;31m",
    "warning": "\033[33m",
    "info": "\033[36m",
    "ok": "\033[32m",
    "bold": "\033[1m",
    "dim": "\033[2m",
}
_RESET = "\033[0m"
#: The title of the ::notice that carries a file's summary line in the github format.
SUMMARY_TITLE = "eostool validate summary"
_ANNOTATION_LEVEL = {"error": "error", "warning": "warning", "info": "notice"}


def render(
    reports: Sequence[FileReport],
    format: str = "text",
    *,
    color: bool = False,
    strict: bool = False,
    quiet: bool = False,
) -> str:
    """The reports in ``format`` (one of :data:`FORMATS`), ending with a newline."""
    if format == "text":
        return render_text(reports, color=color, strict=strict, quiet=quiet)
    if format == "json":
        return render_json(reports)
    if format == "junit":
        return render_junit(reports, strict=strict)
    if format == "github":
        return render_github(reports, quiet=quiet)
    msg = f"unknown report format {format!r}; choose from {', '.join(FORMATS)}"
    raise ValueError(msg)


def _paint(text: str, style: str, color: bool) -> str:
    return f"{_COLOURS[style]}{text}{_RESET}" if color else text


def describe(report: FileReport) -> str:
    """``SESAME-style text, SESAME_iron (ID 300), 101 x 23 (rho x T)``."""
    parts = [FORMAT_NAMES.get(report.format or "", "unrecognised format")]
    if report.material is not None:
        parts.append(f"{report.material} (ID {report.material_id})")
    elif report.format in ("swift", "hdf5", "lanl", "stewart") and report.table is not None:
        parts.append("custom material")
    table = report.table
    if isinstance(table, SesameTable):
        parts.append(f"{table.num_rho} x {table.num_T} (rho x T)")
    elif isinstance(table, HM80Table):
        parts.append(f"{table.num_rho} x {table.num_u} (rho x u)")
    return ", ".join(parts)


def _where(finding: Finding) -> str:
    """``line N: `` before a message, unless the message names line N itself."""
    if not finding.line or re.search(rf"\bline {finding.line}\b", finding.message):
        return ""
    return f"line {finding.line}: "


def _finding_line(finding: Finding, color: bool) -> str:
    where = _where(finding)
    severity = _paint(f"{finding.severity:<7}", finding.severity, color)
    return f"  {severity} {finding.check:<18} {where}{finding.message}"


def render_text(
    reports: Sequence[FileReport], *, color: bool = False, strict: bool = False, quiet: bool = False
) -> str:
    """One block per file (its findings, worst first, then the summary line), then a total.

    ``quiet`` leaves out warnings and info; ``strict`` counts warnings as failures in the total.
    """
    lines = []
    for report in reports:
        lines.append(_paint(f"{report.path}", "bold", color) + f"  ({describe(report)})")
        for finding in report.findings:
            if quiet and finding.severity != "error":
                continue
            lines.append(_finding_line(finding, color))
        status = _paint(report.status, report.status, color)
        sentence = report.status_sentence().removeprefix(report.status)
        lines.append(f"  => {report.swift_sentence()}; {status}{sentence}")
    failing = {"error", "warning"} if strict else {"error"}
    failed = sum(r.status in failing for r in reports)
    totals = {s: sum(r.status == s for r in reports) for s in ("error", "warning", "ok")}
    words = ", ".join(f"{n} {s}" for s, n in totals.items() if n)
    if len(reports) != 1:
        verdict = f"{failed} failed" if failed else "all passed"
        lines.append(
            f"{len(reports)} files checked: {words}; {verdict}"
            + (" (--strict: warnings fail)" if strict else "")
        )
    return "\n".join(lines) + "\n"


def render_json(reports: Sequence[FileReport]) -> str:
    """A JSON array with one object per file (schema: docs/validation.md)."""
    return json.dumps([r.to_dict() for r in reports], indent=2, allow_nan=False) + "\n"


def _finding_text(finding: Finding) -> str:
    where = _where(finding)
    return f"{finding.severity}: {where}{finding.message}"


def render_junit(reports: Sequence[FileReport], *, strict: bool = False) -> str:
    """JUnit XML: a test suite per file, a test case per check; errors (and, ``strict``, warnings)
    are failures, checks that did not run are skipped, other findings go to system-out."""
    failing = {"error", "warning"} if strict else {"error"}
    root = ET.Element("testsuites", name=f"eostool validate (SWIFT {SWIFT_VERSION})")
    total = {"tests": 0, "failures": 0, "skipped": 0}
    for report in reports:
        suite = ET.SubElement(root, "testsuite", name=str(report.path))
        props = ET.SubElement(suite, "properties")
        for key, value in (
            ("format", report.format),
            ("material", report.material),
            ("material_id", report.material_id),
            ("status", report.status),
            ("swift_loads", str(report.swift_loads).lower()),
            ("summary", report.summary()),
        ):
            ET.SubElement(props, "property", name=key, value="" if value is None else str(value))
        counts = {"tests": 0, "failures": 0, "skipped": 0}
        for check in CHECKS:
            counts["tests"] += 1
            case = ET.SubElement(
                suite, "testcase", name=check, classname=str(report.path), file=str(report.path)
            )
            found = [f for f in report.findings if f.check == check]
            failures = [f for f in found if f.severity in failing]
            status = report.checks.get(check, "run")
            if failures:
                counts["failures"] += 1
                first = failures[0]
                failure = ET.SubElement(case, "failure", message=first.message, type=first.severity)
                failure.text = "\n".join(_finding_text(f) for f in failures)
            elif status != "run" and not found:
                counts["skipped"] += 1
                ET.SubElement(case, "skipped", message=status)
            rest = [f for f in found if f not in failures]
            if rest:
                ET.SubElement(case, "system-out").text = "\n".join(_finding_text(f) for f in rest)
        suite.set("tests", str(counts["tests"]))
        suite.set("failures", str(counts["failures"]))
        suite.set("errors", "0")
        suite.set("skipped", str(counts["skipped"]))
        for key in total:
            total[key] += counts[key]
    for key, value in total.items():
        root.set(key, str(value))
    root.set("errors", "0")
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def _escape_data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_property(text: str) -> str:
    return _escape_data(text).replace(":", "%3A").replace(",", "%2C")


def _annotation(level: str, path: str, title: str, message: str, line: int | None = None) -> str:
    props = [f"file={_escape_property(path)}"]
    if line:
        props.append(f"line={line}")
    props.append(f"title={_escape_property(title)}")
    return f"::{level} {','.join(props)}::{_escape_data(message)}"


def render_github(reports: Sequence[FileReport], *, quiet: bool = False) -> str:
    """GitHub Actions workflow commands: an ``::error``, ``::warning`` or (info findings)
    ``::notice`` annotation per finding, then each file's summary line as a ``::notice``.

    ``quiet`` leaves out the info findings (not the summaries).
    """
    lines = []
    for report in reports:
        path = str(report.path)
        for finding in report.findings:
            if quiet and finding.severity == "info":
                continue
            title = f"eostool validate [{finding.check}]"
            level = _ANNOTATION_LEVEL[finding.severity]
            lines.append(_annotation(level, path, title, finding.message, finding.line))
        lines.append(_annotation("notice", path, SUMMARY_TITLE, report.summary()))
    return "\n".join(lines) + "\n"
