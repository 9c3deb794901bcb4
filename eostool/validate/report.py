"""Renderers of validation reports: text (for people), json, junit (CI dashboards), github
(annotations) and sarif (code scanning, :mod:`eostool.validate.sarif`).

Each renderer takes a list of :class:`~eostool.validate.findings.FileReport` and returns a string;
none of them knows about click or the terminal (the caller says whether to use colour).
"""

from __future__ import annotations

import json
import re
import textwrap
from collections.abc import Sequence

from eostool.model import HM80Table, SesameTable
from eostool.validate.findings import CHECKS, FORMAT_NAMES, FileReport, Finding, annotation_line

FORMATS = ("text", "json", "junit", "github", "sarif")
#: Where JUnit puts warnings: a failure, a skipped test case, or the test case's system-out.
JUNIT_WARNINGS = ("failure", "skipped", "output")
#: The widest line the text report writes (paths longer than this stay whole).
TEXT_WIDTH = 100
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
    verbose: bool = False,
    junit_warnings: str | None = None,
) -> str:
    """The reports in ``format`` (one of :data:`FORMATS`), ending with a newline.

    ``verbose`` adds each finding's full message to the text report; ``junit_warnings`` (one of
    :data:`JUNIT_WARNINGS`; default ``failure`` when ``strict``, else ``output``) says where JUnit
    puts warnings.
    """
    if format == "text":
        return render_text(reports, color=color, strict=strict, quiet=quiet, verbose=verbose)
    if format == "json":
        return render_json(reports)
    if format == "junit":
        return render_junit(reports, strict=strict, warnings=junit_warnings)
    if format == "github":
        return render_github(reports, quiet=quiet)
    if format == "sarif":
        from eostool.validate.sarif import render_sarif

        return render_sarif(reports)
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


def short_text(finding: Finding, width: int | None = None) -> str:
    """The finding's short form: its summary (or its message), after ``known:`` for a finding the
    baseline knows. Never cut: :func:`_finding_lines` wraps it (``width`` is accepted and unused,
    for callers of the old form)."""
    text = f"{_where(finding)}{finding.summary or finding.message}"
    return f"known: {text}" if finding.baseline == "known" else text


_LEAD = 2 + 7 + 1 + 18 + 1  # "  severity check-id " before the text of a finding


def _finding_lines(finding: Finding, color: bool, verbose: bool) -> list[str]:
    """The finding's short form after its severity and check ID, wrapped (never cut) to
    :data:`TEXT_WIDTH` with continuation lines under the text; ``verbose`` adds the message."""
    severity = _paint(f"{finding.severity:<7}", finding.severity, color)
    head = f"  {severity} {finding.check:<18} "
    wrapped = textwrap.wrap(
        printable(short_text(finding)), TEXT_WIDTH - _LEAD, break_long_words=False, break_on_hyphens=False
    ) or [""]
    lines = [head + wrapped[0]] + [" " * _LEAD + rest for rest in wrapped[1:]]
    if verbose:
        detail = printable(f"{_where(finding)}{finding.message}")
        if finding.baseline == "known":
            detail += f" (known from the baseline as {finding.stats.get('baseline_severity', '?')})"
        indent = " " * 6
        lines += textwrap.wrap(detail, TEXT_WIDTH, initial_indent=indent, subsequent_indent=indent)
    return lines


def _summary_lines(report: FileReport, color: bool) -> list[str]:
    status = _paint(report.status, report.status, color)
    rest = report.status_sentence().removeprefix(report.status)
    one = f"  => {report.swift_sentence()}; "
    if len(one) + len(report.status_sentence()) <= TEXT_WIDTH:
        return [one + status + rest]
    return [one.rstrip("; ").rstrip(";"), f"     {status}{rest}"]


def render_text(
    reports: Sequence[FileReport],
    *,
    color: bool = False,
    strict: bool = False,
    quiet: bool = False,
    verbose: bool = False,
) -> str:
    """One block per file (a heading, its findings worst first, then the summary line), then a
    total; lines are at most :data:`TEXT_WIDTH` wide (but for long paths). ``verbose`` adds each
    finding's full message; ``quiet`` leaves out warnings and info; ``strict`` counts warnings as
    failures in the total."""
    lines = []
    for report in reports:
        name = printable(str(report.path))  # one line, no terminal escapes, whatever the file is called
        heading = f"{name}  ({describe(report)})"
        if len(heading) <= TEXT_WIDTH:
            lines.append(_paint(name, "bold", color) + f"  ({describe(report)})")
        else:
            lines += [_paint(name, "bold", color), f"  ({describe(report)})"]
        for finding in report.findings:
            if quiet and finding.severity != "error":
                continue
            lines += _finding_lines(finding, color, verbose)
        lines += _summary_lines(report, color)
    failing = {"error", "warning"} if strict else {"error"}
    failed = sum(r.status in failing for r in reports)
    totals = {s: sum(r.status == s for r in reports) for s in ("error", "warning", "ok")}
    words = ", ".join(f"{n} {s}" for s, n in totals.items() if n)
    if len(reports) != 1:
        verdict = f"{failed} failed" if failed else "all passed"
        lines.append(
            f"{len(reports)} files checked: {words}; {verdict}"
            + (" (strict: warnings fail)" if strict else "")
        )
    return "\n".join(lines) + "\n"


def render_json(reports: Sequence[FileReport]) -> str:
    """A JSON array with one object per file (schema: docs/validation.md)."""
    return json.dumps([r.to_dict() for r in reports], indent=2, allow_nan=False) + "\n"


def _finding_text(finding: Finding) -> str:
    where = _where(finding)
    known = " (known from the baseline)" if finding.baseline == "known" else ""
    return f"{finding.severity}: {where}{finding.message}{known}"


def render_junit(reports: Sequence[FileReport], *, strict: bool = False, warnings: str | None = None) -> str:
    """JUnit XML: a test suite per file, a test case per check. Errors are failures; warnings are
    failures, skipped test cases or system-out as ``warnings`` says (default: failures when
    ``strict``, else system-out); checks that did not run are skipped; info goes to system-out."""
    warnings = warnings or ("failure" if strict else "output")
    if warnings not in JUNIT_WARNINGS:
        msg = f"junit warnings must be one of {', '.join(JUNIT_WARNINGS)}, not {warnings!r}"
        raise ValueError(msg)
    import xml.etree.ElementTree as ET  # only junit output needs it (not plot findings' validation)

    failing = {"error", "warning"} if warnings == "failure" else {"error"}
    version = reports[0].swift_version if reports else ""
    root = ET.Element("testsuites", name=f"eostool validate (SWIFT {version})".replace(" ()", ""))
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
            ("swift_version", report.swift_version),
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
            skips = [f for f in found if f.severity == "warning" and warnings == "skipped"]
            status = report.checks.get(check, "run")
            if failures:
                counts["failures"] += 1
                first = failures[0]
                failure = ET.SubElement(case, "failure", message=first.message, type=first.severity)
                failure.text = "\n".join(_finding_text(f) for f in failures)
            elif skips:
                counts["skipped"] += 1
                ET.SubElement(case, "skipped", message=f"warning: {skips[0].message}")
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


_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f\udc80-\udcff]")


def printable(text: str) -> str:
    """``text`` with control characters (newlines, terminal escapes, C1 codes) and the undecodable
    bytes of a file name (surrogates) written as ``\\xNN``: a name can never add a line to a report
    or reach the terminal raw."""
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()) & 0xFF:02x}", text)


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
    Annotations in gzip files and findings about the whole table carry no line (the message
    names it where there is one).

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
            line = annotation_line(report, finding)
            message = finding.message if line else f"{_where(finding)}{finding.message}"
            lines.append(_annotation(level, path, title, message, line))
        lines.append(_annotation("notice", path, SUMMARY_TITLE, report.summary()))
    return "\n".join(lines) + "\n"
