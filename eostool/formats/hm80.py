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
fscanf, the reader takes the numbers after the header as one whitespace-separated stream.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from eostool import materials
from eostool.errors import FormatError
from eostool.files import read_bytes
from eostool.formats.registry import FormatSpec
from eostool.model import HM80Table

NUM_HEADER_LINES = 11
#: Longest header line (characters, without the line end) that SWIFT's 100-byte fgets reads whole.
MAX_HEADER_CHARS = 98
_INT = re.compile(r"[+-]?\d+")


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


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def identify(path: Path, head: bytes) -> bool:
    """Whether ``head`` starts like an HM80 table: 11 '#' lines ('# Material' first), an integer
    version_date line, then a line of 6 numbers (SESAME-style text has 12 header lines instead)."""
    lines = head.decode("latin-1").split("\n")
    if len(lines) < NUM_HEADER_LINES + 2:
        return False
    header = lines[:NUM_HEADER_LINES]
    if not header[0].lstrip().startswith("# Material"):
        return False
    if not all(line.startswith("#") for line in header):
        return False
    version = lines[NUM_HEADER_LINES].split()
    grid = lines[NUM_HEADER_LINES + 1].split()
    return (
        len(version) == 1
        and bool(_INT.fullmatch(version[0]))
        and len(grid) == 6
        and all(_is_number(token) for token in grid)
    )


class _Body:
    """The lines after the header, with the means to say which line a token came from."""

    def __init__(self, text: str, first_line: int):
        self.text = text
        self.first_line = first_line
        self.tokens = text.split()

    def line_of(self, index: int) -> int:
        """The 1-based file line holding token ``index`` (the last line with a token when past
        the end)."""
        count = 0
        last = self.first_line
        for line_no, line in enumerate(self.text.split("\n"), start=self.first_line):
            found = len(line.split())
            if found:
                last = line_no
            count += found
            if count > index:
                return line_no
        return last


def _split_header(text: str, path: Path) -> tuple[tuple[str, ...], str]:
    lines = text.split("\n", NUM_HEADER_LINES)
    if len(lines) <= NUM_HEADER_LINES:
        msg = (
            f"expected {NUM_HEADER_LINES} header lines, then version_date and the grid line; "
            f"the file has only {text.count(chr(10)) + 1} lines"
        )
        raise FormatError(msg, path, len(lines))
    header = tuple(line.removesuffix("\r") for line in lines[:NUM_HEADER_LINES])
    return header, lines[NUM_HEADER_LINES]


def _int_token(body: _Body, index: int, what: str, path: Path) -> int:
    token = body.tokens[index]
    if not _INT.fullmatch(token):
        msg = f"expected {what} (an integer), found {token!r}"
        raise FormatError(msg, path, body.line_of(index))
    return int(token)


def _float_token(body: _Body, index: int, what: str, path: Path) -> float:
    token = body.tokens[index]
    try:
        return float(token)
    except ValueError:
        msg = f"expected {what} (a number), found {token!r}"
        raise FormatError(msg, path, body.line_of(index)) from None


def parse(text: str, path: str | Path = "<text>") -> HM80Table:
    """Parse the text of an HM80 table file (see the module docstring); errors name file and line."""
    path = Path(path)
    header, rest = _split_header(text, path)
    body = _Body(rest, NUM_HEADER_LINES + 1)
    tokens = body.tokens
    if len(tokens) < 7:
        msg = (
            "expected version_date, then 'log_rho_min log_rho_max num_rho log_u_min log_u_max "
            f"num_u', found {len(tokens)} numbers after the header"
        )
        raise FormatError(msg, path, body.line_of(len(tokens)))
    version_date = _int_token(body, 0, "version_date", path)
    log_rho_min = _float_token(body, 1, "log_rho_min", path)
    log_rho_max = _float_token(body, 2, "log_rho_max", path)
    num_rho = _int_token(body, 3, "num_rho", path)
    log_u_min = _float_token(body, 4, "log_u_min", path)
    log_u_max = _float_token(body, 5, "log_u_max", path)
    num_u = _int_token(body, 6, "num_u", path)
    if num_rho < 2 or num_u < 2:
        msg = f"num_rho and num_u must be at least 2, found {num_rho} and {num_u}"
        raise FormatError(msg, path, body.line_of(6))
    if not (log_rho_max > log_rho_min and log_u_max > log_u_min):
        msg = (
            f"the grid needs log_rho_max > log_rho_min and log_u_max > log_u_min, found "
            f"{log_rho_min}..{log_rho_max} and {log_u_min}..{log_u_max}"
        )
        raise FormatError(msg, path, body.line_of(6))
    size = num_rho * num_u
    data_tokens = tokens[7:]
    if len(data_tokens) != 2 * size:
        found = len(data_tokens)
        msg = (
            f"expected 2 x {num_rho} x {num_u} = {2 * size} numbers (the P block, then the T "
            f"block), found {found}"
        )
        where = body.line_of(7 + min(found, 2 * size))
        raise FormatError(msg, path, where)
    try:
        values = np.array(data_tokens, dtype=np.float64)
    except ValueError:
        bad = next(i for i, token in enumerate(data_tokens) if not _is_number(token))
        msg = f"expected a number, found {data_tokens[bad]!r}"
        raise FormatError(msg, path, body.line_of(7 + bad)) from None
    P = values[:size].reshape(num_rho, num_u)
    T = values[size:].reshape(num_rho, num_u)
    info = materials.by_material_line(header[0]) or materials.by_table_file(path)
    return HM80Table(
        log_rho_min=log_rho_min,
        log_rho_max=log_rho_max,
        log_u_min=log_u_min,
        log_u_max=log_u_max,
        P=P,
        T=T,
        version_date=version_date,
        header=header,
        material=info.name if info is not None else None,
        meta={"source": str(path), "source_format": "hm80"},
    )


def read(path: str | Path) -> HM80Table:
    """Read an HM80 text table (plain or gzip); P in Pa, T in K, grid ends as natural logs of SI."""
    path = Path(path)
    return parse(read_bytes(path).decode("latin-1"), path)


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
                f"with a 100-byte buffer, so at most {MAX_HEADER_CHARS} fit"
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
