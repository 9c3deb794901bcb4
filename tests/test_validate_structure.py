"""Structure checks and bad input: every problem is a finding with its line, never a traceback."""

from __future__ import annotations

import gzip
import re

import numpy as np
import pytest
from test_validate_tables import (
    SESAME_HEADER,
    hm80_text,
    ideal_gas,
    ideal_gas_hm80,
    row_line,
    sesame_text,
    write_hm80,
    write_sesame,
)

from eostool.errors import EosToolError, MaterialError
from eostool.validate import CHECKS, FileReport, exit_status, validate_file


def of(report: FileReport, check: str, severity: str | None = None) -> list:
    return [f for f in report.findings if f.check == check and (severity is None or f.severity == severity)]


def lines_of(text: str) -> list[str]:
    return text.split("\n")


def write(tmp_path, name: str, text: str | bytes):
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="latin-1")
    return path


def test_clean_sesame_table_is_ok_and_loads_as_a_custom_table(tmp_path):
    report = validate_file(write_sesame(tmp_path / "gas.txt"))
    assert report.status == "ok"
    assert [f.severity for f in report.findings] == ["info"] * len(report.findings)
    assert report.format == "swift"
    assert report.swift_loads
    assert report.material is None
    assert report.material_id is None
    assert "as a custom table" in report.summary()
    assert set(report.checks) == set(CHECKS)
    # every check of SESAME-style tables ran (the Tillotson parameter-file checks do not apply)
    assert all(status == "run" for c, status in report.checks.items() if "swift" in CHECKS[c].kinds)
    assert exit_status([report]) == 0


def test_clean_hm80_table_is_ok(tmp_path):
    report = validate_file(write_hm80(tmp_path / "gas_hm80.txt"), material="HM80_ice")
    assert report.status == "ok"
    assert (report.format, report.material_id, report.swift_loads) == ("hm80", 201, True)
    assert report.checks["maxwell"] == "not applicable to HM80 tables"


@pytest.mark.parametrize(
    ("content", "words"),
    [
        (b"", "empty"),
        (b"  \n\n \t\n", "blank"),
        (bytes(range(256)) * 20, "binary data"),
        (b"hello world\nthis is not a table\n", "not a recognised EoS table"),
    ],
    ids=["empty", "blank", "binary", "prose"],
)
def test_unusable_content_is_one_format_error(tmp_path, content, words):
    report = validate_file(write(tmp_path, "bad.txt", content))
    errors = of(report, "format", "error")
    assert len(errors) == 1
    assert words in errors[0].message
    assert report.format is None
    assert not report.swift_loads
    assert report.readable
    assert exit_status([report]) == 1
    assert report.checks["finite"].startswith("not run")


def test_missing_file_and_directory_are_unreadable_exit_2(tmp_path):
    for path in (tmp_path / "nope.txt", tmp_path):
        report = validate_file(path)
        assert not report.readable
        assert "cannot read the file" in of(report, "format", "error")[0].message
        assert exit_status([report]) == 2


def test_gzip_is_read_and_the_summary_says_to_gunzip(tmp_path):
    path = write(tmp_path, "gas.txt.gz", gzip.compress(sesame_text(ideal_gas()).encode()))
    report = validate_file(path)
    assert report.status == "ok"
    assert report.swift_loads
    assert report.gzipped
    assert "gzip-compressed" in of(report, "format", "info")[0].message
    assert "once gunzipped" in report.summary()


def test_gz_name_on_plain_text_is_a_warning_and_the_table_is_still_checked(tmp_path):
    report = validate_file(write(tmp_path, "gas.txt.gz", sesame_text(ideal_gas())))
    assert "not gzip-compressed" in of(report, "format", "warning")[0].message
    assert report.table is not None
    assert report.status == "warning"


def test_truncated_gzip_is_a_format_error(tmp_path):
    data = gzip.compress(sesame_text(ideal_gas()).encode())
    report = validate_file(write(tmp_path, "gas.txt.gz", data[: len(data) // 2]))
    assert "does not decompress" in of(report, "format", "error")[0].message
    assert not report.swift_loads


def test_truncated_file_says_where_the_numbers_run_out(tmp_path):
    table = ideal_gas()
    lines = lines_of(sesame_text(table))
    k = 100  # keep 100 full rows and the first two numbers of the next
    cut = row_line(table, 0, 0) - 1 + k
    text = "\n".join(lines[:cut]) + "\n" + " ".join(lines[cut].split()[:2]) + "\n"
    report = validate_file(write(tmp_path, "gas.txt", text))
    (finding,) = [f for f in of(report, "counts") if "short" in f.message]
    nr, nt = table.num_rho, table.num_T
    expected = nr + nt + 4 * nr * nt
    found = nr + nt + 4 * k + 2
    assert finding.stats == {"expected": expected, "found": found}
    assert finding.line == cut + 1
    assert f"c at (i_rho={k % nr}, i_T={k // nr})" in finding.message
    assert finding.severity == "error"
    assert not report.swift_loads


def test_a_row_missing_a_number_is_named_by_its_line(tmp_path):
    table = ideal_gas()
    lines = lines_of(sesame_text(table))
    bad = row_line(table, 5, 2)
    lines[bad - 1] = " ".join(lines[bad - 1].split()[:3]) + " "
    report = validate_file(write(tmp_path, "gas.txt", "\n".join(lines)))
    counts = of(report, "counts", "error")
    assert any(f.line == bad and "has 3 numbers, expected 4" in f.message for f in counts)
    short = [f for f in counts if "short" in f.message]
    assert short
    assert short[0].stats["expected"] - short[0].stats["found"] == 1
    assert not report.swift_loads


def test_extra_numbers_are_an_error_that_swift_ignores(tmp_path):
    table = ideal_gas()
    text = sesame_text(table) + "1.0 2.0 \n"
    report = validate_file(write(tmp_path, "gas.txt", text))
    (finding,) = of(report, "counts", "error")
    assert "2 extra from line" in finding.message
    assert finding.line == row_line(table, table.num_rho - 1, table.num_T - 1) + 1
    assert report.swift_loads  # SWIFT stops reading after the numbers it expects


def test_nan_token_is_a_finite_error_at_its_line(tmp_path):
    table = ideal_gas()
    lines = lines_of(sesame_text(table))
    bad = row_line(table, 7, 3)
    tokens = lines[bad - 1].split()
    tokens[0] = "nan"
    lines[bad - 1] = " ".join(tokens)
    report = validate_file(write(tmp_path, "gas.txt", "\n".join(lines)))
    (finding,) = of(report, "finite")
    assert finding.line == bad
    assert finding.indices.tolist() == [[7, 3]]
    assert "u:" in finding.message
    assert "1 NaN" in finding.message
    assert report.swift_loads  # fscanf reads "nan"


def test_non_numeric_tokens_are_named_with_line_and_meaning(tmp_path):
    table = ideal_gas()
    lines = lines_of(sesame_text(table))
    bad = row_line(table, 2, 4)
    tokens = lines[bad - 1].split()
    tokens[1] = "abc"
    lines[bad - 1] = " ".join(tokens)
    other = row_line(table, 3, 4)
    lines[other - 1] = lines[other - 1].replace("e+", "D+", 1)
    report = validate_file(write(tmp_path, "gas.txt", "\n".join(lines)))
    errors = of(report, "counts", "error")
    assert [f.line for f in errors] == [bad, other]
    assert "(P at (i_rho=2, i_T=4))" in errors[0].message
    assert "'abc'" in errors[0].message
    assert not report.swift_loads
    assert not of(report, "finite")  # the bad tokens are reported once, under counts


def test_short_header_says_what_swift_would_read_instead(tmp_path):
    report = validate_file(write_sesame(tmp_path / "gas.txt", header=SESAME_HEADER[:11]))
    (finding,) = of(report, "header", "error")
    assert "found 11" in finding.message
    assert "would read '48' on line 13 as the version_date" in finding.message  # num_rho
    assert not report.swift_loads
    assert "header" in report.summary()
    assert report.table is not None  # the rest is still checked


def test_long_header_makes_swift_fail_on_a_comment_line(tmp_path):
    report = validate_file(write_sesame(tmp_path / "gas.txt", header=(*SESAME_HEADER, "# one more")))
    (finding,) = of(report, "header", "error")
    assert "found 13" in finding.message
    assert "Failed to read" in finding.message


def test_header_without_material_line_is_a_warning(tmp_path):
    header = ("# a table", *SESAME_HEADER[1:])
    report = validate_file(write_sesame(tmp_path / "gas.txt", header=header))
    (finding,) = of(report, "header", "warning")
    assert finding.line == 1
    assert "# Material <name>" in finding.message
    assert report.swift_loads


@pytest.mark.parametrize(("length", "fits"), [(98, True), (99, False), (120, False)])
def test_hm80_header_lines_must_fit_swifts_100_byte_buffer(tmp_path, length, fits):
    table = ideal_gas_hm80()
    header = list(table.header)
    header[2] = (header[2] + " " * length)[:length]
    report = validate_file(
        write(tmp_path, "gas_hm80.txt", hm80_text(table, header=tuple(header))), material="HM80_ice"
    )
    errors = of(report, "header", "error")
    assert report.swift_loads is fits
    if fits:
        assert not errors
    else:
        assert errors[0].line == 3
        assert f"has {length} characters" in errors[0].message


def test_hm80_with_a_missing_T_block_is_an_error_swift_survives(tmp_path):
    table = ideal_gas_hm80()
    text = "\n".join(lines_of(hm80_text(table))[: 13 + table.num_rho]) + "\n"
    report = validate_file(write(tmp_path, "gas_hm80.txt", text), material="HM80_ice")
    (finding,) = [f for f in of(report, "counts") if "short" in f.message]
    assert finding.stats == {"expected": 2 * 40 * 50, "found": 40 * 50}
    assert report.swift_loads  # SWIFT reads only the P block


def test_version_date_must_match_the_material(tmp_path):
    path = write_sesame(tmp_path / "SESAME_iron_2140.txt", version_date=20200101)
    report = validate_file(path)
    (finding,) = of(report, "version-date", "error")
    assert finding.line == 13
    assert finding.stats == {"required": 20220714, "found": 20200101}
    assert report.material_id == 300
    assert not report.swift_loads
    ok = validate_file(write_sesame(tmp_path / "CMS19_H.txt", version_date=20220905))
    assert not of(ok, "version-date")
    assert ok.material_id == 305
    assert ok.swift_loads


def test_version_date_material_comes_from_option_then_name_then_material_line(tmp_path):
    custom = write_sesame(tmp_path / "mine.txt", version_date=20220905)
    assert not of(validate_file(custom), "version-date")
    assert of(validate_file(custom, material="SESAME_iron"), "version-date", "error")
    header = ("# Material SESAME iron", *SESAME_HEADER[1:])
    named = write_sesame(tmp_path / "other.txt", version_date=20220905, header=header)
    report = validate_file(named)
    assert report.material == "SESAME_iron"
    assert of(report, "version-date", "error")


@pytest.mark.parametrize(
    ("date", "loads"),
    [("20221399", True), ("2022-07-14", False), ("1234", True)],
    ids=["not-a-day", "not-an-integer", "too-short"],
)
def test_version_date_must_be_a_real_date(tmp_path, date, loads):
    lines = lines_of(sesame_text(ideal_gas()))
    lines[12] = date
    report = validate_file(write(tmp_path, "mine.txt", "\n".join(lines)))
    (finding,) = of(report, "version-date", "error")
    assert finding.line == 13
    assert report.swift_loads is loads


@pytest.mark.parametrize(
    ("counts", "words"),
    [
        ("48 x", "positive integers"),
        ("0 40", "must be positive"),
        ("1 40", "at least 2"),
        ("100000 100000", "could hold"),
        ("500 500", "short"),
        ("48.0 40", "positive integers"),
    ],
)
def test_bad_grid_sizes_are_counts_errors(tmp_path, counts, words):
    lines = lines_of(sesame_text(ideal_gas()))
    lines[13] = counts
    report = validate_file(write(tmp_path, "mine.txt", "\n".join(lines)))
    errors = of(report, "counts", "error")
    assert [f.line for f in errors if words in f.message] in ([14], [1936])
    assert not report.swift_loads


def test_decreasing_grid_is_a_grid_error_and_physics_is_skipped(tmp_path):
    table = ideal_gas()
    rho = table.rho.copy()
    rho[[10, 11]] = rho[[11, 10]]
    lines = lines_of(sesame_text(table))
    lines[14] = "".join(f"{x:.8e} " for x in rho)
    report = validate_file(write(tmp_path, "mine.txt", "\n".join(lines)))
    (finding,) = of(report, "grid-monotonic")
    assert finding.severity == "error"
    assert finding.line == 15
    assert "rho[11]" in finding.message
    assert sorted(set(finding.indices[:, 0].tolist())) == [11]
    assert report.checks["maxwell"].startswith("not run")


def test_material_of_the_wrong_kind_is_a_format_error(tmp_path):
    path = write_sesame(tmp_path / "gas.txt")
    report = validate_file(path, material="HM80_ice")
    assert "needs an HM80 table" in of(report, "format", "error")[0].message
    assert not report.swift_loads
    analytic = validate_file(path, material="Til_iron")
    assert "analytic" in of(analytic, "format", "error")[0].message


def test_unknown_material_check_or_threshold_raise_before_reading(tmp_path):
    path = tmp_path / "never-read.txt"
    with pytest.raises(MaterialError):
        validate_file(path, material="unobtainium")
    with pytest.raises(EosToolError, match="unknown check"):
        validate_file(path, select=["nonsense"])
    with pytest.raises(EosToolError, match="unknown threshold"):
        validate_file(path, wobble=1.0)


def test_windows_line_ends_are_read(tmp_path):
    text = sesame_text(ideal_gas()).replace("\n", "\r\n")
    report = validate_file(write(tmp_path, "gas.txt", text))
    assert report.status == "ok"
    assert report.swift_loads


CORRUPTIONS = {
    "cut-in-header": lambda t: t[:200],
    "cut-after-version": lambda t: "\n".join(t.split("\n")[:13]),
    "cut-in-grid": lambda t: t[: t.index("\n", t.index("40 \n") + 4) + 30],
    "garbage-tail": lambda t: t[: len(t) // 2] + "\x00\x01\x02 garbage \xff" * 10,
    "words-everywhere": lambda t: t.replace("e+0", "E+0x"),
    "all-nan": lambda t: "\n".join(t.split("\n")[:16] + ["nan nan nan nan"] * 48 * 40),
}


@pytest.mark.parametrize("name", list(CORRUPTIONS))
def test_corrupt_files_give_findings_never_tracebacks(tmp_path, name):
    text = CORRUPTIONS[name](sesame_text(ideal_gas()))
    report = validate_file(write(tmp_path, "bad.txt", text))
    assert report.status == "error"
    assert set(report.checks) == set(CHECKS)
    assert np.all([f.indices.shape[1] == 2 for f in report.findings])


def test_lines_are_found_in_files_of_any_layout(tmp_path):
    table = ideal_gas()
    u = table.u.copy()
    u[7, 3] = np.nan
    rho = table.rho.copy()
    rho[25] = -1.0

    def wrap(values, per_line):
        return [
            "".join(f"{x:.8e} " for x in values[k : k + per_line]) for k in range(0, len(values), per_line)
        ]

    rows = np.stack([u.T, table.P.T, table.c.T, table.s.T], axis=-1).reshape(-1)
    lines = [*SESAME_HEADER, "20220714 ", "48 40 ", *wrap(rho, 10), *wrap(table.T, 10), *wrap(rows, 8)]
    report = validate_file(write(tmp_path, "wrapped.txt", "\n".join(lines) + "\n"))
    # rho: lines 15-19 (10 a line), T: lines 20-23, then two (u, P, c, s) rows a line from line 24.
    (finite,) = of(report, "finite")
    assert finite.line == 24 + (3 * 48 + 7) // 2
    (grid,) = of(report, "grid-monotonic")
    assert grid.line == 17


def test_garbage_named_gz_is_a_warning_and_an_error(tmp_path):
    report = validate_file(write(tmp_path, "table.txt.gz", bytes(range(256)) * 4))
    assert [f.severity for f in of(report, "format")] == ["error", "warning"]
    assert not report.swift_loads


def test_a_selection_that_leaves_no_check_raises_before_reading(tmp_path):
    path = tmp_path / "never-read.txt"
    with pytest.raises(EosToolError, match="leaves no check"):
        validate_file(path, select=["physics"], ignore=["physics"])
    with pytest.raises(EosToolError, match="leaves no check"):
        validate_file(path, ignore=["structure,grids,values,physics"])


def _lanl_variants(real_table, tmp_path) -> dict:
    text = real_table("lanl/matr_009999.ses").read_text(encoding="latin-1")
    lines = text.split("\n")
    (card,) = [n for n, line in enumerate(lines) if line.split()[:3] == ["1", "9999", "301"]]
    no_301 = [*lines[:card], lines[card].replace(" 301 ", " 309 ", 1), *lines[card + 1 :]]
    variants = {"cut.ses": text[:3000], "no301.ses": "\n".join(no_301)}
    return {name: write(tmp_path, name, content) for name, content in variants.items()}


def _messages(report: FileReport) -> list[str]:
    # a `command` hint may name the file; the rest of a message must not
    return [re.sub(r"`[^`]*`", "`...`", f.message) for f in report.findings]


def test_lanl_reader_failures_say_why_without_the_path_or_a_class_name(real_table, tmp_path):
    paths = _lanl_variants(real_table, tmp_path)
    cut = validate_file(paths["cut.ses"])
    (error,) = of(cut, "format", "error")
    assert error.message.startswith("a LANL SESAME file, but eostool cannot read it: file ends inside")
    assert error.line == 38
    no_301 = validate_file(paths["no301.ses"])
    (error,) = of(no_301, "format", "error")
    assert "material 9999 has no table 301" in error.message
    for report in (cut, no_301):
        for message in _messages(report):
            assert str(report.path.parent) not in message
            assert report.path.name not in message
            assert not re.search(r"[A-Z]\w*(Error|Table|File)\b", message), message


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ("# Material custom gas\n# no numbers here\n", "the file holds no numbers"),
        ("# Material custom gas\n" * 300, "the first 200 lines hold no numbers"),
    ],
    ids=["short", "long"],
)
def test_a_file_without_numbers_says_so_in_english(tmp_path, content, words):
    (error,) = of(validate_file(write(tmp_path, "words.txt", content)), "counts", "error")
    assert error.message.startswith(words)


def test_messages_use_the_right_article_and_say_a_thing_once(tmp_path):
    hm80 = validate_file(write_hm80(tmp_path / "gas_hm80.txt"), material="SESAME_iron")
    assert "SESAME_iron (ID 300) needs a SESAME-style table, but this file is HM80" in (
        of(hm80, "format", "error")[0].message
    )
    prose = validate_file(write(tmp_path, "notes.txt", "hello world\nthis is not a table\n"))
    (error,) = of(prose, "format", "error")
    assert error.message.count("recognise") == 1
    headerless = validate_file(write(tmp_path, "gas.txt", sesame_text(ideal_gas(), header=("# x",) * 12)))
    (warning,) = [f for f in of(headerless, "header", "warning") if "Material" in f.message]
    assert "the first line of a SESAME-style table" in warning.message
