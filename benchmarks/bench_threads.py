"""Thread scaling of the analytic models: ns per state of Tillotson iron P, c, T and the ideal
gas's P, c, s on 1e7 random float64 states with ``EOSTOOL_THREADS=1`` and ``=2``, and the speed-up,
for each kernel mode (numpy; compiled with the ``fast`` extra). Thread counts alternate, best of
``ROUNDS``: other work on the machine slows single runs; the cores the best 2-thread run kept busy
(CPU time over wall time) say whether it had two.

The ideal gas is memory-bound (a multiply or two per 16 bytes read and 8 written), so its speed-up
is bounded by the memory bandwidth two cores get, and by the page faults of the fresh output
array, which the kernel takes in whichever thread first writes each page. With the ``fast`` extra the
benchmark also times that ceiling: a bare copy of the float64 array on a bare pool of threads (no
eostool in between), whose speed-up on this VM ranged 1.5-2.0x between runs minutes apart.
"""

from __future__ import annotations

import itertools
import os
import time

import numpy as np

from eostool.eos import compiled, parallel
from eostool.eos.ideal_gas import IdealGas
from eostool.eos.tillotson import PARAMS, Tillotson

NUM_STATES = 10_000_000
ROUNDS = 3
COUNTS = ("1", "2")


def _states(kind: str) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(11)
    if kind == "tillotson":  # iron from expanded to compressed, cold to hot
        return np.exp(rng.uniform(np.log(1e3), np.log(3e4), NUM_STATES)), np.exp(
            rng.uniform(np.log(1e4), np.log(1e8), NUM_STATES)
        )
    return np.exp(rng.uniform(np.log(1e-3), np.log(1e4), NUM_STATES)), np.exp(
        rng.uniform(np.log(1e3), np.log(1e9), NUM_STATES)
    )


def _time(func, rho, u) -> tuple[float, float]:
    """Wall time (s) of one call and the cores it kept busy (process CPU time / wall time)."""
    start, cpu = time.perf_counter(), time.process_time()
    func(rho, u)
    wall = time.perf_counter() - start
    return wall, (time.process_time() - cpu) / wall


def bench_threads() -> list[tuple[str, float, str]]:
    """Rows ``(label, value, unit)``: ns/state per thread count and the 2-thread speed-up."""
    modes = ("numpy", "compiled") if compiled.numba_installed() else ("numpy",)
    cases = (
        ("Til_iron", "tillotson", Tillotson(PARAMS["Til_iron"]), ("pressure", "sound_speed", "temperature")),
        ("ideal gas", "ideal_gas", IdealGas(), ("pressure", "sound_speed", "entropy")),
    )
    saved = {k: os.environ.get(k) for k in (parallel.THREADS_ENV, compiled.KERNELS_ENV)}
    rows = []
    try:
        for label, kind, eos, methods in cases:
            rho, u = _states(kind)
            for method in methods:
                func = getattr(eos, method)
                for mode in modes:
                    os.environ[compiled.KERNELS_ENV] = mode
                    func(rho[:5000], u[:5000])  # warm up: kernels, cold curve
                    best = dict.fromkeys(COUNTS, (np.inf, 0.0))
                    for _ in range(ROUNDS):
                        for count in COUNTS:
                            os.environ[parallel.THREADS_ENV] = count
                            best[count] = min(best[count], _time(func, rho, u))
                    name = f"{label} {method} {mode}"
                    for count in COUNTS:
                        ns = best[count][0] * 1e9 / NUM_STATES
                        rows.append((f"{name}, {count} thread(s)", ns, "ns/state"))
                    rows.append((f"{name}, 2 threads speed-up", best["1"][0] / best["2"][0], "x"))
                    # below ~1.9 the machine's other work held a core (or the threads waited on memory)
                    rows.append((f"{name}, cores busy in the best 2-thread run", best["2"][1], "cores"))
        if "compiled" in modes:
            rows.extend(_memory_ceiling())
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
    return rows


def _memory_ceiling() -> list[tuple[str, float, str]]:
    """The 2-thread speed-up of a bare numba copy of 1e7 float64 values into a fresh array, on a bare
    thread pool: what memory lets any streaming kernel gain on this machine."""
    from concurrent.futures import ThreadPoolExecutor

    import numba

    @numba.njit(nogil=True)
    def copy(source, out):  # pragma: no cover - compiled
        for i in range(out.size):
            out[i] = source[i]

    source = np.random.default_rng(5).random(NUM_STATES)
    copy(source[:10], np.empty(10))
    best = dict.fromkeys((1, 2), np.inf)
    with ThreadPoolExecutor(2) as pool:
        for _ in range(ROUNDS + 2):
            for count in best:
                edges = [NUM_STATES * k // count for k in range(count + 1)]
                start = time.perf_counter()
                out = np.empty(NUM_STATES)
                parts = [slice(a, b) for a, b in itertools.pairwise(edges)]
                list(pool.map(lambda part, o=out: copy(source[part], o[part]), parts))
                best[count] = min(best[count], time.perf_counter() - start)
    return [
        ("memory ceiling: bare copy of 1e7 float64, 1 thread", best[1] * 1e9 / NUM_STATES, "ns/state"),
        ("memory ceiling: bare copy of 1e7 float64, 2 threads", best[2] * 1e9 / NUM_STATES, "ns/state"),
        ("memory ceiling: 2 threads speed-up", best[1] / best[2], "x"),
    ]


if __name__ == "__main__":
    for label, value, unit in bench_threads():
        print(f"{label:<60} {value:10.4g} {unit}", flush=True)
