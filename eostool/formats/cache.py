"""A checksum-keyed copy of every text table read, so that a table is parsed from text once, and
what the evaluation core derives from it (prepared values, search buckets), so that it is made once.

Reading ANEOS_iron's 41 MB text table takes 0.3-0.7 s; its copy is mapped in about a millisecond. Each
table file has a folder ``<user cache dir>/eostool/tables/<sha256 of the file>.v3/``, with one
sub-folder per named set of arrays (``table-auto``: the table itself, every value float64 as read,
so the same to the bit; ``log_u-float32-rowsearch1``: buckets, ...), each array an ``.npy`` file,
memory-mapped when loaded: a set costs nothing until its pages are read. The key is the file's
content, so an edited table gets a new folder and a renamed one keeps its own; a set's name carries
the version of the layout that made it.

A file's sha256 is noted in ``<user cache dir>/eostool/digests/`` with its size and mtime, so that
the next process need not hash the file again while both are unchanged (a file changed within the
last 2 s is not noted: its mtime could repeat).

``EOSTOOL_CACHE_DIR`` sets the directory; ``EOSTOOL_CACHE_DIR=off`` turns the cache off. A cache that
cannot be read or written (read-only home, full disk, a damaged file) is skipped with a debug
message, never an error.
"""

from __future__ import annotations

import functools
import hashlib
import json
import logging
import os
import stat
import threading
import time
from pathlib import Path
from typing import Any

from eostool.model import HM80Table, SesameTable

logger = logging.getLogger("eostool")

#: The environment variable naming the cache directory, or ``off``.
CACHE_ENV = "EOSTOOL_CACHE_DIR"
#: Bumped when the folders' layout changes, so that old copies are not read.
CACHE_VERSION = 3  # 3: every set records its arrays' CRC-32, checked on load
_HASH_BLOCK = 1 << 22


def cache_dir() -> Path | None:
    """The directory of cached tables, or None when ``EOSTOOL_CACHE_DIR=off``."""
    configured = os.environ.get(CACHE_ENV)
    if configured is not None and configured.strip().lower() in ("off", "0", "none", ""):
        return None
    if configured:
        return Path(configured).expanduser() / "tables"
    from eostool.userdirs import user_cache_dir

    return user_cache_dir() / "tables"


def sha256_of(path: str | Path) -> str:
    """The sha256 hex digest of a file's bytes (as stored: a .gz file's compressed bytes)."""
    return _sha256_cached(*_stat_key(path))


def _stat_key(path: str | Path) -> tuple[str, int, int]:
    resolved = Path(path).resolve()
    stat = resolved.stat()
    return str(resolved), stat.st_size, stat.st_mtime_ns


#: A file changed less than this long before its digest is noted may change again within the same
#: mtime tick (git's "racy" case): its digest is not kept, and is computed again next time.
_RACY_NS = 2_000_000_000


@functools.lru_cache(maxsize=64)
def _sha256_cached(path: str, size: int, mtime_ns: int) -> str:
    """The digest of ``path`` as it is now (its size and mtime), noted in ``<cache dir>/digests/``
    so that the next process reads 100 bytes instead of hashing the file again (ANEOS_iron's 15 MB:
    about 25 ms)."""
    note = _digest_note(path)
    stamp = f"{path!a}\n{size}\n{mtime_ns}\n"  # (!a: a name that is not UTF-8 is noted too)
    if note is not None:
        try:  # a regular file only (a FIFO planted there would block), and short
            text = _read_member(note, 4096).decode("utf-8")
        except (OSError, ValueError):  # (UnicodeDecodeError is a ValueError)
            text = ""
        known = text.removeprefix(stamp)
        if text.startswith(stamp) and len(known) == 64 and all(c in "0123456789abcdef" for c in known):
            return known
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(_HASH_BLOCK):
            digest.update(block)
    found = digest.hexdigest()
    if note is not None and time.time_ns() - mtime_ns > _RACY_NS:
        _keep_note(note, stamp + found)
    return found


def _digest_note(path: str) -> Path | None:
    directory = cache_dir()
    if directory is None:
        return None
    name = hashlib.sha256(path.encode("utf-8", "surrogateescape")).hexdigest()[:32]
    return directory.parent / "digests" / name


def _keep_note(note: Path, text: str) -> None:
    """Write ``text`` to ``note`` through a temporary name (a cache that cannot be written is skipped)."""
    try:
        note.parent.mkdir(parents=True, exist_ok=True)
        tmp = note.with_name(f".{note.name}.{os.getpid()}.{threading.get_ident()}")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, note)
    except OSError as err:
        logger.debug("eostool cache: digest note not kept (%s)", err)


def read_table_cached(path: str | Path, format: str | None = None) -> Any:
    """``read_table(path, format)``, from the copy in the cache when there is one.

    Only SESAME-style and HM80 tables read from a non-HDF5 file are kept; everything else is read
    directly.
    """
    from eostool.formats.registry import detect, read_table

    if format == "hdf5" or Path(path).suffix.lower() in (".h5", ".hdf5") or not Path(path).is_file():
        return read_table(path, format)  # (which refuses devices and FIFOs before hashing blocks on one)
    store = derived_arrays(path)
    if store is None:
        return read_table(path, format)
    name = f"table-{format or 'auto'}"
    kept = store.load(name, writable=True)
    if kept is not None:
        try:
            return _with_source(_table_of(kept), path)
        except Exception as err:  # a damaged copy is re-made, not trusted
            logger.debug("ignoring unreadable cached table %s: %s", store.folder / name, err)
    if format is None and detect(path).name == "hdf5":
        return read_table(path, format)
    table = read_table(path, format)
    if isinstance(table, SesameTable | HM80Table):
        store.save(name, _arrays_of(table))
    return table


#: The arrays of each kind of table; its other fields are kept as JSON.
_TABLE_ARRAYS = {"sesame": ("rho", "T", "u", "P", "c", "s"), "hm80": ("P", "T")}


def _arrays_of(table: SesameTable | HM80Table) -> dict[str, Any]:
    import dataclasses
    import json

    import numpy as np

    kind = "sesame" if isinstance(table, SesameTable) else "hm80"
    fields = {f.name: getattr(table, f.name) for f in dataclasses.fields(table)}
    arrays = {name: np.asarray(fields.pop(name)) for name in _TABLE_ARRAYS[kind]}
    fields |= {"kind": kind, "header": list(fields["header"])}
    arrays["fields"] = np.frombuffer(json.dumps(fields).encode(), dtype=np.uint8)
    return arrays


def _table_of(arrays: dict[str, Any]) -> SesameTable | HM80Table:
    import json

    fields = json.loads(bytes(arrays["fields"]))
    kind = fields.pop("kind")
    fields["header"] = tuple(fields["header"])
    values = {name: arrays[name] for name in _TABLE_ARRAYS[kind]}
    return (SesameTable if kind == "sesame" else HM80Table)(**values, **fields)


class DerivedArrays:
    """Arrays computed from one table file (its search buckets, say), kept in the cache as ``.npy``
    files, one folder per named set, and memory-mapped when loaded: a set costs nothing until its
    pages are read. A set that cannot be read or written is skipped with a debug message."""

    def __init__(self, folder: Path):
        self.folder = folder

    def load(self, name: str, writable: bool = False) -> dict[str, Any] | None:
        """The arrays of a set, or None; ``writable`` maps them copy-on-write (changes stay in
        memory), else read-only. A set whose members are not the regular files it was written with,
        byte for byte (by the CRC-32 recorded at write time), is None: the caller rebuilds it."""
        import numpy as np

        folder = self.folder / name
        if not folder.is_dir() or folder.is_symlink():
            return None
        try:
            sums = json.loads(_read_member(folder / SUMS, 1 << 16))
            arrays = {}
            for key, (crc, size) in sums.items():
                path = folder / f"{key}.npy"
                _read_member(path, 0)  # a regular file (never a FIFO, a device, a link)
                # plain arrays over the mapped file (numpy's memmap class slows every index);
                # small files are read (an empty array cannot be mapped)
                mode = ("c" if writable else "r") if path.stat().st_size > 4096 else None
                arrays[key] = np.asarray(np.load(path, mmap_mode=mode, allow_pickle=False))
                if _crc_of(arrays[key]) != (crc, size):
                    msg = f"{path.name} differs from what was written (CRC-32)"
                    raise ValueError(msg)
            if {p.name for p in folder.iterdir()} != {SUMS, *(f"{key}.npy" for key in sums)}:
                raise ValueError("members were added or removed")
        except Exception as err:  # a damaged or changed set is re-made from the table, not trusted
            logger.debug("ignoring cached arrays %s: %s", folder, err)
            return None
        return arrays

    def save(self, name: str, arrays: dict[str, Any]) -> None:
        import shutil

        import numpy as np

        folder = self.folder / name
        part = folder.with_name(f"{name}.part{os.getpid()}-{threading.get_ident()}")
        try:  # written under a temporary name and renamed: readers never see half a set
            part.mkdir(parents=True)
            sums = {}
            for key, values in arrays.items():
                values = np.asarray(values)
                np.save(part / f"{key}.npy", values, allow_pickle=False)
                sums[key] = _crc_of(values)
            (part / SUMS).write_text(json.dumps(sums), encoding="utf-8")
            if folder.exists():  # a set that was damaged or made from other values: replaced
                old = folder.with_name(f"{name}.old{os.getpid()}-{threading.get_ident()}")
                os.rename(folder, old)
                shutil.rmtree(old, ignore_errors=True)
            os.rename(part, folder)
        except Exception as err:  # the cache is an optimisation: never fail a look-up for it
            logger.debug("could not cache %s: %s", folder, err)
            shutil.rmtree(part, ignore_errors=True)


#: The member of each set that records every array's CRC-32 and size in bytes, written last.
SUMS = "crc32.json"


def _crc_of(values: Any) -> tuple[int, int]:
    """The CRC-32 of an array's bytes (as the ``.npy`` file holds them, after its header) and its size
    in bytes. Checking ANEOS_iron's three sets (80 MiB) on load costs about 20 ms with ISA-L, 50 ms with
    zlib (measured; the text table takes 300-700 ms to parse). It detects changed bytes, not a writer
    that also rewrites the recorded sums: the cache directory is trusted as the user's own."""
    import numpy as np

    from eostool.files import _inflater  # ISA-L's CRC-32 (3x zlib's) when eostool[bulk] is installed

    data = np.ascontiguousarray(values).reshape(-1).view(np.uint8)
    return _inflater().crc32(data), data.nbytes


def _read_member(path: Path, limit: int) -> bytes:
    """Up to ``limit`` bytes of a cache member, refused unless it is a regular file (a FIFO would block,
    a link could point anywhere)."""
    info = os.lstat(path)
    if not stat.S_ISREG(info.st_mode):
        msg = f"{path.name} is not a regular file"
        raise ValueError(msg)
    if not limit:
        return b""
    with open(path, "rb") as f:
        return f.read(limit)


def derived_arrays(path: str | Path) -> DerivedArrays | None:
    """The store of arrays computed from the table file ``path``, keyed by its sha256, or None when
    the cache is off."""
    directory = cache_dir()
    if directory is None:
        return None
    return DerivedArrays(directory / f"{sha256_of(path)}.v{CACHE_VERSION}")


def _with_source(table: Any, path: str | Path) -> Any:
    """The cached table, its provenance naming the original file rather than the copy."""
    if isinstance(table, SesameTable | HM80Table):
        table.meta["cached_from"] = str(path)
    return table


def model_arrays() -> DerivedArrays | None:
    """The store of arrays computed from an analytic model's parameters (a Tillotson material's
    cold curve), not from a file: one folder, ``<cache dir>/models/``, whose sets are named by the
    parameters they came from. None when the cache is off."""
    directory = cache_dir()
    if directory is None:
        return None
    return DerivedArrays(directory.parent / "models")
