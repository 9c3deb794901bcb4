"""SWIFT's SESAME-style text tables (SESAME, ANEOS, AQUA, CMS19, CD21 and custom tables).

Layout, as SWIFT's ``load_table_SESAME`` (``src/equation_of_state/planetary/sesame.h``) reads it::

    12 header lines          skipped by SWIFT; eostool expects each to start with '#'
    version_date             an integer (YYYYMMDD), written "20220714 "
    num_rho num_T            written "101 23 "
    rho[0] ... rho[num_rho-1]          kg/m^3, one line
    T[0] ... T[num_T-1]                K, one line
    u P c s                  num_rho * num_T rows (J/kg, Pa, m/s, J/K/kg), rho varying fastest:
                             row k holds i_rho = k % num_rho, i_T = k // num_rho

SWIFT reads everything after the header with ``fscanf``, so the reader takes the numbers as one
whitespace-separated stream and does not rely on line breaks. Every number in SWIFT's files is
``%.8e`` followed by one space, each line ending in ``" \\n"``; the writer does the same and keeps the
header lines as read, so that ``write(read(f))`` reproduces SWIFT's files byte for byte.

Reading goes through the one grammar of SWIFT text, :mod:`eostool.formats.swift_grammar`, which
validation uses too: :func:`read` raises on its first error. Numbers after the table: SWIFT never
reads them. eostool rejects them (a wrong ``num_rho`` or ``num_T`` is the usual cause) unless
``read(path, allow_trailing=True)``, which keeps the table and records their count and first line in
``meta["trailing_numbers"]`` and ``meta["trailing_line"]``. The numbers are decoded by the vectorised
parser of :mod:`eostool.formats.swift_numbers`; values always equal ``float(token)``.
"""

from __future__ import annotations

from pathlib import Path
from typing import cast

import numpy as np

from eostool import materials
from eostool.errors import FormatError
from eostool.formats import swift_grammar
from eostool.formats.registry import FormatSpec
from eostool.model import SesameTable

#: Header lines SWIFT skips (the grammar's constant, named here for writers).
NUM_HEADER_LINES = swift_grammar.SESAME_HEADER_LINES


def default_header(material: str | None) -> tuple[str, ...]:
    """The 12 header lines eostool writes when a table has none (those of SWIFT's own files)."""
    return (
        f"# Material {material or 'unknown'}",
        "# version_date                                                (YYYYMMDD)",
        "# num_rho  num_T",
        "# rho[0]   rho[1]  ...  rho[num_rho-1]                        (kg/m^3)",
        "# T[0]     T[1]    ...  T[num_T-1]                            (K)",
        "# u[0, 0]                 P[0, 0]     c[0, 0]     s[0, 0]     (J/kg, Pa, m/s, J/K/kg)",
        "# u[1, 0]                 ...         ...         ...",
        "# ...                     ...         ...         ...",
        "# u[num_rho-1, 0]         ...         ...         ...",
        "# u[0, 1]                 ...         ...         ...",
        "# ...                     ...         ...         ...",
        "# u[num_rho-1, num_T-1]   ...         ...         s[num_rho-1, num_T-1]",
    )


#: SWIFT's readers use 100-byte line buffers; eostool's header notes stay under that.
HEADER_NOTE_CHARS = swift_grammar.SWIFT_LINE_BUFFER - 1


def header_with_notes(material: str, notes: list[str]) -> tuple[str, ...]:
    """SWIFT's 12 header lines for ``material`` with lines 9-11 replaced by up to three
    ``# eostool: <note>`` lines (what was derived, where the table came from)."""
    lines = [f"# eostool: {n}" if n else "#" for n in [*notes, "", "", ""][:3]]
    lines = [n if len(n) <= HEADER_NOTE_CHARS else n[: HEADER_NOTE_CHARS - 3] + "..." for n in lines]
    base = default_header(material)
    return (*base[:8], *lines, base[11])


# ---------------------------------------------------------------------------------------------
# Recognising and reading
# ---------------------------------------------------------------------------------------------
def identify(path: Path, head: bytes) -> bool:
    """Whether ``head`` starts like a SWIFT SESAME-style table: 12 '#' lines ('# Material' first),
    a line holding one integer (version_date), then a line of two integers (num_rho num_T).

    HM80 text has 11 header lines and a 6-number grid line, so it never matches.
    """
    return swift_grammar.identify(path, head, swift_grammar.SESAME_KIND)


def read(path: str | Path, *, allow_trailing: bool = False) -> SesameTable:
    """Read a SWIFT SESAME-style table (plain or gzip) into a :class:`SesameTable` (SI units).

    A malformed file raises :class:`FormatError` naming the file and the line of its first error.
    Numbers after the table are an error unless ``allow_trailing`` (see the module docstring).
    """
    path = Path(path)
    scan = swift_grammar.read_text(path, swift_grammar.SESAME_KIND, allow_trailing=allow_trailing)
    table = cast(SesameTable, scan.table)  # the SESAME-style scan builds one, or raises
    info = materials.by_table_file(path) or materials.by_material_line(table.header[0])
    table.material = info.name if info is not None else None
    table.meta = {"source": str(path)}
    if scan.trailing is not None:
        table.meta["trailing_numbers"] = str(scan.trailing[0])
        table.meta["trailing_line"] = str(scan.trailing[1])
    return table


# ---------------------------------------------------------------------------------------------
# Writing
# ---------------------------------------------------------------------------------------------
_ROWS_PER_BLOCK = 50_000


def write(table: SesameTable, path: str | Path) -> None:
    """Write ``table`` as SWIFT SESAME-style text (``%.8e`` numbers, header lines as stored).

    A table without a header gets :func:`default_header`. Use
    :func:`eostool.formats.registry.write_table` for an atomic write that never overwrites
    without ``force``.
    """
    path = Path(path)
    header = tuple(table.header) or default_header(table.material)
    if len(header) != NUM_HEADER_LINES:
        msg = f"a SWIFT table needs exactly {NUM_HEADER_LINES} header lines, this one has {len(header)}"
        raise FormatError(msg, path)
    for number, line in enumerate(header, start=1):
        if not line.startswith("#") or "\n" in line or "\r" in line:
            msg = f"header line {number} must be one line starting with '#', got {line!r}"
            raise FormatError(msg, path)
    num_rho, num_T = table.num_rho, table.num_T
    shape = (num_rho, num_T)
    for name in ("u", "P", "c", "s"):
        if np.shape(getattr(table, name)) != shape:
            msg = f"{name} has shape {np.shape(getattr(table, name))}, the grids need {shape}"
            raise FormatError(msg, path)
    rows = np.stack(
        [np.asarray(getattr(table, name), dtype=np.float64).T for name in ("u", "P", "c", "s")], axis=-1
    ).reshape(-1, 4)
    with path.open("wb") as handle:
        text = "".join(line + "\n" for line in header)
        handle.write(text.encode("utf-8", "surrogateescape"))
        handle.write(f"{int(table.version_date)} \n{num_rho} {num_T} \n".encode())
        for grid in (table.rho, table.T):
            grid = np.asarray(grid, dtype=np.float64)
            handle.write(((("%.8e " * grid.size) % tuple(grid.tolist())) + "\n").encode())
        for first in range(0, rows.shape[0], _ROWS_PER_BLOCK):
            block = rows[first : first + _ROWS_PER_BLOCK]
            handle.write(
                (("%.8e %.8e %.8e %.8e \n" * block.shape[0]) % tuple(block.ravel().tolist())).encode()
            )


SPEC = FormatSpec(
    name="swift",
    description="SWIFT SESAME-style text table (SESAME, ANEOS, AQUA, CMS19, CD21, custom)",
    suffixes=(".txt",),
    identify=identify,
    read=read,
    write=write,
    table_types=(SesameTable,),
)
