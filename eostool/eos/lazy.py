"""Dask arrays in the material methods: ``material(...).pressure(rho, u)`` with dask arrays returns a
dask array, computed block by block with the same numpy code (so to the bit the same numbers).

The EoS goes into the graph once, as one key (``dask.delayed``), so each worker receives the table once
whatever the number of blocks. dask is the optional extra ``eostool[dask]``.
"""

from __future__ import annotations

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
    return np.asarray(getattr(eos, method)(*blocks, **kwargs))
