"""LANL SESAME ASCII: read and write the standard record layout, several materials per file.

Each record (table) starts with an 80-column header card::

     0  9999   101   240   r    22481   102082   4                                 0

(a flag, 0 on the first record and 1 on the others; material ID; table ID; word count; the letter
``r``; creation and update dates, mmddyy; version; the flag again in column 80). The card's fields
are space-separated, so it is read as tokens (a field that outgrows its columns stays readable) and
written back in the columns above. Comment tables
101-199 hold that many characters of text in 80-character lines. Every other table holds that many
numbers, five to a line, each 15 (or 22) characters wide, followed by a 5-character mask of ``1`` for
each word present and ``0`` for each absent one (``11000`` on a last line of two words). Numbers are
Fortran ``E`` format; with a three-digit exponent Fortran drops the ``E`` (``1.00000000-100``), and
in the 15-character layout a negative number runs straight into the word before it, so words are
read by column, never by splitting on spaces. A card with flag 2 ends the file.

Table 201 holds mean Z, mean A, normal density (g/cm^3), solid bulk modulus (GPa) and exchange
coefficient; table 301 holds ``NR, NT, R(NR), T(NT), P(NR*NT), E(NR*NT)[, A(NR*NT)]`` with density
varying fastest, in g/cm^3, K, GPa, MJ/kg and MJ/kg. Every other table is kept as its raw words, so
that a LANL -> LANL write carries it through unchanged. No physics here: unit conversion and derived
quantities live in :mod:`eostool.convert.lanl`, which this module does not import.
"""

from __future__ import annotations

import logging
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from eostool.errors import FormatError, MaterialError, UnsupportedError
from eostool.files import read_bytes
from eostool.formats.registry import FormatSpec
from eostool.model import FloatArray

LOG = logging.getLogger("eostool")

WORDS_PER_LINE = 5
COMMENT_LINE_CHARS = 80
WORD_WIDTHS = (15, 22)
END_CARD = " 2" + " " * 77 + "2"
_CARD_FIELDS = (
    (2, "flag"),
    (6, "material_id"),
    (6, "table_id"),
    (6, "nwds"),
    (4, "kind"),
    (9, "created"),
    (9, "updated"),
    (4, "version"),
)
_IDENTIFY_RE = re.compile(r"^ ?[01] +\d+ +\d{3} +\d+(?: |$)")
_THREE_DIGIT_EXPONENT_RE = re.compile(r"E[+-]\d{3}")
_FORTRAN_EXPONENT_RE = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d{1,3})\s*$")


@dataclass(eq=False)
class LanlRecord:
    """One table of one material: its header card fields and its words (or text, for 101-199).

    ``words`` are the numbers as written (LANL units); ``text`` the characters of a comment table.
    ``flag``, ``kind``, ``created``, ``updated``, ``version`` and ``tail`` (column 80) are the
    card's fields as read, so that a write reproduces the card. ``word_width`` is 15 or 22.
    ``line`` is the 1-based line of the card in the file it came from (None when built in memory).
    """

    material_id: int
    table_id: int
    words: FloatArray | None = None
    text: str | None = None
    flag: int = 1
    kind: str = "r"
    created: str = ""
    updated: str = ""
    version: str = ""
    tail: str = "1"
    word_width: int = 15
    line: int | None = None

    @property
    def is_comment(self) -> bool:
        return is_comment_table(self.table_id)

    @property
    def nwds(self) -> int:
        """The word count the card gives: characters for a comment table, numbers otherwise."""
        if self.is_comment:
            return len(self.text or "")
        return 0 if self.words is None else int(self.words.size)


@dataclass(frozen=True)
class Table201:
    """Table 201: mean atomic number, mean atomic mass, normal density (g/cm^3), bulk modulus (GPa),
    exchange coefficient, as the file gives them."""

    z_mean: float
    a_mean: float
    rho0: float
    bulk_modulus: float
    exchange_coefficient: float


@dataclass(eq=False)
class Table301:
    """Table 301 on its (rho, T) grid: ``rho`` (g/cm^3, (NR,)), ``T`` (K, (NT,)); ``P`` (GPa),
    ``E`` (MJ/kg) and ``A`` (free energy, MJ/kg, or None when absent) of shape (NR, NT),
    indexed ``[i_rho, i_T]``."""

    rho: FloatArray
    T: FloatArray
    P: FloatArray
    E: FloatArray
    A: FloatArray | None = None


@dataclass(eq=False)
class LanlMaterial:
    """All the tables of one material, in file order.

    ``extra`` holds grid arrays beyond the standard tables, in their source units and shape
    (NR, NT): the Stewart reader puts the EXT file's ``s`` (MJ/K/kg), ``c_s`` (cm/s), ``c_v``
    (MJ/K/kg) and ``phase`` there. ``meta`` holds provenance strings.
    """

    material_id: int
    records: list[LanlRecord] = field(default_factory=list)
    extra: dict[str, FloatArray] = field(default_factory=dict)
    meta: dict[str, str] = field(default_factory=dict)

    @property
    def table_ids(self) -> list[int]:
        return [r.table_id for r in self.records]

    def record(self, table_id: int) -> LanlRecord | None:
        """The first record with this table ID, or None."""
        return next((r for r in self.records if r.table_id == table_id), None)

    @property
    def comments(self) -> dict[int, str]:
        """The text of the comment tables (101-199), by table ID."""
        return {r.table_id: r.text or "" for r in self.records if r.is_comment}

    def table_201(self) -> Table201 | None:
        record = self.record(201)
        if record is None or record.words is None:
            return None
        return Table201(*(float(w) for w in record.words[:5]))

    def table_301(self) -> Table301 | None:
        record = self.record(301)
        if record is None or record.words is None:
            return None
        rho, T, arrays = decode_grid_table(record.words)
        return Table301(rho, T, arrays[0], arrays[1], arrays[2] if len(arrays) > 2 else None)


@dataclass(eq=False)
class LanlFile:
    """The materials of a LANL SESAME ASCII file (or of a Stewart-style pair), by material ID.

    ``end_card`` is the final flag-2 card as read (None when the file had none); ``source_format``
    is "lanl" or "stewart"; ``path`` the file it came from.
    """

    materials: dict[int, LanlMaterial]
    path: Path | None = None
    source_format: str = "lanl"
    end_card: str | None = END_CARD

    @property
    def material_ids(self) -> list[int]:
        return list(self.materials)

    def material(self, material_id: int | str | None = None) -> LanlMaterial:
        """One material: the one asked for, or the only one. Errors list the IDs present."""
        where = f"{self.path}: " if self.path else ""
        present = ", ".join(str(i) for i in self.materials) or "none"
        if material_id is None:
            if len(self.materials) == 1:
                return next(iter(self.materials.values()))
            msg = f"{where}the file holds several materials ({present}); choose one as material_id=ID"
            raise MaterialError(msg, argument="material_id")
        key = _material_key(material_id)
        if key not in self.materials:
            msg = f"{where}no material {key} in the file; it holds materials {present}"
            raise MaterialError(msg)
        return self.materials[key]

    def select(self, material_id: int | str) -> LanlFile:
        """A LanlFile holding only the given material."""
        chosen = self.material(material_id)
        return LanlFile({chosen.material_id: chosen}, self.path, self.source_format, self.end_card)

    def dropped_tables(self, material_id: int | str | None = None) -> list[int]:
        """Table IDs of the material that a conversion to a SWIFT-style table does not carry:
        every table but 201 (reported in the header) and 301 (the data)."""
        return [t for t in self.material(material_id).table_ids if t not in (201, 301)]


def is_comment_table(table_id: int) -> bool:
    """Whether a table ID is a comment (text) table, 101-199."""
    return 101 <= table_id <= 199


def _material_key(material_id: int | str) -> int:
    try:
        return int(material_id)
    except (TypeError, ValueError) as err:
        msg = f"material ID must be an integer, got {material_id!r}"
        raise MaterialError(msg) from err


# ---------------------------------------------------------------------------------------------
# Grid tables (301 and its relatives): words <-> arrays


def decode_grid_table(words: FloatArray) -> tuple[FloatArray, FloatArray, list[FloatArray]]:
    """Split ``NR, NT, R, T, F1, F2, ...`` (density fastest) into ``rho``, ``T`` and the arrays
    F_k of shape (NR, NT). A word count that does not fit is a ValueError saying why."""
    if words.size < 2:
        msg = f"a grid table needs NR and NT first, found {words.size} words"
        raise ValueError(msg)
    nr_word, nt_word = float(words[0]), float(words[1])
    if not (nr_word.is_integer() and nt_word.is_integer() and nr_word >= 1 and nt_word >= 1):
        msg = f"NR = {nr_word:g} and NT = {nt_word:g} are not positive whole numbers"
        raise ValueError(msg)
    nr, nt = int(nr_word), int(nt_word)
    body = words.size - 2 - nr - nt
    if body <= 0 or body % (nr * nt):
        msg = f"NR = {nr}, NT = {nt} need 2 + {nr} + {nt} + k * {nr * nt} words; the table has {words.size}"
        raise ValueError(msg)
    rho = words[2 : 2 + nr].copy()
    T = words[2 + nr : 2 + nr + nt].copy()
    start = 2 + nr + nt
    arrays = [
        words[start + k * nr * nt : start + (k + 1) * nr * nt].reshape(nt, nr).T.copy()
        for k in range(body // (nr * nt))
    ]
    return rho, T, arrays


def encode_grid_table(rho: FloatArray, T: FloatArray, arrays: list[FloatArray]) -> FloatArray:
    """The words of a grid table from ``rho`` (NR,), ``T`` (NT,) and arrays of shape (NR, NT)."""
    rho = np.asarray(rho, dtype=np.float64)
    T = np.asarray(T, dtype=np.float64)
    parts = [np.array([rho.size, T.size], dtype=np.float64), rho, T]
    for array in arrays:
        array = np.asarray(array, dtype=np.float64)
        if array.shape != (rho.size, T.size):
            msg = f"array of shape {array.shape} does not match the grid ({rho.size}, {T.size})"
            raise ValueError(msg)
        parts.append(array.T.ravel())
    return np.concatenate(parts)


# ---------------------------------------------------------------------------------------------
# Reading


def split_lines(data: bytes) -> list[str]:
    """The lines of a text file (latin-1), without line ends; a final line end adds no line."""
    text = data.decode("latin-1")
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return [line[:-1] if line.endswith("\r") else line for line in lines]


def parse_word(word: str) -> float:
    """One number as Fortran writes it: ``1.0E+00``, ``1.0D+00`` or ``1.0-100`` (no ``E``)."""
    try:
        return float(word)
    except ValueError:
        pass
    text = word.strip().replace("D", "E").replace("d", "E")
    match = _FORTRAN_EXPONENT_RE.match(text)
    if match:
        text = f"{match.group(1)}E{match.group(2)}"
    return float(text)


def read_fixed_words(
    lines: list[str], start: int, nwds: int, width: int, path: Path, what: str
) -> FloatArray:
    """``nwds`` numbers of ``width`` characters, five to a line, from ``lines[start:]``.

    Columns past the words (the mask) are ignored. Errors name the file, the line and ``what``.
    """
    nlines = math.ceil(nwds / WORDS_PER_LINE)
    if start + nlines > len(lines):
        msg = f"file ends inside {what}: expected {nwds} words on {nlines} lines, found {len(lines) - start}"
        raise FormatError(msg, path, len(lines))
    pieces = []
    for j in range(nlines):
        line = lines[start + j]
        k = min(WORDS_PER_LINE, nwds - WORDS_PER_LINE * j)
        if len(line) < k * width:
            msg = (
                f"expected {k} words of {width} characters in {what}, found a line of {len(line)} characters"
            )
            raise FormatError(msg, path, start + j + 1)
        pieces.append(line[: k * width])
    joined = "".join(pieces)
    chunks = [joined[p : p + width] for p in range(0, nwds * width, width)]
    try:
        return np.array(chunks, dtype=str).astype(np.float64)
    except ValueError:
        pass
    values = np.empty(nwds)
    for i, chunk in enumerate(chunks):
        try:
            values[i] = parse_word(chunk)
        except ValueError as err:
            column = (i % WORDS_PER_LINE) * width + 1
            msg = (
                f"column {column}: cannot read {chunk.strip() or '(blank)'!r} as a number "
                f"(word {i + 1} of {what})"
            )
            raise FormatError(msg, path, start + i // WORDS_PER_LINE + 1) from err
    return values


def _parse_card(line: str, path: Path, lineno: int) -> dict[str, Any]:
    tokens = line.split()
    try:
        numbers = [int(t) for t in tokens[:4]]
    except ValueError:
        numbers = []
    if tokens[:1] == ["2"]:
        return {"flag": 2}
    if len(numbers) < 4 or numbers[0] not in (0, 1) or numbers[3] < 0:
        msg = (
            "expected a LANL SESAME header card (flag, material ID, table ID, word count, ...), "
            f"found {line.strip()[:48]!r}"
        )
        raise FormatError(msg, path, lineno)
    rest = tokens[4:] + [""] * max(0, 4 - len(tokens[4:]))
    return {
        "flag": numbers[0],
        "material_id": numbers[1],
        "table_id": numbers[2],
        "nwds": numbers[3],
        "kind": rest[0],
        "created": rest[1],
        "updated": rest[2],
        "version": rest[3],
        "tail": " ".join(tokens[8:]),
    }


def _detect_width(first_line: str, hint: int) -> int:
    if len(first_line) >= WORDS_PER_LINE * 22:
        return 22
    if len(first_line) >= WORDS_PER_LINE * 15:
        return 15
    return hint


def _read_comment(lines: list[str], start: int, nchar: int, path: Path, what: str) -> str:
    nlines = math.ceil(nchar / COMMENT_LINE_CHARS)
    if start + nlines > len(lines):
        msg = f"file ends inside {what}: expected {nchar} characters on {nlines} lines"
        raise FormatError(msg, path, len(lines))
    parts = []
    for j in range(nlines):
        line = lines[start + j]
        if len(line) > COMMENT_LINE_CHARS:
            msg = (
                f"comment line longer than {COMMENT_LINE_CHARS} characters in {what}; "
                "is its word count right?"
            )
            raise FormatError(msg, path, start + j + 1)
        take = min(COMMENT_LINE_CHARS, nchar - COMMENT_LINE_CHARS * j)
        parts.append(line[:take].ljust(take))
    return "".join(parts)


def _check_record(record: LanlRecord, path: Path) -> None:
    what = f"table {record.table_id} of material {record.material_id}"
    if record.table_id == 201 and record.nwds < 5:
        msg = f"{what} needs 5 words (Z, A, rho0, bulk modulus, exchange), has {record.nwds}"
        raise FormatError(msg, path, record.line)
    if record.table_id == 301 and record.words is not None:
        try:
            _, _, arrays = decode_grid_table(record.words)
        except ValueError as err:
            msg = f"{what}: {err}"
            raise FormatError(msg, path, record.line) from err
        if len(arrays) not in (2, 3):
            msg = f"{what} holds {len(arrays)} arrays on its grid; expected P, E and maybe A"
            raise FormatError(msg, path, record.line)


def parse(lines: list[str], path: Path, material_id: int | str | None = None) -> LanlFile:
    """A LanlFile from the lines of a LANL SESAME ASCII file (all materials, or just one)."""
    wanted = None if material_id is None else _material_key(material_id)
    materials: dict[int, LanlMaterial] = {}
    seen: list[int] = []
    end_card = None
    width = WORD_WIDTHS[0]
    i = 0
    while i < len(lines):
        line = lines[i]
        if not line.strip():
            i += 1
            continue
        card = _parse_card(line, path, i + 1)
        if card["flag"] == 2:
            end_card = line
            if any(rest.strip() for rest in lines[i + 1 :]):
                LOG.warning(
                    "%s: ignoring %d lines after the end card (line %d)", path, len(lines) - i - 1, i + 1
                )
            break
        mat_id, table_id, nwds = card["material_id"], card["table_id"], card["nwds"]
        if mat_id not in seen:
            seen.append(mat_id)
        what = f"table {table_id} of material {mat_id}"
        comment = is_comment_table(table_id)
        nlines = math.ceil(nwds / (COMMENT_LINE_CHARS if comment else WORDS_PER_LINE))
        if wanted is not None and mat_id != wanted:
            if i + 1 + nlines > len(lines):
                msg = f"file ends inside {what}: expected {nlines} more lines"
                raise FormatError(msg, path, len(lines))
            i += 1 + nlines
            continue
        record = LanlRecord(
            mat_id,
            table_id,
            flag=card["flag"],
            kind=card["kind"],
            created=card["created"],
            updated=card["updated"],
            version=card["version"],
            tail=card["tail"],
            line=i + 1,
        )
        if comment:
            record.text = _read_comment(lines, i + 1, nwds, path, what)
        elif nwds:
            width = _detect_width(lines[i + 1] if i + 1 < len(lines) else "", width)
            record.word_width = width
            record.words = read_fixed_words(lines, i + 1, nwds, width, path, what)
        else:
            record.words = np.empty(0)
        _check_record(record, path)
        materials.setdefault(mat_id, LanlMaterial(mat_id)).records.append(record)
        i += 1 + nlines
    if not seen:
        raise FormatError("no LANL SESAME header card found (empty file?)", path)
    if wanted is not None and wanted not in materials:
        msg = f"{path}: no material {wanted} in the file; it holds materials {', '.join(map(str, seen))}"
        raise MaterialError(msg)
    for mat in materials.values():
        mat.meta.setdefault("source", str(path))
    return LanlFile(materials, path=path, source_format="lanl", end_card=end_card)


def read(path: str | Path, material_id: int | str | None = None) -> LanlFile:
    """Read a LANL SESAME ASCII file: every material, or only ``material_id`` (an unknown ID is a
    MaterialError listing those present). Values stay in the file's units (g/cm^3, K, GPa, MJ/kg)."""
    path = Path(path)
    return parse(split_lines(read_bytes(path)), path, material_id)


def identify(path: Path, head: bytes) -> bool:
    """Whether the first non-blank line is a LANL SESAME header card."""
    text = head.decode("latin-1", "replace")
    for line in text.splitlines():
        if line.strip():
            return bool(_IDENTIFY_RE.match(line))
    return False


# ---------------------------------------------------------------------------------------------
# Writing


def format_word(value: float, width: int) -> str:
    """``value`` in Fortran ``E`` format of ``width`` characters (``width - 7`` decimals); a
    three-digit exponent drops the ``E`` as Fortran does (``1.00000000-100``)."""
    text = f"{value:.{width - 7}E}"
    mantissa, sep, exponent = text.partition("E")
    if sep and len(exponent) > 3:
        text = mantissa + exponent
    return text.rjust(width)


def format_words(words: FloatArray, width: int, mask: bool = True) -> list[str]:
    """Lines of five ``width``-character words, each followed by its mask (``11100``) if ``mask``."""
    values = np.asarray(words, dtype=np.float64).tolist()
    text = (f"%{width}.{width - 7}E" * len(values)) % tuple(values)
    if len(text) == len(values) * width and not _THREE_DIGIT_EXPONENT_RE.search(text):
        # the common case, formatted in one call: every word took exactly ``width`` characters
        strings = [text[p : p + width] for p in range(0, len(text), width)]
    else:
        strings = [format_word(v, width) for v in values]
    lines = []
    for p in range(0, len(strings), WORDS_PER_LINE):
        group = strings[p : p + WORDS_PER_LINE]
        line = "".join(group)
        if mask:
            line = line.ljust(WORDS_PER_LINE * width) + "1" * len(group) + "0" * (5 - len(group))
        lines.append(line)
    return lines


def format_card(record: LanlRecord) -> str:
    """The 80-column header card of a record (fields that outgrow their columns widen the card)."""
    values = {
        "flag": record.flag,
        "material_id": record.material_id,
        "table_id": record.table_id,
        "nwds": record.nwds,
        "kind": record.kind or "r",
        "created": record.created,
        "updated": record.updated,
        "version": record.version,
    }
    card = ""
    for width, name in _CARD_FIELDS:
        text = str(values[name])
        card += text.rjust(width) if len(text) < width or not card else " " + text
    if not record.tail:
        return card.ljust(80)
    return card.ljust(79) + record.tail if len(card) < 79 else f"{card} {record.tail}"


def lines_of(lanl_file: LanlFile, word_width: int | None = None) -> list[str]:
    """The lines (without line ends) of ``lanl_file`` in LANL SESAME ASCII layout."""
    if word_width is not None and word_width not in WORD_WIDTHS:
        msg = f"LANL SESAME words are 15 or 22 characters wide, not {word_width}"
        raise UnsupportedError(msg)
    lines: list[str] = []
    for material in lanl_file.materials.values():
        for record in material.records:
            lines.append(format_card(record))
            if record.is_comment:
                text = record.text or ""
                lines += [text[p : p + COMMENT_LINE_CHARS] for p in range(0, len(text), COMMENT_LINE_CHARS)]
            elif record.words is not None and record.words.size:
                width = word_width or (
                    record.word_width if record.word_width in WORD_WIDTHS else WORD_WIDTHS[0]
                )
                lines += format_words(record.words, width)
    if lanl_file.end_card is not None:
        lines.append(lanl_file.end_card)
    return lines


def write(
    lanl_file: LanlFile, path: str | Path, word_width: int | None = None, material_id: int | str | None = None
) -> None:
    """Write ``lanl_file`` (or its material ``material_id``) to ``path`` in LANL SESAME ASCII layout.
    ``word_width`` (15 or 22) overrides the width each record was read with. A SWIFT-style table is
    converted first, by :func:`eostool.convert.lanl.from_sesame_table`."""
    if material_id is not None:
        lanl_file = lanl_file.select(material_id)
    text = "\n".join(lines_of(lanl_file, word_width)) + "\n"
    with Path(path).open("w", encoding="latin-1", newline="\n") as out:
        out.write(text)


SPEC = FormatSpec(
    name="lanl",
    description="LANL SESAME ASCII (201/301 tables, g/cm^3, K, GPa, MJ/kg)",
    suffixes=(".ses", ".sesame"),
    identify=identify,
    read=read,
    write=write,
    table_types=(LanlFile,),
)
