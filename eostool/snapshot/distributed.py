"""Dask: snapshot chunks on a dask.distributed cluster, and the material methods on dask arrays.

``run_on_cluster`` submits one task per chunk to an existing scheduler; each worker reads its chunk
from the snapshot file itself and builds each material once per worker process (the material
recipes are small; the tables are read, from the cache when there is one, where the work runs).
``map_blocks`` lets ``material(...).pressure(rho, u)`` take dask arrays: the EoS goes into the graph
once, as one key, so each worker receives the table once, whatever the number of blocks.

dask and distributed are the optional extra ``eostool[dask]``.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator
from typing import Any

from eostool.bulk import require

#: Tasks in flight per worker thread: enough to keep workers busy, few enough to bound memory.
IN_FLIGHT_PER_WORKER = 2


def run_on_cluster(tasks: list[Any], address: str) -> Iterator[Any]:
    """Run :func:`eostool.snapshot.run.evaluate_chunk` on each task on the cluster at ``address``;
    results in task order."""
    distributed = require("distributed", "dask", "running on a Dask cluster")
    from eostool.errors import EosToolError
    from eostool.snapshot.run import evaluate_chunk

    try:
        client = distributed.Client(address, timeout="20s", set_as_default=False)
    except (OSError, TimeoutError) as err:
        msg = f"cannot reach the Dask scheduler at {address}: {err}"
        raise EosToolError(msg) from None
    try:
        threads = max(1, sum(client.nthreads().values()))
        pending: deque[Any] = deque()
        for i, task in enumerate(tasks):
            pending.append(
                client.submit(evaluate_chunk, task, key=f"eostool-chunk-{i}-{id(tasks)}", pure=False)
            )
            if len(pending) >= IN_FLIGHT_PER_WORKER * threads:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()
    finally:
        client.close()


def is_dask_array(value: Any) -> bool:
    return hasattr(value, "__dask_graph__") and hasattr(value, "chunks")


def map_blocks(method: str, eos: Any, *arrays: Any, **kwargs: Any) -> Any:
    """``eos.<method>(*blocks)`` over the aligned blocks of dask arrays (broadcast together), as a
    dask array: float64, or int64 for the flags."""
    da = require("dask.array", "dask", "dask arrays")
    dask = require("dask", "dask", "dask arrays")
    import numpy as np

    eos_key = dask.delayed(eos, pure=True, traverse=False)

    arrays = da.broadcast_arrays(*(da.asarray(a) for a in arrays))
    pairs = [item for a in arrays for item in (a, tuple(range(a.ndim)))]
    arrays = da.core.unify_chunks(*pairs)[1]
    dtype = np.int64 if method.startswith("flags") else np.float64
    meta = np.empty((0,) * arrays[0].ndim, dtype=dtype)  # no trial call with the delayed EoS
    return da.map_blocks(_block, eos_key, *arrays, method=method, kwargs=kwargs, dtype=dtype, meta=meta)


def _block(eos: Any, *blocks: Any, method: str, kwargs: dict[str, Any]) -> Any:
    import numpy as np

    return np.asarray(getattr(eos, method)(*blocks, **kwargs))
