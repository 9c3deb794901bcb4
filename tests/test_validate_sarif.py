"""SARIF 2.1.0 reports, JUnit warning modes and GitHub annotation lines."""

from __future__ import annotations

import gzip
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import jsonschema
import pytest
from test_validate_tables import copy_table, ideal_gas, sesame_text, write_sesame

from eostool.validate import CHECKS, render, validate_file
from eostool.validate.baseline import apply_baseline, baseline_document

# The parts of the SARIF 2.1.0 schema (OASIS, sarif-schema-2.1.0.json) a consumer relies on,
# written out here: required properties, enumerations and types of the objects eostool writes.
_MESSAGE = {"type": "object", "required": ["text"], "properties": {"text": {"type": "string"}}}
_ARTIFACT_LOCATION = {
    "type": "object",
    "required": ["uri"],
    "properties": {"uri": {"type": "string", "format": "uri-reference"}, "uriBaseId": {"type": "string"}},
    "additionalProperties": False,
}
SARIF_SUBSET = {
    "type": "object",
    "required": ["version", "runs"],
    "properties": {
        "$schema": {"type": "string"},
        "version": {"enum": ["2.1.0"]},
        "runs": {
            "type": "array",
            "items": {
                "type": "object",
                "required": ["tool", "results"],
                "properties": {
                    "tool": {
                        "type": "object",
                        "required": ["driver"],
                        "properties": {
                            "driver": {
                                "type": "object",
                                "required": ["name"],
                                "properties": {
                                    "rules": {
                                        "type": "array",
                                        "items": {
                                            "type": "object",
                                            "required": ["id"],
                                            "properties": {
                                                "shortDescription": _MESSAGE,
                                                "defaultConfiguration": {
                                                    "properties": {
                                                        "level": {
                                                            "enum": ["none", "note", "warning", "error"]
                                                        }
                                                    }
                                                },
                                            },
                                        },
                                    }
                                },
                            }
                        },
                    },
                    "artifacts": {
                        "type": "array",
                        "items": {
                            "properties": {"location": _ARTIFACT_LOCATION, "hashes": {"type": "object"}}
                        },
                    },
                    "invocations": {"type": "array", "items": {"required": ["executionSuccessful"]}},
                    "results": {
                        "type": "array",
                        "items": {
                            "type": "object",
                            "required": ["message", "ruleId", "locations"],
                            "properties": {
                                "ruleId": {"type": "string"},
                                "ruleIndex": {"type": "integer", "minimum": -1},
                                "level": {"enum": ["none", "note", "warning", "error"]},
                                "message": _MESSAGE,
                                "baselineState": {"enum": ["new", "unchanged", "updated", "absent"]},
                                "partialFingerprints": {
                                    "type": "object",
                                    "additionalProperties": {"type": "string"},
                                },
                                "locations": {
                                    "type": "array",
                                    "minItems": 1,
                                    "items": {
                                        "properties": {
                                            "physicalLocation": {
                                                "type": "object",
                                                "required": ["artifactLocation"],
                                                "properties": {
                                                    "artifactLocation": _ARTIFACT_LOCATION,
                                                    "region": {
                                                        "type": "object",
                                                        "properties": {
                                                            "startLine": {"type": "integer", "minimum": 1}
                                                        },
                                                        "additionalProperties": False,
                                                    },
                                                },
                                                "additionalProperties": False,
                                            }
                                        }
                                    },
                                },
                            },
                        },
                    },
                },
            },
        },
    },
}


@pytest.fixture
def reports(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    table = ideal_gas()
    fast = write_sesame(tmp_path / "fast table.txt", copy_table(table, c=table.c * 3))
    P = table.P.copy()
    P[4, 5] = float("nan")
    zipped = tmp_path / "zipped.txt.gz"
    zipped.write_bytes(gzip.compress(sesame_text(copy_table(table, P=P)).encode()))
    return [validate_file(Path(fast.name)), validate_file(Path(zipped.name))]


def test_sarif_is_valid_2_1_0_with_rules_results_and_artifacts(reports):
    document = json.loads(render(reports, "sarif"))
    jsonschema.validate(document, SARIF_SUBSET)
    (run,) = document["runs"]
    rules = run["tool"]["driver"]["rules"]
    assert [r["id"] for r in rules] == list(CHECKS)
    results = run["results"]
    assert len(results) == sum(len(r.findings) for r in reports)
    for result in results:
        assert rules[result["ruleIndex"]]["id"] == result["ruleId"]
    levels = {
        (r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"], r["ruleId"]): r["level"]
        for r in results
    }
    assert levels["fast%20table.txt", "sound-speed"] == "warning"
    assert levels["zipped.txt.gz", "finite"] == "error"
    uris = {r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] for r in results}
    assert uris == {"fast%20table.txt", "zipped.txt.gz"}
    assert run["originalUriBaseIds"]["SRCROOT"]["uri"].startswith("file:///")
    zipped_results = [
        r for r in results if r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"].endswith(".gz")
    ]
    assert all(
        "region" not in r["locations"][0]["physicalLocation"] for r in zipped_results
    )  # no lines in gzip
    assert {len(a["hashes"]["sha-256"]) for a in run["artifacts"]} == {64}
    fingerprints = [r["partialFingerprints"]["eostoolFinding/v1"] for r in results]
    assert len(set(fingerprints)) == len(fingerprints)
    assert fingerprints == [
        r["partialFingerprints"]["eostoolFinding/v1"]
        for r in json.loads(render(reports, "sarif"))["runs"][0]["results"]
    ]


def test_sarif_baseline_state_says_new_or_unchanged(reports, tmp_path):
    document = baseline_document(reports[:1], tmp_path)
    apply_baseline(reports, document)
    results = json.loads(render(reports, "sarif"))["runs"][0]["results"]
    states = {(r["ruleId"], r["baselineState"]) for r in results if "baselineState" in r}
    assert ("sound-speed", "unchanged") in states
    assert ("finite", "new") in states


@pytest.mark.parametrize(
    ("mode", "element"), [("failure", "failure"), ("skipped", "skipped"), ("output", "system-out")]
)
def test_junit_puts_warnings_where_asked(reports, mode, element):
    root = ET.fromstring(render(reports, "junit", junit_warnings=mode))
    case = root.find("testsuite[@name='fast table.txt']/testcase[@name='sound-speed']")
    assert case.find(element) is not None
    found = case.find(element)
    said = f"{found.get('type')} {found.get('message')} {found.text}"
    assert "warning" in said
    assert "thermodynamic c" in said
    assert all(case.find(other) is None for other in {"failure", "skipped"} - {element})
    suite = root.find("testsuite[@name='fast table.txt']")
    assert int(suite.get("failures")) == (1 if mode == "failure" else 0)


def test_github_annotations_have_no_line_in_gzip_files_or_for_whole_table_findings(reports):
    lines = render(reports, "github").splitlines()
    zipped = [line for line in lines if "file=zipped.txt.gz" in line and "summary" not in line]
    assert zipped
    assert not any(",line=" in line for line in zipped)
    assert any("[finite]" in line and "line " in line for line in zipped)  # the line is in the message
    whole = [line for line in lines if "[sound-speed]" in line]
    assert whole
    assert not any(",line=" in line for line in whole)
