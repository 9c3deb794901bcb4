"""The hostile corpus, part 3: warnings and plots, points files, misused options, bad tables, file
names that are not UTF-8."""

from __future__ import annotations

import gzip

from hostile_cases import (
    QUERY_T,
    TABLE,
    Case,
    T,
    _all_nan_table,
    _directory,
)
from hostile_helpers import sesame_with_value


def _table_with_planted_digest_fifo(path):
    """The table, changed long ago (so its digest would be noted), and a FIFO where the note of its
    digest goes (eostool.formats.cache._digest_note: <cache dir>/digests/<sha256 of the path>[:32])."""
    import hashlib
    import os

    path.write_bytes(TABLE)
    os.utime(path, ns=(1_600_000_000 * 10**9,) * 2)
    name = hashlib.sha256(str(path.resolve()).encode("utf-8", "surrogateescape")).hexdigest()[:32]
    notes = path.parent / "cache" / "digests"
    notes.mkdir(parents=True)
    os.mkfifo(notes / name)


IN_CASES = [
    # --- warnings and plots ------------------------------------------------------------------------
    Case(
        "plot-findings-small-table", ["plot", "findings", "{d}/t.txt", "-o", "{d}/f.png"], 0, "wrote", None, T
    ),
    Case(
        "query-overflow-no-raw-warning",
        ["query", "Til_iron", "--rho", "1e300,1e-300", "--u", "1e6,1e300"],
        0,
        "points give inf or nan",
        None,
    ),
    Case(
        "plot-isotherms-nan-temperature",
        ["plot", "isotherms", "Til_iron", "--T", "nan", "-o", "{d}/i.png"],
        2,
        "--T",
        "--T",
        absent=("unexpected", "Warning:"),
    ),
    Case(
        "plot-map-equal-levels",
        ["plot", "map", "Til_iron", "--levels", "1,1,1", "-o", "{d}/m.png"],
        2,
        "--levels",
        "--levels",
        absent=("unexpected", "Warning:"),
    ),
    Case(
        "plot-map-bad-mathtext",
        ["plot", "map", "Til_iron", "--title", "$x^$", "-o", "{d}/m.png"],
        1,
        "is not valid matplotlib mathtext",
        "title",
        absent=("unexpected", "Warning:"),
    ),
    Case(
        "plot-map-extreme-range",
        ["plot", "map", "Til_iron", "--rho-range", "1e-300:1e300", "-o", "{d}/m.png"],
        1,
        "spans 600 decades",
        "rho range",
        absent=("unexpected", "Warning:"),
    ),
    Case(
        "plot-isotherms-all-nan-table",
        ["plot", "isotherms", "{d}/n.txt", "--material", "SESAME_iron", "-o", "{d}/i.png"],
        1,
        "n.txt",
        "n.txt",
        {"n.txt": _all_nan_table()},
        absent=("unexpected", "Warning:"),
    ),
    # --- query --input -----------------------------------------------------------------------------
    Case(
        "csv-latin-1",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 3: not UTF-8 text",
        "p.csv",
        {"p.csv": "rho,u\n7800,1e6\n\xe9,1\n".encode("latin-1")},
    ),
    Case(
        "csv-128k-field",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 2: column rho",
        "p.csv",
        {"p.csv": b"rho,u\n" + b"1" * 131_073 + b",1\n"},
    ),
    Case(
        "csv-multiline-record",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 5: column rho: 'x'",
        "p.csv",
        {"p.csv": b'rho,u,note\n7800,1e6,"a\nb"\n7800,1e6,c\nx,1e6,d\n'},
    ),
    Case(
        "csv-nul-bytes",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "p.csv",
        "p.csv",
        {"p.csv": b"rho,u\n7800,1e6\n\0\0,1\n"},
    ),
    Case(
        "csv-empty",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "empty points file",
        "p.csv",
        {"p.csv": b""},
    ),
    Case(
        "csv-header-only",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "no points after the header row",
        "p.csv",
        {"p.csv": b"rho,u\n"},
    ),
    Case(
        "csv-no-rho",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "must include rho and u, or rho and T",
        "p.csv",
        {"p.csv": b"density,u\n7800,1e6\n"},
    ),
    Case(
        "csv-ragged",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 3: expected 2 columns",
        "p.csv",
        {"p.csv": b"rho,u\n7800,1e6\n7800\n"},
    ),
    Case(
        "csv-nan",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 2: column rho",
        "p.csv",
        {"p.csv": b"rho,u\nnan,1e6\n"},
    ),
    Case(
        "csv-negative-density",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "line 3: column rho",
        "p.csv",
        {"p.csv": b"rho,u\n7800,1e6\n-1,1e6\n"},
    ),
    Case(
        "csv-gzip-bomb",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        1,
        "not UTF-8 text",
        "p.csv",
        {"p.csv": gzip.compress(b"rho,u\n" + b"7800,1e6\n" * 300_000)},
        env={"EOSTOOL_MAX_BYTES": "1M"},
    ),
    Case(
        "csv-directory",
        ["query", "Til_iron", "--input", "{d}/p.csv"],
        2,
        "is a directory",
        "p.csv",
        {"p.csv": _directory},
    ),
    # --- options that are misuse (exit 2) -----------------------------------------------------------
    Case(
        "query-gamma-one",
        ["query", "idg_def", "--rho", "1", "--u", "1", "--gamma", "1"],
        2,
        "is not > 1",
        "--gamma",
    ),
    Case(
        "query-gamma-nan",
        ["query", "idg_def", "--rho", "1", "--u", "1", "--gamma", "nan"],
        2,
        "not a finite number",
        "--gamma",
    ),
    Case(
        "query-gamma-inf",
        ["query", "idg_def", "--rho", "1", "--u", "1", "--gamma", "inf"],
        2,
        "not a finite number",
        "--gamma",
    ),
    Case("query-rho-nan", ["query", "Til_iron", "--rho", "nan", "--u", "1"], 2, "finite", "--rho"),
    Case("query-rho-text", ["query", "Til_iron", "--rho", "lots", "--u", "1"], 2, "lots", "--rho"),
    Case(
        "convert-material-id-huge",
        ["convert", "{d}/t.txt", "--to", "lanl", "--material-id", "99999999999999999999", "-o", "{d}/x.ses"],
        2,
        "is not in the range 1<=x<=99999",
        "--material-id",
        T,
    ),
    Case(
        "convert-material-id-negative",
        ["convert", "{d}/t.txt", "--to", "lanl", "--material-id", "-5", "-o", "{d}/x.ses"],
        2,
        "is not in the range 1<=x<=99999",
        "--material-id",
        T,
    ),
    Case(
        "convert-material-id-zero",
        ["convert", "{d}/t.txt", "--to", "lanl", "--material-id", "0", "-o", "{d}/x.ses"],
        2,
        "is not in the range 1<=x<=99999",
        "--material-id",
        T,
    ),
    # --- bad tables, and what is said about them ------------------------------------------------------
    Case(
        "query-nan-table-warns",
        ["query", "SESAME_iron", "--table", "{d}/n.txt", *QUERY_T],
        0,
        "the table has non-finite values: P[2, 0] is nan",
        "n.txt",
        {"n.txt": sesame_with_value(2, 1, "nan").encode()},
    ),
    Case(
        "query-inf-table-warns",
        ["query", "SESAME_iron", "--table", "{d}/n.txt", *QUERY_T],
        0,
        "the table has non-finite values: u[0, 1] is inf",
        "n.txt",
        {"n.txt": sesame_with_value(3, 0, "inf").encode()},
    ),
    Case(
        "query-overflow-one-warning",
        ["query", "Til_iron", "--rho", "1e300", "--u", "1e6"],
        0,
        "1 of 1 points give inf or nan",
        None,
    ),
    Case(
        "query-binary-table",
        ["query", "SESAME_iron", "--table", "{d}/x.txt", *QUERY_T],
        1,
        "not a table eostool recognises",
        "x.txt",
        {"x.txt": bytes(range(256)) * 4},
    ),
    Case(
        "query-empty-table",
        ["query", "SESAME_iron", "--table", "{d}/x.txt", *QUERY_T],
        1,
        "x.txt",
        "x.txt",
        {"x.txt": b""},
    ),
    Case(
        "query-table-words",
        ["query", "SESAME_iron", "--table", "{d}/x.txt", *QUERY_T],
        1,
        "expected a number",
        "x.txt",
        {"x.txt": sesame_with_value(1, 2, "banana").encode()},
    ),
    Case(
        "query-table-truncated",
        ["query", "SESAME_iron", "--table", "{d}/x.txt", *QUERY_T],
        1,
        "x.txt",
        "x.txt",
        {"x.txt": TABLE[: len(TABLE) // 2]},
    ),
    Case(
        "validate-binary",
        ["validate", "{d}/x.txt"],
        1,
        "x.txt",
        "x.txt",
        {"x.txt": bytes(range(256)) * 4},
        stdout=True,
    ),
    Case(
        "convert-binary",
        ["convert", "{d}/x.txt", "-o", "{d}/x.h5"],
        1,
        "not a table eostool recognises",
        "x.txt",
        {"x.txt": bytes(range(256)) * 4},
    ),
    Case(
        "convert-truncated-gz",
        ["convert", "{d}/t.txt.gz", "-o", "{d}/x.h5"],
        1,
        "t.txt.gz",
        "t.txt.gz",
        {"t.txt.gz": gzip.compress(TABLE)[:-20]},
    ),
    Case(
        "query-directory-table",
        ["query", "SESAME_iron", "--table", "{d}/dir", *QUERY_T],
        2,
        "not a regular file",
        "dir",
        {"dir": _directory},
    ),
    Case("validate-missing", ["validate", "{d}/none.txt"], 2, "No such file", "none.txt", stdout=True),
    Case(
        "query-missing-table",
        ["query", "SESAME_iron", "--table", "{d}/none.txt", *QUERY_T],
        2,
        "none.txt",
        "none.txt",
    ),
    # --- file names that are not UTF-8 ------------------------------------------------------------------
    *[
        Case(
            f"non-utf8-name-{fmt}",
            ["validate", "{bad}", "-f", fmt, "-o", f"{{d}}/r.{fmt}"],
            0,
            "wrote the",
            f"r.{fmt}",
            {"bad\udcff.txt": TABLE},
        )
        for fmt in ("text", "junit", "github", "json")
    ],
    Case(
        "non-utf8-name-convert-h5",
        ["convert", "{bad}", "-o", "{d}/x.h5"],
        0,
        "",
        None,
        {"bad\udcff.txt": TABLE},
    ),
    Case(
        "non-utf8-name-query",
        ["query", "SESAME_iron", "--table", "{bad}", *QUERY_T],
        0,
        "",
        None,
        {"bad\udcff.txt": TABLE},
    ),
    Case(
        "non-utf8-name-bad-table",
        ["query", "SESAME_iron", "--table", "{bad}", *QUERY_T],
        1,
        "not a table eostool recognises",
        "bad",
        {"bad\udcff.txt": b"nonsense\n"},
    ),
    # a FIFO planted where the cache notes the table's digest: skipped, not read (it would block)
    Case(
        "cache-digest-note-fifo",
        ["query", "SESAME_iron", "--table", "{d}/t.txt", *QUERY_T],
        0,
        "P [Pa]",
        None,
        {"t.txt": _table_with_planted_digest_fifo},
        env={"EOSTOOL_CACHE_DIR": "cache"},  # (relative: the run's folder)
        stdout=True,
    ),
]
