"""Compiled kernels (numba), one module per family; imported only through
:func:`eostool.eos.compiled.kernels`, never at eostool's import.

numba keeps each compiled kernel on disk, stamped with its own source file, but a kernel also
holds the code of the kernels it calls from other files of this package (the inverse solves inline
the forward look-ups of ``sesame.py``). So that editing one file cannot leave another's cached
machine code in use, this package stamps its kernels with a digest of all its sources: any change
to any of them compiles them afresh.
"""

from __future__ import annotations

import functools
import hashlib
import logging
from pathlib import Path

from numba.core import caching

FOLDER = Path(__file__).resolve().parent


def sources_digest(folder: Path = FOLDER) -> bytes:
    """SHA-256 of the names and contents of the ``*.py`` files in ``folder``."""
    digest = hashlib.sha256()
    for path in sorted(folder.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.digest()


_digest = functools.cache(sources_digest)


def _stamped_by_package(base: type) -> type:
    """``base`` (a numba cache locator) for this package's files, stamped by :func:`sources_digest`."""

    class Locator(base):  # type: ignore[misc,valid-type]
        @classmethod
        def from_function(cls, py_func, py_file):
            if Path(py_file).resolve().parent != FOLDER:
                return None
            return super().from_function(py_func, py_file)

        def get_source_stamp(self) -> bytes:
            return _digest()

    Locator.__name__ = Locator.__qualname__ = "Package" + base.__name__.lstrip("_")
    return Locator


def _install() -> None:
    """Put the package-stamped locators first in numba's list (its names differ across versions; a
    numba without them keeps its own per-file stamps, said in a debug message)."""
    try:
        impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
        names = ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
        bases = [getattr(caching, name, None) or getattr(caching, "_" + name) for name in names]
        classes = impl._locator_classes
    except AttributeError as err:
        logging.getLogger("eostool").debug("numba's cache locators not found (%s): per-file stamps", err)
        return
    if not any(getattr(c, "__name__", "").startswith("Package") for c in classes):
        classes[:0] = [_stamped_by_package(base) for base in bases]


_install()
