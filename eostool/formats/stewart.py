"""Stewart-style SESAME tables (``NEW-SESAME-STD.TXT`` and ``NEW-SESAME-EXT.TXT``), read only.

Stewart's ANEOS tools (``eostable.py``'s ``writestdsesame`` and the C/Fortran drivers) write::

     INDEX     MATID =   5000   NWDS =        9
      5.00000000E+03  1.90802000E+05  1.90802000E+05  1.00000000E+00  2.00000000E+00
      2.01000000E+02  3.01000000E+02  5.00000000E+00  3.00170000E+04
     RECORD     TYPE =  201     NWDS =        5
      ... FMN (Z), FMW (A), R0REF (g/cm^3), K0REF, T0REF (K)
     RECORD     TYPE =  301     NWDS =    30017
      ... NR, NT, rho(NR), T(NT), then arrays with density fastest

The index holds MATID, the date (twice), the version, the number of tables, their IDs and their word
counts. Words are 16 characters wide, five to a line, no mask; the last line of a record may be
short and the file may end without a line end. The spacing of the INDEX and RECORD lines differs
between writers, so those are matched loosely. The STD 301 table holds P (GPa), U (MJ/kg) and A
(MJ/kg, sometimes all zero); the EXT 301 table holds S (MJ/K/kg), c_s (cm/s), c_v (MJ/K/kg) and the
ANEOS phase flag (KPA) on the same grid. A line ``END`` closes the file where some writers put one
(the five-phase water table ``h2o_table_v8.3bNT.txt`` published with pyko does); what follows it is
not read. The 201 words are kept as written (Stewart's tools put
K0REF in dyn/cm^2 and T0REF where LANL has the exchange coefficient).
"""

from __future__ import annotations

import re
from pathlib import Path

from eostool.errors import FormatError
from eostool.files import read_bytes
from eostool.formats.lanl import (
    FloatArray,
    LanlFile,
    LanlMaterial,
    LanlRecord,
    decode_grid_table,
    read_fixed_words,
    split_lines,
)
from eostool.formats.registry import FormatSpec

WORD_WIDTH = 16
EXT_NAME = "NEW-SESAME-EXT.TXT"
EXT_QUANTITIES = ("s", "c_s", "c_v", "phase")
_INDEX_RE = re.compile(r"^\s*INDEX\s+MATID\s*=\s*(-?\d+)\s+NWDS\s*=\s*(\d+)\s*$", re.IGNORECASE)
_RECORD_RE = re.compile(r"^\s*RECORD\s+TYPE\s*=\s*(\d+)\s+NWDS\s*=\s*(\d+)\s*$", re.IGNORECASE)
_END_RE = re.compile(r"^\s*END\s*$", re.IGNORECASE)


def _number_text(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else f"{value:g}"


def _parse(path: Path) -> tuple[int, FloatArray, list[tuple[int, FloatArray, int]]]:
    """(MATID, index words, [(table ID, words, line of its RECORD line)]) of one Stewart file."""
    lines = split_lines(read_bytes(path))
    first = next((i for i, line in enumerate(lines) if line.strip()), None)
    if first is None:
        raise FormatError("empty file", path)
    match = _INDEX_RE.match(lines[first])
    if not match:
        msg = f"expected ' INDEX  MATID = ...  NWDS = ...', found {lines[first].strip()[:48]!r}"
        raise FormatError(msg, path, first + 1)
    mat_id, nwds = int(match.group(1)), int(match.group(2))
    index = read_fixed_words(lines, first + 1, nwds, WORD_WIDTH, path, "the INDEX record")
    i = first + 1 + -(-nwds // 5)
    records = []
    while i < len(lines):
        line = lines[i]
        if not line.strip():
            i += 1
            continue
        if _END_RE.match(line):
            break
        match = _RECORD_RE.match(line)
        if not match:
            msg = f"expected ' RECORD  TYPE = ...  NWDS = ...' or ' END', found {line.strip()[:48]!r}"
            raise FormatError(msg, path, i + 1)
        table_id, nwds = int(match.group(1)), int(match.group(2))
        what = f"table {table_id}"
        words = read_fixed_words(lines, i + 1, nwds, WORD_WIDTH, path, what)
        records.append((table_id, words, i + 1))
        i += 1 + -(-nwds // 5)
    return mat_id, index, records


def _grid(
    words: FloatArray, path: Path, line: int, n_arrays: int, what: str
) -> tuple[FloatArray, FloatArray, list[FloatArray]]:
    try:
        rho, T, arrays = decode_grid_table(words)
    except ValueError as err:
        msg = f"{what}: {err}"
        raise FormatError(msg, path, line) from err
    if len(arrays) != n_arrays:
        msg = f"{what} holds {len(arrays)} arrays on its grid, expected {n_arrays}"
        if n_arrays == 3 and len(arrays) == 4:
            msg += f"; this looks like an EXT table: read the STD file, which picks up {EXT_NAME} beside it"
        raise FormatError(msg, path, line)
    return rho, T, arrays


def find_ext(std_path: Path) -> Path | None:
    """The EXT file beside an STD file: its name with STD replaced by EXT, else NEW-SESAME-EXT.TXT."""
    candidates = []
    if "STD" in std_path.name.upper():
        upper = std_path.name.upper()
        at = upper.index("STD")
        candidates.append(std_path.with_name(std_path.name[:at] + "EXT" + std_path.name[at + 3 :]))
    candidates.append(std_path.with_name(EXT_NAME))
    candidates.append(std_path.with_name(EXT_NAME.lower()))
    # NEW-SESAME-STD-NOTENSION.TXT has no EXT twin of its own: NEW-SESAME-EXT.TXT serves it.
    return next((c for c in candidates if c != std_path and c.is_file()), None)


def read(path: str | Path, ext_path: str | Path | None = None, use_ext: bool = True) -> LanlFile:
    """Read a Stewart-style STD table, and its EXT table (``ext_path``, else the one beside it)
    unless ``use_ext`` is false. Values stay in the files' units (g/cm^3, K, GPa, MJ/kg, MJ/K/kg,
    cm/s); the EXT arrays go into the material's ``extra`` (``s``, ``c_s``, ``c_v``, ``phase``)."""
    path = Path(path)
    mat_id, index, raw_records = _parse(path)
    date = _number_text(index[1]) if index.size > 1 else ""
    version = _number_text(index[3]) if index.size > 3 else ""
    material = LanlMaterial(mat_id, meta={"source": str(path), "source_format": "stewart"})
    for n, (table_id, words, line) in enumerate(raw_records):
        first = n == 0
        # 16-character words hold 9 significant digits, as LANL's 15-character words do, so a
        # LANL write at width 15 keeps every digit.
        material.records.append(
            LanlRecord(
                mat_id,
                table_id,
                words=words,
                flag=0 if first else 1,
                kind="r",
                created=date,
                updated=date,
                version=version,
                tail="0" if first else "1",
                word_width=15,
                line=line,
            )
        )
    std_301 = material.record(301)
    if std_301 is None:
        raise FormatError("no RECORD of TYPE 301 (the rho-T table)", path)
    rho, T, _ = _grid(std_301.words, path, std_301.line or 0, 3, "STD table 301")
    if use_ext:
        ext = Path(ext_path) if ext_path is not None else find_ext(path)
        if ext is not None:
            material.extra = _read_ext(ext, rho, T)
            material.meta["ext_source"] = str(ext)
    return LanlFile({mat_id: material}, path=path, source_format="stewart")


def _read_ext(path: Path, rho: FloatArray, T: FloatArray) -> dict[str, FloatArray]:
    if not path.is_file():
        raise FormatError("no such file (the EXT table asked for)", path)
    _, _, records = _parse(path)
    found = next(((words, line) for table_id, words, line in records if table_id == 301), None)
    if found is None:
        raise FormatError("no RECORD of TYPE 301 in the EXT table", path)
    words, line = found
    ext_rho, ext_T, arrays = _grid(words, path, line, 4, "EXT table 301")
    if ext_rho.shape != rho.shape or ext_T.shape != T.shape:
        msg = (
            f"EXT table 301 grid ({ext_rho.size} x {ext_T.size}) differs from the STD grid "
            f"({rho.size} x {T.size})"
        )
        raise FormatError(msg, path, line)
    if (ext_rho != rho).any() or (ext_T != T).any():
        raise FormatError("EXT table 301 grid values differ from the STD grid", path, line)
    return dict(zip(EXT_QUANTITIES, arrays, strict=True))


def identify(path: Path, head: bytes) -> bool:
    """Whether the first non-blank line is a Stewart-style ``INDEX ... MATID = ...`` line."""
    for line in head.decode("latin-1", "replace").splitlines():
        if line.strip():
            return bool(_INDEX_RE.match(line))
    return False


SPEC = FormatSpec(
    name="stewart",
    description="Stewart-style SESAME (NEW-SESAME-STD.TXT [+ EXT], g/cm^3, K, GPa, MJ/kg)",
    suffixes=("sesame-std.txt", "sesame-std-notension.txt"),
    identify=identify,
    read=read,
    write=None,
    table_types=(LanlFile,),
)
