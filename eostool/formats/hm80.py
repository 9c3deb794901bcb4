"""HM80 text tables: SWIFT's Hubbard & MacFarlane (1980) format on a uniform (ln rho, ln u) grid.

Layout (SWIFT's ``load_table_HM80`` in ``src/equation_of_state/planetary/hm80.h``)::

    11 header lines             skipped by SWIFT with fgets and a 100-byte buffer, so each must be
                                at most 98 characters; eostool expects '#' lines, '# Material' first
    version_date                an integer, written "20230710 "
    log_rho_min log_rho_max num_rho log_u_min log_u_max num_u     natural logs of SI values
    P block                     num_rho lines of num_u pressures (Pa); u varies along a line
    T block                     num_rho lines of num_u temperatures (K), laid out the same way

Every number is written ``%.6e`` followed by one space, each line ending in ``" \\n"``, which is how
SWIFT's files are written, so that ``write(read(f))`` reproduces them byte for byte. Like SWIFT's
fscanf, the reader takes the numbers after the header as one whitespace-separated stream. Reading
goes through the one grammar of SWIFT text, :mod:`eostool.formats.swift_grammar` (validation uses it
too); a malformed file raises on its first error, with its line.
"""

from __future__ import annotations

from pathlib import Path
from typing import cast

import numpy as np

from eostool import materials
from eostool.errors import FormatError
from eostool.formats import swift_grammar
from eostool.formats.registry import FormatSpec
from eostool.formats.swift_numbers import padded
from eostool.model import HM80Table

#: Header lines SWIFT reads, and the longest one its fgets reads whole (the grammar's constants).
NUM_HEADER_LINES = swift_grammar.HM80_HEADER_LINES
MAX_HEADER_CHARS = swift_grammar.MAX_HEADER_CHARS


def default_header(material: str | None) -> tuple[str, ...]:
    """The 11 header lines eostool writes when a table has none (as SWIFT's own files have)."""
    return (
        f"# Material {material or 'unknown'}",
        "# version_date                                            (YYYYMMDD)",
        "# log_rho_min  log_rho_max  num_rho  log_u_min  log_u_max  num_u",
        "# P[0,0]         P[0,1]   ...   P[0,num_u]                (Pressures, Pa)",
        "# P[1,0]         ...      ...   P[1,num_u]",
        "# ...            ...      ...   ...",
        "# P[num_rho,0]   ...      ...   P[num_rho,num_u]",
        "# T[0,0]         T[0,1]   ...   T[0,num_u]                (Temperatures, K)",
        "# T[1,0]         ...      ...   T[1,num_u]",
        "# ...            ...      ...   ...",
        "# T[num_rho,0]   ...      ...   T[num_rho,num_u]",
    )


def identify(path: Path, head: bytes) -> bool:
    """Whether ``head`` starts like an HM80 table: 11 '#' lines ('# Material' first), an integer
    version_date line, then a line of 6 numbers (SESAME-style text has 12 header lines instead)."""
    return swift_grammar.identify(path, head, swift_grammar.HM80_KIND)


def _table(scan: swift_grammar.TextScan, path: Path) -> HM80Table:
    table = cast(HM80Table, scan.table)  # the HM80 scan builds one, or raises
    info = materials.by_material_line(table.header[0]) or materials.by_table_file(path)
    table.material = info.name if info is not None else None
    table.meta = {"source": str(path), "source_format": "hm80"}
    return table


def parse(text: str, path: str | Path = "<text>") -> HM80Table:
    """Parse the text of an HM80 table file (see the module docstring); errors name file and line."""
    path = Path(path)
    try:
        data = text.encode("latin-1")
    except UnicodeEncodeError as err:
        msg = f"HM80 text is latin-1; this text holds {text[err.start]!r}, which it cannot"
        raise FormatError(msg, path) from err
    scan = swift_grammar.scan_text(padded(data), len(data), swift_grammar.HM80_KIND)
    swift_grammar.raise_first_error(scan, path)
    return _table(scan, path)


def read(path: str | Path) -> HM80Table:
    """Read an HM80 text table (plain or gzip); P in Pa, T in K, grid ends as natural logs of SI."""
    path = Path(path)
    return _table(swift_grammar.read_text(path, swift_grammar.HM80_KIND), path)


def _check_header(header: tuple[str, ...], path: Path) -> None:
    if len(header) != NUM_HEADER_LINES:
        msg = (
            f"an HM80 table needs exactly {NUM_HEADER_LINES} header lines (SWIFT skips that "
            f"many), this table has {len(header)}"
        )
        raise FormatError(msg, path)
    for number, line in enumerate(header, start=1):
        if "\n" in line or "\r" in line:
            msg = f"header line {number} contains a line break"
            raise FormatError(msg, path)
        if len(line) > MAX_HEADER_CHARS:
            msg = (
                f"header line {number} has {len(line)} characters; SWIFT reads header lines "
                f"with a {swift_grammar.SWIFT_LINE_BUFFER}-byte buffer, so at most {MAX_HEADER_CHARS} fit"
            )
            raise FormatError(msg, path)


def format_table(table: HM80Table, path: str | Path = "<table>") -> bytes:
    """The bytes of ``table`` as an HM80 text file (see the module docstring)."""
    path = Path(path)
    header = tuple(table.header) or default_header(table.material)
    _check_header(header, path)
    P = np.asarray(table.P, dtype=np.float64)
    T = np.asarray(table.T, dtype=np.float64)
    if P.ndim != 2 or P.shape != T.shape:
        msg = f"P and T must be 2-d arrays of one shape, found {P.shape} and {T.shape}"
        raise FormatError(msg, path)
    num_rho, num_u = P.shape
    row = "%.6e " * num_u + "\n"
    parts = [
        "".join(line + "\n" for line in header),
        f"{int(table.version_date)} \n",
        f"{table.log_rho_min:.6e} {table.log_rho_max:.6e} {num_rho:d} "
        f"{table.log_u_min:.6e} {table.log_u_max:.6e} {num_u:d} \n",
        (row * num_rho) % tuple(P.ravel().tolist()),
        (row * num_rho) % tuple(T.ravel().tolist()),
    ]
    try:
        return "".join(parts).encode("latin-1")
    except UnicodeEncodeError as err:
        msg = f"the header holds a character that latin-1 text cannot hold ({err.reason})"
        raise FormatError(msg, path) from err


def write(table: HM80Table, path: str | Path) -> None:
    """Write ``table`` to ``path`` as HM80 text (``%.6e`` numbers, as SWIFT's files)."""
    path = Path(path)
    data = format_table(table, path)
    path.write_bytes(data)


SPEC = FormatSpec(
    name="hm80",
    description="SWIFT HM80 text table on a uniform (ln rho, ln u) grid",
    suffixes=(".txt",),
    identify=identify,
    read=read,
    write=write,
    table_types=(HM80Table,),
)
