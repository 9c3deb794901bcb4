"""Thread scaling of the analytic models: ns per state of Tillotson iron P, c, T and the ideal
gas's P, c, s on 1e7 random float64 states with ``EOSTOOL_THREADS=1`` and ``=2``, and the speed-up,
for each kernel mode (numpy; compiled with the ``fast`` extra). Thread counts alternate, best of
``ROUNDS``: other work on the machine slows single runs; the cores the best 2-thread run kept busy
(CPU time over wall time) say whether it had two.

The ideal gas is memory-bound (a multiply or two per 16 bytes read and 8 written), so its speed-up
is bounded by the memory bandwidth two cores get, and by the page faults of the fresh output
array, which the kernel takes in whichever thread first writes each page.
"""

from __future__ import annotations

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
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
    return rows


if __name__ == "__main__":
    for label, value, unit in bench_threads():
        print(f"{label:<60} {value:10.4g} {unit}", flush=True)
