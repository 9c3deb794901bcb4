"""Thread scaling of the table families: 1e7 random (rho, u) states of ANEOS_iron (SESAME-style)
and HM80_rock, float32 (SWIFT's precision), P and T on one thread and on every usable core
(``EOSTOOL_THREADS``), ns per state and the speed-up, on the compiled kernels (``EOSTOOL_KERNELS=
compiled``, when numba is installed) and on the numpy path. Best of ``REPEATS``: the machine may be
shared."""

from __future__ import annotations

import os
import time

import numpy as np
from common import real_table

NUM_STATES = 10_000_000
REPEATS = 3


def _families():
    found = []
    path = real_table("swift/ANEOS_iron_S20.txt.gz")
    if path is not None:
        from eostool.eos.sesame import Sesame
        from eostool.formats import swift

        eos = Sesame(swift.read(path), precision="float32")
        log_rho, log_u = eos.prepared.log_rho.astype(float), eos.prepared.log_u.astype(float)
        found.append(("ANEOS_iron", eos, (log_rho[0], log_rho[-1]), (log_u.min(), log_u.max())))
    path = real_table("swift/HM80_rock.txt")
    if path is not None:
        from eostool.eos.hm80 import HM80
        from eostool.formats import hm80

        table = hm80.read(path)
        eos = HM80(table, "HM80_rock", precision="float32")
        found.append(
            ("HM80_rock", eos, (table.log_rho_min, table.log_rho_max), (table.log_u_min, table.log_u_max))
        )
    return found


def _best(func, rho, u) -> float:
    best = np.inf
    for _ in range(REPEATS):
        start = time.perf_counter()
        func(rho, u)
        best = min(best, time.perf_counter() - start)
    return best


def bench_threads_tables() -> list[tuple[str, float, str]]:
    """Rows of (label, value, unit); [] when neither table is present."""
    from eostool.eos.compiled import numba_installed
    from eostool.eos.parallel import usable_cores

    cores = usable_cores()
    paths = (["compiled"] if numba_installed() else []) + ["numpy"]
    rows = []
    saved = {name: os.environ.get(name) for name in ("EOSTOOL_THREADS", "EOSTOOL_KERNELS")}
    rng = np.random.default_rng(26)
    try:
        for label, eos, rho_range, u_range in _families():
            rho = np.exp(rng.uniform(*rho_range, NUM_STATES))
            u = np.exp(rng.uniform(*u_range, NUM_STATES))
            for path in paths:
                os.environ["EOSTOOL_KERNELS"] = path
                for q, method in (("P", eos.pressure), ("T", eos.temperature)):
                    method(rho[:5000], u[:5000])  # (compiles or loads the kernels)
                    times = {}
                    for count in sorted({1, cores}):
                        os.environ["EOSTOOL_THREADS"] = str(count)
                        times[count] = _best(method, rho, u)
                        name = f"{label} {q}(rho, u) 1e7 float32 {path}, {count} thread(s)"
                        rows.append((name, times[count] / NUM_STATES * 1e9, "ns/state"))
                    if cores > 1:
                        name = f"{label} {q}(rho, u) {path}: {cores} threads / 1"
                        rows.append((name, times[1] / times[cores], "x"))
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
    return rows


if __name__ == "__main__":
    for row in bench_threads_tables():
        print(f"{row[0]:<66} {row[1]:10.4g} {row[2]}", flush=True)
