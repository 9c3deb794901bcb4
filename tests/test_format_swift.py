"""SWIFT SESAME-style text: byte-exact round trips of the real tables, exact values, and errors that
name the line."""

from __future__ import annotations

import gzip
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from eostool.errors import FormatError
from eostool.files import read_head
from eostool.formats import registry, swift, swift_grammar, swift_numbers
from eostool.model import SesameTable

REAL = [
    "SESAME_iron_2140.txt",
    "SESAME_basalt_7530.txt",
    "SESAME_water_7154.txt",
    "SS08_water.txt",
    "CMS19_H.txt",
    "CMS19_He.txt",
    "CD21_HHe.txt",
]


def all_numbers(path: Path) -> list[float]:
    """float() of every token after the 12 header lines, the independent reading."""
    return [float(token) for token in path.read_bytes().split(b"\n", 12)[12].split()]


def flat(table: SesameTable) -> np.ndarray:
    rows = np.stack([table.u.T, table.P.T, table.c.T, table.s.T], axis=-1).ravel()
    return np.concatenate([[table.version_date, table.num_rho, table.num_T], table.rho, table.T, rows])


@pytest.mark.parametrize("name", REAL)
def test_write_reproduces_real_tables_byte_for_byte(real_table, tmp_path, name):
    path = real_table(f"swift/{name}")
    table = swift.read(path)
    swift.write(table, tmp_path / name)
    assert (tmp_path / name).read_bytes() == path.read_bytes()


@pytest.mark.parametrize("name", ["SESAME_iron_2140.txt", "CMS19_H.txt", "CD21_HHe.txt"])
def test_values_equal_float_of_each_token(real_table, name):
    # CMS19_H holds 'inf' (the general parser), CD21_HHe a three-digit exponent (the fast one)
    path = real_table(f"swift/{name}")
    got, expected = flat(swift.read(path)), np.array(all_numbers(path))
    np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(np.signbit(got), np.signbit(expected))


def test_rows_run_with_rho_fastest(real_table):
    # SESAME_iron_2140.txt: row 1 is (i_rho 0, i_T 0), row 2 is (i_rho 1, i_T 0), row 102 is
    # (i_rho 0, i_T 1); values as printed in the file
    table = swift.read(real_table("swift/SESAME_iron_2140.txt"))
    assert (table.num_rho, table.num_T, table.version_date) == (101, 23, 20220714)
    assert table.rho[1] == 61.328125
    assert table.T[1] == 290.12125
    assert (table.u[0, 0], table.P[0, 0], table.c[0, 0]) == (7.23584911e6, 0.0, -1000.0)
    assert (table.u[1, 0], table.P[1, 0], table.c[1, 0]) == (7.23584911e6, -2388.70728, 51869.508)
    assert table.header[0] == "# Material SESAME iron"
    assert table.material == "SESAME_iron"


@pytest.fixture(scope="module")
def aneos(tmp_path_factory):
    from conftest import real_table_path

    source = real_table_path("swift/ANEOS_iron_S20.txt.gz")
    plain = tmp_path_factory.mktemp("aneos") / "ANEOS_iron_S20.txt"
    with gzip.open(source, "rb") as unzipped, plain.open("wb") as out:
        shutil.copyfileobj(unzipped, out)
    return source, plain, swift.read(source)


def test_aneos_gz_reads_and_writes_back_byte_for_byte(aneos):
    _source, plain, table = aneos
    assert (table.num_rho, table.num_T, table.material) == (836, 812, "ANEOS_iron")
    np.testing.assert_array_equal(swift.read(plain).u, table.u)
    written = plain.with_name("written.txt")
    swift.write(table, written)
    assert written.read_bytes() == plain.read_bytes()


def test_gzip_file_reads_as_the_plain_one(real_table, tmp_path):
    path = real_table("swift/CD21_HHe.txt")
    zipped = tmp_path / "CD21_HHe.txt.gz"
    zipped.write_bytes(gzip.compress(path.read_bytes()))
    np.testing.assert_array_equal(flat(swift.read(zipped)), flat(swift.read(path)))


def test_identifies_swift_tables_and_not_hm80(real_table):
    sesame = real_table("swift/SESAME_iron_2140.txt")
    hm80 = real_table("swift/HM80_ice.txt")
    assert swift.identify(sesame, read_head(sesame))
    assert not swift.identify(hm80, read_head(hm80))
    assert registry.detect(sesame).name == "swift"


# --- writing hand-made tables -------------------------------------------------------------------
def small_table(**changes) -> SesameTable:
    values = {
        "rho": np.array([0.0, 1.5]),
        "T": np.array([0.0, 300.0]),
        "u": np.array([[1.0, -0.0], [math.inf, 6.13162075e108]]),
        "P": np.array([[-1e-300, 2.0], [3.0, math.nan]]),
        "c": np.full((2, 2), 5.0),
        "s": np.full((2, 2), 7.0),
        "version_date": 20220714,
        "material": "custom_0",
    }
    values.update(changes)
    return SesameTable(**values)


def test_written_numbers_read_back_exactly(tmp_path):
    table = small_table()
    swift.write(table, tmp_path / "t.txt")
    back = swift.read(tmp_path / "t.txt")
    for name in ("rho", "T", "u", "P", "c", "s"):
        expected = np.array([float(f"{v:.8e}") for v in getattr(table, name).ravel()])
        np.testing.assert_array_equal(getattr(back, name).ravel(), expected)
    assert np.signbit(back.u[0, 1])
    assert back.header == swift.default_header("custom_0")


def test_written_layout_is_swift_s(tmp_path):
    swift.write(small_table(), tmp_path / "t.txt")
    lines = (tmp_path / "t.txt").read_text().split("\n")
    assert lines[12:16] == [
        "20220714 ",
        "2 2 ",
        "0.00000000e+00 1.50000000e+00 ",
        "0.00000000e+00 3.00000000e+02 ",
    ]
    assert lines[16] == "1.00000000e+00 -1.00000000e-300 5.00000000e+00 7.00000000e+00 "
    assert lines[17] == "inf 3.00000000e+00 5.00000000e+00 7.00000000e+00 "
    assert lines[19] == "6.13162075e+108 nan 5.00000000e+00 7.00000000e+00 "
    assert lines[20:] == [""]


def test_write_refuses_a_header_of_the_wrong_length(tmp_path):
    with pytest.raises(FormatError, match="12 header lines"):
        swift.write(small_table(header=("# Material x",)), tmp_path / "t.txt")


# --- malformed files -----------------------------------------------------------------------------
@pytest.fixture
def good_text(real_table) -> list[str]:
    return real_table("swift/SESAME_basalt_7530.txt").read_text().split("\n")


def write_lines(tmp_path, lines) -> Path:
    path = tmp_path / "bad.txt"
    path.write_text("\n".join(lines))
    return path


def read_error(path: Path, **options) -> FormatError:
    with pytest.raises(FormatError) as caught:
        swift.read(path, **options)
    assert str(path) in str(caught.value)
    return caught.value


def test_error_names_a_non_numeric_token_and_its_line(tmp_path, good_text):
    good_text[99] = good_text[99].replace("e", "x", 1)
    error = read_error(write_lines(tmp_path, good_text))
    assert error.line == 100
    assert "expected a number" in error.reason
    assert "of row 84" in error.reason


def test_error_for_a_bad_token_in_a_grid(tmp_path, good_text):
    good_text[14] = good_text[14].replace("2.86800000e-03", "2.868OOOOOe-03")
    error = read_error(write_lines(tmp_path, good_text))
    assert (error.line, "rho[1]" in error.reason) == (15, True)


def test_error_for_too_few_numbers_names_the_last_line(tmp_path, good_text):
    cut = [*good_text[:1000], " ".join(good_text[1000].split()[:3])]
    error = read_error(write_lines(tmp_path, cut))
    assert error.line == 1001
    assert "too few numbers" in error.reason
    assert "s[" in error.reason


def test_error_for_extra_numbers_unless_allowed(tmp_path, good_text):
    extra = [*good_text[:-1], "1.0 2.0", ""]
    path = write_lines(tmp_path, extra)
    error = read_error(path)
    assert error.line == len(good_text)
    assert "after the end of the table" in error.reason
    table = swift.read(path, allow_trailing=True)
    assert (table.meta["trailing_numbers"], table.meta["trailing_line"]) == ("2", str(error.line))


def test_error_when_the_counts_disagree_with_the_grid_line(tmp_path, good_text):
    good_text[13] = "72 37 "  # the rho grid line holds 71 numbers
    error = read_error(write_lines(tmp_path, good_text))
    assert "rho grid line holds 71 numbers, num_rho is 72" in error.reason


@pytest.mark.parametrize(
    ("line", "text", "expected_line", "words"),
    [
        (11, "not a comment", 12, "header line 12 of 12 to start with '#'"),
        (12, "2022-07-14", 13, "version_date to be an integer"),
        (13, "71", 15, "num_T to be an integer"),
        (13, "71 1", 14, "num_T must be at least 2"),
    ],
    ids=["header", "version_date", "missing count", "small count"],
)
def test_error_for_a_bad_header_or_counts(tmp_path, good_text, line, text, expected_line, words):
    good_text[line] = text
    error = read_error(write_lines(tmp_path, good_text))
    assert (error.line, words in error.reason) == (expected_line, True)


def test_error_for_a_file_with_too_few_lines(tmp_path):
    path = tmp_path / "short.txt"
    path.write_text("# Material x\n# two\n# three")
    error = read_error(path)
    assert error.line == 3
    assert "only 3 lines" in error.reason


def test_hm80_text_read_as_swift_names_line_12(real_table):
    error = read_error(real_table("swift/HM80_ice.txt"))
    assert error.line == 12


def test_error_for_a_broken_gzip_file(tmp_path, real_table):
    data = gzip.compress(real_table("swift/SESAME_iron_2140.txt").read_bytes())
    (tmp_path / "broken.txt.gz").write_bytes(data[: len(data) // 2])
    assert "gzip" in read_error(tmp_path / "broken.txt.gz").reason


def test_other_number_forms_parse_as_float_does(tmp_path):
    # not SWIFT's %.8e: the general path, still equal to float() of each token
    rows = ("1 2 3 4", "-5e-3 +6 7 8", "9 10 11 1e400", "nan -inf 0.1 .2")
    lines = (*swift.default_header("x"), "20220714", "2 2", "0 1.5", "1E2\t300.", *rows)
    path = tmp_path / "other.txt"
    path.write_text("\n".join(lines) + "\n")
    table = swift.read(path)
    np.testing.assert_array_equal(table.T, [100.0, 300.0])
    np.testing.assert_array_equal(table.u[:, 0], [1.0, -5e-3])
    np.testing.assert_array_equal(table.s, [[4.0, math.inf], [8.0, 0.2]])
    assert math.isnan(table.u[1, 1])
    assert table.u[0, 1] == 9.0


# --- the fast decoder -----------------------------------------------------------------------------
def padded(text: str) -> bytearray:
    data = bytearray(text.encode())
    return data + b" " * 32


def test_fast_decoder_is_exact_over_the_exponent_range():
    rng = np.random.default_rng(3)
    values = rng.uniform(1, 9.9, 4000) * 10.0 ** rng.integers(-320, 307, 4000)
    values *= rng.choice([-1.0, 1.0], 4000)
    values[:6] = [0.0, -0.0, 1e-14, 1e-15, 9.99999999e30, 1.0e31]
    tokens = [f"{v:.8e}" for v in values]
    separators = rng.choice([" ", "  ", " \n", "\t", " \r\n", "\n"], len(tokens))
    text = " " * 16 + "".join(t + s for t, s in zip(tokens, separators, strict=True))
    got = swift_numbers.decode_fixed(padded(text), 0, len(text), len(tokens))
    assert got is not None  # every token has the fixed form
    expected = np.array([float(t) for t in tokens])
    np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(np.signbit(got), np.signbit(expected))


@pytest.mark.parametrize(
    "token",
    [
        "1.00000000e+0a",
        "1.0000000e+00",
        "--1.00000000e+00",
        "1.00000000e+00x",
        "1.00000000e+00-1.00000000e+00",
        "1.00000000E+00",
        "1.000000000e+00",
        "1,00000000e+00",
        "1.0000000:e+00",
        "1.00000000e+:0",
        "+1.00000000e+00",
        "1.00000000e+00\x00",
    ],
)
def test_fast_decoder_leaves_other_tokens_to_the_general_path(token):
    def decode(middle):
        text = f"{' ' * 16}2.50000000e+00 {middle} -3.50000000e+00 \n"
        return swift_numbers.decode_fixed(padded(text), 0, len(text), 3)

    np.testing.assert_array_equal(decode("-1.00000000e+00"), [2.5, -1.0, -3.5])
    assert decode(token) is None


def test_real_tables_take_the_fast_path(real_table):
    path = real_table("swift/CD21_HHe.txt")  # holds a three-digit exponent
    buf, size = swift_grammar.load(path)
    scan = swift_grammar.scan_text(buf, size, swift_grammar.SESAME_KIND)
    numbers = scan.pending[1]  # where the numbers after num_rho num_T start
    count = scan.table.num_rho + scan.table.num_T + 4 * scan.table.num_rho * scan.table.num_T
    assert swift_numbers.decode_fixed(buf, numbers, size, count) is not None


@pytest.mark.parametrize(("middle", "accepted"), [("   \n  ", True), ("  x  ", False), (" x", False)])
def test_fast_decoder_checks_the_bytes_between_tokens(middle, accepted):
    text = f"{' ' * 16}2.50000000e+00{middle}-3.50000000e+00 \n"
    decoded = swift_numbers.decode_fixed(padded(text), 0, len(text), 2)
    assert (decoded is not None) == accepted


def test_error_for_corrupt_gzip_data(tmp_path, real_table):
    data = bytearray(gzip.compress(real_table("swift/SESAME_iron_2140.txt").read_bytes()))
    data[40:60] = bytes(20)  # damage the deflate stream, not the length
    (tmp_path / "corrupt.txt.gz").write_bytes(bytes(data))
    assert "gzip" in read_error(tmp_path / "corrupt.txt.gz").reason


@pytest.mark.parametrize("tail", [b"", b"\n", b" \n\t\r\n", b"\n" * 9000 + b" " * 5000])
@pytest.mark.parametrize("start", [0, 3])
def test_text_end_is_the_length_rstrip_keeps(tail, start):
    body = b"1 2\n3.0e+00 4\n" * 700 + b"x"
    for text in (body + tail, tail):
        buf = bytearray(text)
        expected = start + len(bytes(buf[start:]).rstrip(b" \t\n\r\v\f")) if len(buf) > start else start
        assert swift_numbers._text_end(buf, start, len(buf), chunk=4096) == expected
        assert swift_numbers._text_end(buf, start, len(buf), chunk=7) == expected
