"""eostool against SWIFT's own C, per core: ns per state of P, c, T, s(rho, u) on 1e6 random float32
states of Tillotson iron, HM80_rock, ANEOS_iron and the ideal gas, one thread (EOSTOOL_THREADS=1),
beside the C time, their ratio and the share of eostool's float32 results bit-identical to C's.

The C side is an *oracle*: SWIFT v2026.04's planetary EoS headers (``src/equation_of_state/
planetary/``: tillotson.h, hm80.h, sesame.h, ideal_gas.h) compiled privately with ``gcc -O3`` (no
fast-math) with a small timing driver. Neither SWIFT's code nor a recipe that builds it is part of
eostool; this file only runs an oracle built elsewhere. ``$EOSTOOL_SWIFT_ORACLE`` names it; every
benchmark here is skipped (with a message saying so) when it is unset or not an executable, or when
a table it needs is absent. The oracle's interface::

    ORACLE FAMILY QUANTITY IN OUT REPEATS [TABLE]

FAMILY is ``til_iron``, ``hm80_rock``, ``sesame`` (TABLE: a SWIFT SESAME-style text file) or
``idg`` (gamma 5/3); QUANTITY one of P, c, T, s; IN holds n float32 rho (kg/m^3) then n float32 u
(J/kg); the oracle writes n float32 results to OUT and prints the best wall time (s) of REPEATS
loops over the states. C and eostool are timed alternately, best of ``ROUNDS``: on a shared machine
single runs drift by 2x. Each eostool path is timed with the numpy kernels and, with the ``fast``
extra, the compiled ones (``EOSTOOL_KERNELS``). Where SWIFT's C does not provide a quantity
(Tillotson s, HM80 T and s, SESAME s, which it returns as 0, ideal-gas T) only eostool's time is
printed.

Each compiled float32 look-up is also timed writing into a float32 ``out=`` array made once, as
the oracle writes into its own (a fresh float64 result costs its page faults in every call).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from common import plain_copy, real_table

from eostool.errors import UnsupportedError

ORACLE_ENV = "EOSTOOL_SWIFT_ORACLE"
NUM_STATES = 1_000_000
ROUNDS = 5  # alternate C / eostool rounds; the best of each is reported
C_REPEATS = 3  # loops over the states inside one oracle call
VERBOSE = False  # print rows as they come (when run alone)
ONLY: list[str] = []  # run alone with family labels as arguments: only those families


def _oracle() -> str | None:
    path = os.environ.get(ORACLE_ENV, "")
    if not path or not os.access(path, os.X_OK):
        print(
            f"bench_swift_c: skipped: ${ORACLE_ENV} does not name an executable SWIFT C oracle "
            "(see this file's docstring)",
            file=sys.stderr,
        )
        return None
    return path


def _states(family: str, eos) -> tuple[np.ndarray, np.ndarray]:
    """1e6 random float32 (rho, u) states covering each model's range (seeded, reproducible)."""
    rng = np.random.default_rng(26)
    n = NUM_STATES
    if family == "til_iron":  # expanded to compressed, cold to hot: every Tillotson state
        rho = np.exp(rng.uniform(np.log(1e3), np.log(3e4), n))
        u = np.exp(rng.uniform(np.log(1e4), np.log(1e8), n))
    elif family == "hm80_rock":  # uniform over the table's (ln rho, ln u) grid
        t = eos.table
        rho = np.exp(rng.uniform(t.log_rho_min, t.log_rho_max, n))
        u = np.exp(rng.uniform(t.log_u_min, t.log_u_max, n))
    elif family == "sesame":  # ln rho over the grid, ln u over the range of the row below
        log_rho, log_u = eos.prepared.log_rho.astype(float), eos.prepared.log_u.astype(float)
        rho = np.exp(rng.uniform(log_rho[0], log_rho[-1], n))
        row = np.clip(np.searchsorted(log_rho, np.log(rho)) - 1, 0, log_rho.size - 1)
        u = np.exp(rng.uniform(log_u[row, 0], log_u[row, -1]))
    else:  # ideal gas: dilute to dense, cold to hot
        rho = np.exp(rng.uniform(np.log(1e-3), np.log(1e4), n))
        u = np.exp(rng.uniform(np.log(1e3), np.log(1e9), n))
    return rho.astype(np.float32), u.astype(np.float32)


def _run_c(oracle: str, family: str, q: str, folder: Path, table: Path | None) -> tuple[float, np.ndarray]:
    out = folder / "out.f32"
    cmd = [oracle, family, q, str(folder / "in.f32"), str(out), str(C_REPEATS)]
    cmd += [str(table)] if table is not None else []
    seconds = float(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.split()[0])
    return seconds, np.fromfile(out, dtype=np.float32)


def _best_python(func, rho, u) -> tuple[float, np.ndarray]:
    start = time.perf_counter()
    result = func(rho, u)
    return time.perf_counter() - start, result


def _families(folder: Path) -> list[tuple[str, str, object, object, Path | None, str]]:
    """(label, oracle family, float32 EoS, float64 EoS, table for the oracle, quantities)."""
    from eostool.eos.ideal_gas import IdealGas
    from eostool.eos.tillotson import PARAMS, Tillotson

    found = [
        (
            "Til_iron",
            "til_iron",
            Tillotson(PARAMS["Til_iron"], precision="float32"),
            Tillotson(PARAMS["Til_iron"]),
            None,
            "PcT",
        ),
        ("ideal gas", "idg", IdealGas(precision="float32"), IdealGas(), None, "Pcs"),
    ]
    hm80_path = real_table("swift/HM80_rock.txt")
    if hm80_path is not None:
        from eostool.eos.hm80 import HM80
        from eostool.formats import hm80

        table = hm80.read(hm80_path)
        found.append(
            (
                "HM80_rock",
                "hm80_rock",
                HM80(table, "HM80_rock", precision="float32"),
                HM80(table, "HM80_rock"),
                hm80_path,
                "Pc",
            )
        )
    aneos_path = real_table("swift/ANEOS_iron_S20.txt.gz")
    if aneos_path is not None:
        from eostool.eos.sesame import Sesame
        from eostool.formats import swift

        table = swift.read(aneos_path)
        found.append(
            (
                "ANEOS_iron",
                "sesame",
                Sesame(table, precision="float32"),
                Sesame(table),
                plain_copy(aneos_path, folder),
                "PcT",
            )
        )
    return found


def _modes() -> tuple[str, ...]:
    """The kernel modes to time: numpy, and compiled when numba is installed."""
    from eostool.eos import compiled

    return ("numpy", "compiled") if compiled.numba_installed() else ("numpy",)


def _same(a, b) -> float:
    """The share (%) of float32 values of a and b with the same bits."""
    a, b = (np.asarray(x, np.float32).view(np.uint32) for x in (a, b))
    return 100.0 * np.mean(a == b)


def _fresh_output_ns(n: int) -> float:
    """ns per state to allocate and first write a float64 output of n points (page faults): the
    part of each eostool call that C, reusing one faulted buffer, does not pay."""
    best = np.inf
    for _ in range(3):
        start = time.perf_counter()
        np.empty(n).fill(0.0)
        best = min(best, time.perf_counter() - start)
    return best * 1e9 / n


def compare(oracle: str) -> list[tuple[str, float, str]]:
    """Rows of ``(label, value, unit)``: per family, quantity and kernel mode (numpy, compiled), C's
    and eostool's ns/state, the ratio and the bit-identical shares (float32 vs C, compiled vs numpy)."""
    os.environ["EOSTOOL_THREADS"] = "1"
    methods = {"P": "pressure", "c": "sound_speed", "T": "temperature", "s": "entropy"}
    modes = _modes()
    rows = []
    with tempfile.TemporaryDirectory(prefix="eostool-swift-c-") as name:
        folder = Path(name)
        for label, family, eos32, eos64, table, quantities in _families(folder):
            if ONLY and label not in ONLY:
                continue
            rho, u = _states(family, eos32)
            np.concatenate([rho, u]).tofile(folder / "in.f32")
            fresh = _fresh_output_ns(rho.size)
            rows.append((f"{label} fresh float64 output, in each call", fresh, "ns/state"))
            if VERBOSE:
                print(f"{rows[-1][0]:<62} {rows[-1][1]:10.4g} {rows[-1][2]}", flush=True)
            for q in "PcTs":
                f32, f64 = getattr(eos32, methods[q]), getattr(eos64, methods[q])
                try:
                    for mode in modes:  # warm up (cold curve, kernels)
                        os.environ["EOSTOOL_KERNELS"] = mode
                        f32(rho[:5000], u[:5000]), f64(rho[:5000], u[:5000])
                except UnsupportedError:
                    continue
                has_c = q in quantities
                best_c = np.inf
                best = {(m, p): np.inf for m in modes for p in ("float32", "float64")}
                into = np.empty(rho.size, np.float32)  # SWIFT's C writes into its particles' array
                best_into = np.inf
                results = {}
                for _ in range(ROUNDS):
                    if has_c:
                        seconds, c_result = _run_c(oracle, family, q, folder, table)
                        best_c = min(best_c, seconds)
                    for mode in modes:
                        os.environ["EOSTOOL_KERNELS"] = mode
                        for precision, func in (("float32", f32), ("float64", f64)):
                            seconds, results[mode, precision] = _best_python(func, rho, u)
                            best[mode, precision] = min(best[mode, precision], seconds)
                    if "compiled" in modes:
                        os.environ["EOSTOOL_KERNELS"] = "compiled"
                        start = time.perf_counter()
                        f32(rho, u, out=into)
                        best_into = min(best_into, time.perf_counter() - start)
                os.environ.pop("EOSTOOL_KERNELS")
                ns = 1e9 / rho.size
                name_q = f"{label} {q}(rho, u)"
                first = len(rows)
                if has_c:
                    rows.append((f"{name_q} SWIFT C", best_c * ns, "ns/state"))
                for (mode, precision), seconds in best.items():
                    rows.append((f"{name_q} eostool {precision} {mode}", seconds * ns, "ns/state"))
                    if has_c:
                        rows.append((f"{name_q} {precision} {mode} / C", seconds / best_c, "x"))
                if np.isfinite(best_into):
                    label_into = f"{name_q} eostool float32 compiled, out= float32"
                    rows.append((label_into, best_into * ns, "ns/state"))
                    if has_c:
                        rows.append((f"{name_q} float32 compiled, out= float32 / C", best_into / best_c, "x"))
                for mode in modes:
                    if has_c:
                        same = _same(results[mode, "float32"], c_result)
                        rows.append((f"{name_q} bit-identical to C (float32 {mode})", same, "%"))
                    if mode != "numpy":
                        for precision in ("float32", "float64"):
                            a, b = results[mode, precision], results["numpy", precision]
                            same = 100.0 * np.mean((a == b) | (np.isnan(a) & np.isnan(b)))
                            rows.append((f"{name_q} {precision} {mode} identical to numpy", same, "%"))
                if VERBOSE:
                    for row in rows[first:]:
                        print(f"{row[0]:<62} {row[1]:10.4g} {row[2]}", flush=True)
    return rows


def bench_swift_c() -> list[tuple[str, float, str]]:
    """eostool's ns/state on one thread beside SWIFT's C (see the module docstring); [] when the
    oracle is absent."""
    oracle = _oracle()
    return compare(oracle) if oracle is not None else []


if __name__ == "__main__":
    VERBOSE = True
    ONLY = sys.argv[1:]
    bench_swift_c()
