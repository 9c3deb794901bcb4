"""A checksum-keyed HDF5 copy of every text table read, so that a table is parsed from text once.

Reading ANEOS_iron's 41 MB text table takes most of a second; its HDF5 copy (eostool's own layout,
:mod:`eostool.formats.hdf5`, every value float64 as read, so the table is the same to the bit) loads
in about 10 ms. Copies live in ``<user cache dir>/eostool/tables/<sha256 of the file>.h5``; the key
is the file's content, so an edited table gets a new copy and a renamed one keeps its own.

``EOSTOOL_CACHE_DIR`` sets the directory; ``EOSTOOL_CACHE_DIR=off`` turns the cache off. A cache that
cannot be written (read-only home, full disk) is skipped with a debug message, never an error.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
from pathlib import Path
from typing import Any

from eostool.model import HM80Table, SesameTable

logger = logging.getLogger("eostool")

#: The environment variable naming the cache directory, or ``off``.
CACHE_ENV = "EOSTOOL_CACHE_DIR"
#: Bumped when the cached layout changes, so that old copies are not read.
CACHE_VERSION = 1
_HASH_BLOCK = 1 << 22


def cache_dir() -> Path | None:
    """The directory of cached tables, or None when ``EOSTOOL_CACHE_DIR=off``."""
    configured = os.environ.get(CACHE_ENV)
    if configured is not None and configured.strip().lower() in ("off", "0", "none", ""):
        return None
    if configured:
        return Path(configured).expanduser() / "tables"
    import platformdirs

    return Path(platformdirs.user_cache_dir("eostool")) / "tables"


def sha256_of(path: str | Path) -> str:
    """The sha256 hex digest of a file's bytes (as stored: a .gz file's compressed bytes)."""
    return _sha256_cached(*_stat_key(path))


def _stat_key(path: str | Path) -> tuple[str, int, int]:
    resolved = Path(path).resolve()
    stat = resolved.stat()
    return str(resolved), stat.st_size, stat.st_mtime_ns


@functools.lru_cache(maxsize=64)
def _sha256_cached(path: str, size: int, mtime_ns: int) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(_HASH_BLOCK):
            digest.update(block)
    return digest.hexdigest()


def read_table_cached(path: str | Path, format: str | None = None) -> Any:
    """``read_table(path, format)``, from the HDF5 copy in the cache when there is one.

    Only SESAME-style and HM80 tables read from a non-HDF5 file are cached (the HDF5 layout holds
    exactly those); everything else is read directly.
    """
    from eostool.formats.registry import detect, read_table

    directory = cache_dir()
    if directory is None or format == "hdf5" or (format is None and detect(path).name == "hdf5"):
        return read_table(path, format)
    copy = directory / f"{sha256_of(path)}.v{CACHE_VERSION}.{format or 'auto'}.h5"
    if copy.is_file():
        try:
            return _with_source(read_table(copy, "hdf5"), path)
        except Exception as err:  # a damaged copy is re-made, not trusted
            logger.debug("ignoring unreadable cached table %s: %s", copy, err)
    table = read_table(path, format)
    if isinstance(table, SesameTable | HM80Table):
        _write_copy(table, copy)
    return table


class DerivedArrays:
    """Arrays computed from one table file (its search buckets, say), kept in the cache as ``.npy``
    files, one folder per named set, and memory-mapped when loaded: a set costs nothing until its
    pages are read. A set that cannot be read or written is skipped with a debug message."""

    def __init__(self, folder: Path):
        self.folder = folder

    def load(self, name: str) -> dict[str, Any] | None:
        import numpy as np

        folder = self.folder / name
        if not folder.is_dir():
            return None
        try:
            return {  # plain arrays over the mapped file: numpy's memmap class slows every index
                p.name[:-4]: np.asarray(np.load(p, mmap_mode="r", allow_pickle=False))
                for p in folder.glob("*.npy")
            }
        except Exception as err:  # a damaged set is re-made, not trusted
            logger.debug("ignoring unreadable cached arrays %s: %s", folder, err)
            return None

    def save(self, name: str, arrays: dict[str, Any]) -> None:
        import shutil

        import numpy as np

        folder = self.folder / name
        part = folder.with_name(f"{name}.part{os.getpid()}")
        try:  # written under a temporary name and renamed: readers never see half a set
            part.mkdir(parents=True)
            for key, values in arrays.items():
                np.save(part / f"{key}.npy", np.asarray(values), allow_pickle=False)
            os.rename(part, folder)
        except Exception as err:  # the cache is an optimisation: never fail a look-up for it
            logger.debug("could not cache %s: %s", folder, err)
            shutil.rmtree(part, ignore_errors=True)


def derived_arrays(path: str | Path) -> DerivedArrays | None:
    """The store of arrays computed from the table file ``path``, keyed by its sha256, or None when
    the cache is off."""
    directory = cache_dir()
    if directory is None:
        return None
    return DerivedArrays(directory / f"{sha256_of(path)}.v{CACHE_VERSION}.derived")


def _with_source(table: Any, path: str | Path) -> Any:
    """The cached table, its provenance naming the original file rather than the copy."""
    if isinstance(table, SesameTable | HM80Table):
        table.meta["cached_from"] = str(path)
    return table


def _write_copy(table: SesameTable | HM80Table, copy: Path) -> None:
    from eostool.formats.registry import write_table

    try:  # write_table writes to a temporary name and renames it: readers never see half a copy
        copy.parent.mkdir(parents=True, exist_ok=True)
        write_table(table, copy, "hdf5", force=True)
    except Exception as err:  # the cache is an optimisation: never fail a read for it
        logger.debug("could not cache %s: %s", copy, err)
