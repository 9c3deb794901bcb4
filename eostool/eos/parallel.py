"""Large arrays evaluated on every core: the points are cut into one contiguous part per thread and
each part is evaluated as a whole array would be. numpy lets go of the GIL inside its loops, so the
threads run at once; every EoS function is computed point by point, so the result is the same to the
bit whatever the number of threads.

``EOSTOOL_THREADS`` sets the number of threads (default: the cores this process may use); 1 turns
the splitting off. Only calls from the main thread are split: a caller that already runs EoS calls in
threads of its own (``query --input -j``, a Dask worker) keeps one thread per call.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

#: The environment variable naming the number of threads.
THREADS_ENV = "EOSTOOL_THREADS"
#: Arrays with fewer points than this are evaluated in the calling thread: below it, starting
#: threads costs more than they save.
PARALLEL_MIN = 1 << 18
_POOLS: dict[int, ThreadPoolExecutor] = {}
_POOL_LOCK = threading.Lock()


def usable_cores() -> int:
    """The cores this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return max(len(os.sched_getaffinity(0)), 1)
    return os.cpu_count() or 1


def threads() -> int:
    """How many threads a large evaluation uses: ``EOSTOOL_THREADS`` if set (a whole number >= 1),
    else the usable cores."""
    configured = os.environ.get(THREADS_ENV, "").strip()
    if configured:
        try:
            count = int(configured)
        except ValueError:
            count = 0
        if count >= 1:
            return min(count, 256)
    return usable_cores()


def _pool(count: int) -> ThreadPoolExecutor:
    with _POOL_LOCK:
        pool = _POOLS.get(count)
        if pool is None:
            pool = _POOLS[count] = ThreadPoolExecutor(count, thread_name_prefix="eostool-eos")
        return pool


def _parts(size: int) -> Any:
    """The edges of the contiguous parts of ``size`` points, or None to run in the calling thread."""
    count = min(threads(), max(size // (PARALLEL_MIN // 2), 1))
    if size < PARALLEL_MIN or count < 2 or threading.current_thread() is not threading.main_thread():
        return None
    return np.linspace(0, size, count + 1).astype(np.int64)


def split_map(func: Callable[..., Any], arrays: list[Any]) -> Any:
    """``func(*arrays)`` on broadcast arrays of one shape, cut into contiguous parts evaluated in
    threads when the arrays are large and the caller is the main thread; a result (an array, or a
    tuple of arrays, of the inputs' shape) the same as one call on the whole arrays.

    Each thread copies its part of the result into one output allocated by the first thread to
    finish (no serial concatenation in the calling thread)."""
    size = arrays[0].size if arrays else 0
    edges = _parts(size)
    if edges is None:
        return func(*arrays)
    shape = arrays[0].shape
    flat = [np.ravel(a) for a in arrays]
    outputs: list[Any] = []
    lock = threading.Lock()

    def run(k: int) -> bool:
        part = func(*(a[edges[k] : edges[k + 1]] for a in flat))
        group = part if isinstance(part, tuple) else (part,)
        with lock:
            if not outputs:
                outputs.extend(np.empty(size, dtype=np.asarray(p).dtype) for p in group)
        for out, p in zip(outputs, group, strict=True):
            out[edges[k] : edges[k + 1]] = p
        return isinstance(part, tuple)

    tuples = list(_pool(len(edges) - 1).map(run, range(len(edges) - 1)))
    results = tuple(out.reshape(shape) for out in outputs)
    return results if tuples[0] else results[0]


def split_into(kernel: Callable[..., Any], arrays: list[Any], out: Any) -> Any:
    """``kernel(*arrays, out)`` for a kernel that writes its result into ``out`` (1-D arrays of one
    size), cut into contiguous parts run in threads as :func:`split_map` cuts them; returns ``out``.
    Compiled kernels let go of the GIL, so the parts run at once."""
    edges = _parts(out.size)
    if edges is None:
        kernel(*arrays, out)
        return out

    def run(k: int) -> None:
        s, e = edges[k], edges[k + 1]
        kernel(*(a[s:e] for a in arrays), out[s:e])

    list(_pool(len(edges) - 1).map(run, range(len(edges) - 1)))
    return out
