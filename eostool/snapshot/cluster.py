"""Dask: snapshot chunks on a dask.distributed cluster, and the material methods on dask arrays.

``run_on_cluster`` submits one task per chunk to an existing scheduler; each worker reads its chunk
from the snapshot file itself and builds each material once per worker process (the material
recipes are small; the tables are read, from the cache when there is one, where the work runs).
(:mod:`eostool.eos.lazy` lets the material methods take dask arrays.)

dask and distributed are the optional extra ``eostool[dask]``.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator
from typing import Any

from eostool.errors import require

#: Tasks in flight per worker thread: enough to keep workers busy, few enough to bound memory.
IN_FLIGHT_PER_WORKER = 2


def run_on_cluster(tasks: list[Any], address: str) -> Iterator[Any]:
    """Run :func:`eostool.snapshot.chunks.evaluate_chunk` on each task on the cluster at ``address``;
    results in task order."""
    distributed = require("distributed", "dask", "running on a Dask cluster")
    from eostool.errors import EosToolError

    try:
        client = distributed.Client(address, timeout="20s", set_as_default=False)
    except (OSError, TimeoutError) as err:
        msg = f"cannot reach the Dask scheduler at {address}: {err}"
        raise EosToolError(msg) from None
    try:
        threads = max(1, sum(client.nthreads().values()))
        pending: deque[Any] = deque()
        for i, task in enumerate(tasks):
            pending.append(client.submit(_on_worker, task, key=f"eostool-chunk-{i}-{id(tasks)}", pure=False))
            if len(pending) >= IN_FLIGHT_PER_WORKER * threads:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()
    finally:
        client.close()


def _on_worker(task: Any) -> Any:
    """:func:`~eostool.snapshot.chunks.evaluate_chunk` on a worker, its malloc set for the look-ups
    (:func:`eostool.eos.lazy.heap_for_blocks`)."""
    from eostool.eos.lazy import heap_for_blocks
    from eostool.snapshot.chunks import evaluate_chunk

    heap_for_blocks()
    return evaluate_chunk(task)
