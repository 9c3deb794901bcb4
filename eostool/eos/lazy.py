"""Dask arrays in the material methods: ``material(...).pressure(rho, u)`` with dask arrays returns a
dask array, computed block by block with the same numpy code (so to the bit the same numbers).

The EoS goes into the graph once, as one key (``dask.delayed``), so each worker receives the table once
whatever the number of blocks. dask is the optional extra ``eostool[dask]``.

On a dask.distributed worker, :func:`heap_for_blocks` undoes a side effect of Dask's worker setting
``MALLOC_TRIM_THRESHOLD_=65536``: glibc then stops raising its mmap threshold, so every temporary
of a look-up (a few hundred kB, block after block) is mapped and faulted in afresh, and a chunk of
1e6 ANEOS particles took 1.3-2.1 s instead of 0.6-0.9 s on our 2-core test machine.
"""

from __future__ import annotations

import ctypes
import functools
import os
import sys
from typing import Any

import numpy as np

from eostool.errors import require


def map_blocks(method: str, eos: Any, *arrays: Any, **kwargs: Any) -> Any:
    """``eos.<method>(*blocks)`` over the aligned blocks of dask arrays (broadcast together), as a
    dask array: float64, or int64 for the flags."""
    da = require("dask.array", "dask", "dask arrays")
    dask = require("dask", "dask", "dask arrays")

    eos_key = dask.delayed(eos, pure=True, traverse=False)

    arrays = da.broadcast_arrays(*(da.asarray(a) for a in arrays))
    pairs = [item for a in arrays for item in (a, tuple(range(a.ndim)))]
    arrays = da.core.unify_chunks(*pairs)[1]
    dtype = np.int64 if method.startswith("flags") else np.float64
    meta = np.empty((0,) * arrays[0].ndim, dtype=dtype)  # no trial call with the delayed EoS
    return da.map_blocks(_block, eos_key, *arrays, method=method, kwargs=kwargs, dtype=dtype, meta=meta)


def _block(eos: Any, *blocks: Any, method: str, kwargs: dict[str, Any]) -> Any:
    if "distributed" in sys.modules:
        heap_for_blocks()
    return np.asarray(getattr(eos, method)(*blocks, **kwargs))


#: mallopt's parameter for the mmap threshold, from glibc's <malloc.h>.
M_MMAP_THRESHOLD = -3
#: Blocks up to this size come from the heap: glibc's own cap of its dynamic threshold.
HEAP_BLOCKS = 32 << 20


@functools.cache
def heap_for_blocks() -> bool:
    """In a Dask worker started with Dask's ``MALLOC_TRIM_THRESHOLD_`` (and no
    ``MALLOC_MMAP_THRESHOLD_`` of the user's), let glibc's malloc serve blocks of up to 32 MB from its
    heap again, as it does by default; freed memory is still trimmed as Dask asked. True if it did."""
    if "MALLOC_TRIM_THRESHOLD_" not in os.environ or "MALLOC_MMAP_THRESHOLD_" in os.environ:
        return False
    if not _in_dask_worker():
        return False
    try:
        libc = ctypes.CDLL("libc.so.6")
        libc.gnu_get_libc_version  # noqa: B018  (glibc's: other mallocs have other settings)
    except (OSError, AttributeError):
        return False
    return bool(libc.mallopt(M_MMAP_THRESHOLD, HEAP_BLOCKS))


def _in_dask_worker() -> bool:
    try:
        from distributed import get_worker

        get_worker()
    except (ImportError, ValueError):
        return False
    return True
