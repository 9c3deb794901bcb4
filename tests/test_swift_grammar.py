"""One grammar of SWIFT text: the strict readers and validation agree, line for line.

The strict readers (``swift.read``, ``hm80.read``) raise on the first error of the lenient scan that
validation reports in full, so for every malformed table the reader's error is one of validation's
findings, at the same line, and whether the reader refuses the file is whether SWIFT would fail on it
(for the defects both see alike). Real tables load to the same arrays, bit for bit, both ways.
"""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest
from test_validate_tables import (
    SESAME_HEADER,
    hm80_text,
    ideal_gas,
    ideal_gas_hm80,
    row_line,
    sesame_text,
)

from eostool.errors import FormatError
from eostool.files import read_bytes
from eostool.formats import hm80, registry, swift, swift_grammar
from eostool.model import HM80Table, SesameTable
from eostool.validate import CHECKS, validate_file
from eostool.validate import structure as validate_structure

STRUCTURE = {check for check, info in CHECKS.items() if info.group == "structure"}
LONG_COMMENT = "# " + "a long comment " * 350  # 5 KB, longer than the 4 KB the registry sniffs


def _sesame_lines() -> list[str]:
    return sesame_text(ideal_gas()).split("\n")


def _hm80_lines() -> list[str]:
    return hm80_text(ideal_gas_hm80()).split("\n")


def _replace(lines: list[str], number: int, text: str) -> str:
    lines[number - 1] = text
    return "\n".join(lines)


def _truncated_sesame() -> str:
    table = ideal_gas()
    lines = _sesame_lines()
    cut = row_line(table, 3, 7)
    return "\n".join([*lines[: cut - 1], " ".join(lines[cut - 1].split()[:2])]) + "\n"


def _bad_token_sesame() -> str:
    lines = _sesame_lines()
    line = row_line(ideal_gas(), 5, 2)
    return _replace(lines, line, lines[line - 1].replace("e+", "x+", 1))


def _bad_token_hm80() -> str:
    lines = _hm80_lines()
    return _replace(lines, 20, lines[19].replace("e+", "E+x", 1))


# name -> (kind, text, does SWIFT fail on it / does the reader refuse it)
MALFORMED = {
    "long-comment-sesame": ("swift", _replace(_sesame_lines(), 5, LONG_COMMENT), False),
    "long-comment-hm80": ("hm80", _replace(_hm80_lines(), 4, LONG_COMMENT), True),
    "header-99-characters-hm80": ("hm80", _replace(_hm80_lines(), 3, "#" * 99), True),
    "short-header-sesame": ("swift", "\n".join(_sesame_lines()[1:]), True),
    "long-header-sesame": ("swift", "\n".join(["# more", *_sesame_lines()]), True),
    "counts-too-small-sesame": ("swift", _replace(_sesame_lines(), 14, "48 1"), True),
    "counts-not-integers-sesame": ("swift", _replace(_sesame_lines(), 14, "48.0 40"), True),
    "counts-missing-sesame": ("swift", _replace(_sesame_lines(), 14, "48"), True),
    "counts-too-large-sesame": ("swift", _replace(_sesame_lines(), 14, "49 40"), True),
    "counts-absurd-sesame": ("swift", _replace(_sesame_lines(), 14, "100000 100000"), True),
    "counts-not-integers-hm80": ("hm80", _replace(_hm80_lines(), 13, "0 1 2.0 5 7 3"), True),
    "truncated-body-sesame": ("swift", _truncated_sesame(), True),
    "truncated-grid-sesame": ("swift", "\n".join(_sesame_lines()[:15]) + "\n", True),
    "truncated-P-block-hm80": ("hm80", "\n".join(_hm80_lines()[:30]) + "\n", True),
    "non-number-sesame": ("swift", _bad_token_sesame(), True),
    "non-number-hm80": ("hm80", _bad_token_hm80(), True),
    "version-date-not-integer-sesame": ("swift", _replace(_sesame_lines(), 13, "2022-07-14"), True),
    "version-date-not-integer-hm80": ("hm80", _replace(_hm80_lines(), 12, "2023-07-10"), True),
    "no-numbers": ("swift", "# Material custom gas\n# no numbers here\n", True),
}


def _write(tmp_path: Path, text: str | bytes, name: str = "mine.txt") -> Path:
    path = tmp_path / name
    if isinstance(text, str):
        path.write_text(text, encoding="latin-1")
    else:
        path.write_bytes(text)
    return path


def _strict_read(path: Path, kind: str) -> FormatError | SesameTable | HM80Table:
    reader = swift.read if kind == "swift" else hm80.read
    try:
        return reader(path)
    except FormatError as err:
        return err


def _first_structure_error(report):
    errors = [f for f in report.findings if f.check in STRUCTURE and f.severity == "error"]
    return min(errors, key=lambda f: f.line or 0) if errors else None


def _assert_agree(path: Path, kind: str, refused: bool) -> None:
    report = validate_file(path, material="HM80_ice" if kind == "hm80" else None)
    outcome = _strict_read(path, kind)
    assert report.format == kind
    assert report.swift_loads is not refused
    assert isinstance(outcome, FormatError) is refused, outcome
    first = _first_structure_error(report)
    if refused:
        assert first is not None
        assert outcome.line == first.line
        assert outcome.reason.startswith(first.message)
    else:
        assert first is None
        assert isinstance(outcome, SesameTable | HM80Table)


@pytest.mark.parametrize("name", list(MALFORMED))
def test_validation_and_the_strict_reader_agree_on_malformed_tables(tmp_path, name):
    kind, text, refused = MALFORMED[name]
    _assert_agree(_write(tmp_path, text), kind, refused)


@pytest.mark.parametrize("name", ["long-comment-sesame", "non-number-sesame", "truncated-body-sesame"])
def test_gzip_tables_give_the_same_verdict_as_plain_ones(tmp_path, name):
    kind, text, refused = MALFORMED[name]
    _assert_agree(_write(tmp_path, gzip.compress(text.encode("latin-1")), "mine.txt.gz"), kind, refused)


def test_a_broken_gzip_file_is_refused_by_both_with_the_same_reason(tmp_path):
    data = gzip.compress(sesame_text(ideal_gas()).encode())
    path = _write(tmp_path, data[: len(data) // 2], "mine.txt.gz")
    report = validate_file(path)
    error = _strict_read(path, "swift")
    assert isinstance(error, FormatError)
    assert not report.swift_loads
    (finding,) = [f for f in report.findings if f.check == "format" and f.severity == "error"]
    assert finding.message == error.reason
    assert "does not decompress" in error.reason


@pytest.mark.parametrize(
    ("name", "text", "line"),
    [
        ("numbers after the table", sesame_text(ideal_gas()) + "1.0 2.0 \n", 48 * 40 + 17),
        ("a header line without '#'", _replace(_sesame_lines(), 7, "not a comment"), 7),
    ],
)
def test_what_swift_forgives_and_eostool_does_not_is_an_error_of_both(tmp_path, name, text, line):
    path = _write(tmp_path, text)
    report = validate_file(path)
    error = _strict_read(path, "swift")
    assert isinstance(error, FormatError), name
    first = _first_structure_error(report)
    assert (error.line, first.line) == (line, line)
    assert error.reason.startswith(first.message)
    assert report.swift_loads  # SWIFT skips any 12 lines and stops after the numbers it needs


def test_a_5kb_comment_line_is_recognised_and_read_through_the_registry(tmp_path):
    path = _write(tmp_path, _replace(_sesame_lines(), 5, LONG_COMMENT))
    plain = swift.read(_write(tmp_path, sesame_text(ideal_gas()), "plain.txt"))
    assert registry.detect(path).name == "swift"
    table = registry.read_table(path)
    np.testing.assert_array_equal(table.P, plain.P)
    assert table.header[4] == LONG_COMMENT


def test_grid_sizes_the_file_cannot_hold_are_refused_before_allocating(tmp_path):
    path = _write(tmp_path, _replace(_sesame_lines(), 14, "2000000 2000000"))
    error = _strict_read(path, "swift")
    assert isinstance(error, FormatError)
    assert error.line == 14
    assert "could hold" in error.reason


def test_the_diagnostics_say_where_what_was_expected_and_what_was_found():
    text = _bad_token_sesame().encode()
    scan = validate_structure.scan_text(text, "swift")
    (bad,) = [d for d in scan.diagnostics if d.code == "not-a-number"]
    line = row_line(ideal_gas(), 5, 2)
    assert bad.line == line
    row = text.split(b"\n")[line - 1]
    assert bad.column == 1  # the first token of the row, its u
    assert bad.found == repr(row.split()[0].decode())
    assert bad.expected == "a number (u at (i_rho=5, i_T=2))"
    assert bad.swift_fails


# --- real tables ---------------------------------------------------------------------------------

REAL_SESAME = ["SESAME_iron_2140.txt", "SESAME_water_7154.txt", "CMS19_H.txt", "CD21_HHe.txt"]
REAL_HM80 = ["HM80_HHe.txt", "HM80_ice.txt"]


def _assert_identical(a, b, names) -> None:
    for name in names:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.dtype == y.dtype == np.float64
        assert x.shape == y.shape
        assert x.tobytes() == y.tobytes(), name  # bit for bit, NaN and the sign of zero included


@pytest.mark.parametrize("name", REAL_SESAME + REAL_HM80)
def test_validation_checks_the_very_arrays_the_reader_loads(real_table, name):
    path = real_table(f"swift/{name}")
    kind = "hm80" if name.startswith("HM80") else "swift"
    report = validate_file(path)
    loaded = _strict_read(path, kind)
    names = ("log_rho", "log_u", "P", "T") if kind == "hm80" else ("rho", "T", "u", "P", "c", "s")
    _assert_identical(report.table, loaded, names)
    assert report.table.header == loaded.header
    assert report.table.version_date == loaded.version_date
    assert not [f for f in report.findings if f.check in STRUCTURE and f.severity == "error"]


def test_the_large_gzip_table_scans_to_the_arrays_the_reader_loads(real_table):
    path = real_table("swift/ANEOS_iron_S20.txt.gz")
    raw = validate_structure.read_raw(path)
    scan = validate_structure.scan_text(raw.data, "swift")
    assert raw.gzipped
    assert not scan.errors()
    _assert_identical(scan.table, swift.read(path), ("rho", "T", "u", "P", "c", "s"))


@pytest.mark.parametrize("name", ["CMS19_He.txt", "HM80_rock.txt"])
def test_real_tables_round_trip_byte_for_byte_through_the_grammar(real_table, tmp_path, name):
    path = real_table(f"swift/{name}")
    module = hm80 if name.startswith("HM80") else swift
    module.write(module.read(path), tmp_path / name)
    assert (tmp_path / name).read_bytes() == read_bytes(path)


def test_header_constants_are_swifts():
    # src/equation_of_state/planetary/sesame.h load_table_SESAME: skip_lines(f, 12);
    # hm80.h load_table_HM80: 11 x fgets(buffer, 100, f)
    assert (swift_grammar.SESAME_HEADER_LINES, swift_grammar.HM80_HEADER_LINES) == (12, 11)
    assert swift_grammar.MAX_HEADER_CHARS == 98  # 98 characters + '\n' + '\0' fill 100 bytes
    assert swift.NUM_HEADER_LINES == len(SESAME_HEADER) == len(swift.default_header("x"))
    assert hm80.NUM_HEADER_LINES == len(hm80.default_header("x"))
