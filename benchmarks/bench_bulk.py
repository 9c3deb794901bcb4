"""Whole simulations (issue 12): ``query --input`` on 1e6 CSV rows, a synthetic two-material snapshot of
1e7 particles in one process, ``-j 2`` and a 2-worker Dask cluster, and the ANEOS_iron text and cached loads.

Targets: ``query --input`` at most 1.5x the API evaluation plus the CSV parse, and at most 300 MB;
the snapshot's particles per second per core; the whole ANEOS_iron load at most 0.3 s.
The CLI runs as a subprocess under ``/usr/bin/time``, which gives its peak memory.
``EOSTOOL_BENCH_PARTICLES`` sets the snapshot size (default 1e7). Real tables come from
``../shared/tables``; without ANEOS_iron and ANEOS_forsterite the snapshot uses Tillotson iron and
granite, and the benchmarks that need the iron table are skipped.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from common import real_table

IRON, FORSTERITE = "swift/ANEOS_iron_S20.txt.gz", "swift/ANEOS_forsterite_S19.txt.gz"
ROWS = 1_000_000
TEXT_BLOCK = 1 << 15  # rows of CSV text made at a time, about what one 1 MB block of input holds
PARTICLES = int(float(os.environ.get("EOSTOOL_BENCH_PARTICLES", "1e7")))
EOSTOOL = [sys.executable, "-m", "eostool"]


def run_cli(args: list[str], env: dict[str, str] | None = None) -> tuple[float, float, float]:
    """Wall time (s), CPU time (s, user + system, worker processes included) and peak memory (MB,
    the largest resident set of the command's own process) of one ``eostool`` command."""
    with tempfile.NamedTemporaryFile("r", suffix=".time") as report:
        command = ["/usr/bin/time", "-o", report.name, "-f", "%e %U %S %M", *EOSTOOL, *args]
        done = subprocess.run(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if done.returncode != 0:
            raise RuntimeError(done.stderr.decode())
        wall, user, system, peak_kb = report.read().split()[-4:]
    return float(wall), float(user) + float(system), float(peak_kb) / 1024


def best_cpu_time(func: Any, repeats: int) -> float:
    """The least CPU time (s) of ``repeats`` calls: on a shared machine wall times vary by 2x."""
    func()
    times = []
    for _ in range(repeats):
        start = time.process_time()
        func()
        times.append(time.process_time() - start)
    return min(times)


def _points_csv(folder: Path) -> tuple[Path, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(1)
    rho, u = 10 ** rng.uniform(2, 4.5, ROWS), 10 ** rng.uniform(4, 8, ROWS)
    path = folder / "pts.csv"
    with open(path, "w") as f:
        f.write("rho,u\n")
        np.savetxt(f, np.c_[rho, u], delimiter=",", fmt="%.17g")
    return path, rho, u


def bench_query_input_csv() -> list[tuple[str, float, str]]:
    """``eostool query ANEOS_iron --input pts.csv -o out.csv`` on 1e6 rows, against the API, and where
    the CLI's time goes: start-up imports, the cached table, the ln u buckets, the text of the numbers."""
    import pyarrow.csv as pa_csv

    import eostool

    table = real_table(IRON)
    if table is None:
        return []
    with tempfile.TemporaryDirectory(prefix="eostool-bench-") as folder:
        points, rho, u = _points_csv(Path(folder))
        iron = eostool.material("ANEOS_iron", table=table)
        iron.evaluate(rho[:10], u[:10])  # the buckets, built on the first look-up
        evaluate = best_cpu_time(lambda: iron.evaluate(rho, u), 3)
        parse = best_cpu_time(lambda: pa_csv.read_csv(points), 3)
        outputs = iron.evaluate(rho, u)
        text = best_cpu_time(lambda: _csv_text(rho, u, outputs), 3)
        args = ["query", "ANEOS_iron", "--table", str(table), "--input", str(points), "-o", f"{folder}/o.csv"]
        run_cli([*args, "--force"])  # warm: the table's cached HDF5 copy exists
        runs = [run_cli([*args, "--force"]) for _ in range(3)]
    cpu, peak = min(r[1] for r in runs), min(r[2] for r in runs)
    label = "query --input 1e6 CSV rows"
    return [
        (f"{label}: CLI wall time (best of 3)", min(r[0] for r in runs), "s"),
        (f"{label}: CLI CPU time (best of 3)", cpu, "s"),
        (f"{label}: API evaluate (P, c, T, s), CPU", evaluate, "s"),
        (f"{label}: pyarrow CSV parse, CPU", parse, "s"),
        (f"{label}: CLI CPU / (API + parse) (target <= 1.5)", cpu / (evaluate + parse), "x"),
        (f"{label}: CLI peak memory (best of 3, target <= 300)", peak, "MB"),
        (f"{label}: of which start-up imports, CPU", _startup_cpu(), "s"),
        (f"{label}: of which shortest-text CSV of 6 columns, CPU", text, "s"),
    ]


def _csv_text(rho: np.ndarray, u: np.ndarray, outputs: dict[str, np.ndarray]) -> bytes:
    """The CSV body the CLI writes: inputs as float64, outputs as float32, shortest round-trip text."""
    from eostool.bulk.points import csv_bytes, text_column

    columns = [rho, u, *(v.astype(np.float32) for v in outputs.values())]
    return b"".join(
        csv_bytes([text_column(c[i : i + TEXT_BLOCK]) for c in columns]) for i in range(0, ROWS, TEXT_BLOCK)
    )


def _startup_cpu() -> float:
    """CPU time (s) of the imports of ``eostool query --input``, the best of 3 fresh processes."""
    code = (
        "import time; t = time.process_time(); import eostool.cli.main, eostool.cli.query, "
        "eostool.bulk.output, pyarrow.csv, pyarrow.compute; print(time.process_time() - t)"
    )
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, check=True) for _ in range(3)]
    return min(float(r.stdout) for r in runs)


def _snapshot(folder: Path) -> tuple[Path, list[str]]:
    """A two-material snapshot in SWIFT's layout, SI units; tables where present, else Tillotson."""
    import h5py

    iron, forsterite = real_table(IRON), real_table(FORSTERITE)
    if iron is not None and forsterite is not None:
        ids, tables = (401, 400), ["--table", f"401={iron}", "--table", f"400={forsterite}"]
    else:
        ids, tables = (100, 101), []
    rng = np.random.default_rng(2)
    path = folder / "snap.hdf5"
    with h5py.File(path, "w") as f:
        f.create_group("Header").attrs["NumFilesPerSnapshot"] = 1
        units = f.create_group("Units")
        for name, value in (
            ("mass in cgs (U_M)", 1000.0),
            ("length in cgs (U_L)", 100.0),
            ("time in cgs (U_t)", 1.0),
        ):
            units.attrs[f"Unit {name}"] = value
        gas = f.create_group("PartType0")
        mat = np.where(rng.random(PARTICLES) < 0.3, ids[0], ids[1]).astype(np.int32)
        rho = np.where(mat == ids[0], rng.uniform(6000, 14000, PARTICLES), rng.uniform(2500, 6000, PARTICLES))
        gas["Densities"] = rho.astype(np.float32)
        del rho
        gas["InternalEnergies"] = (10 ** rng.uniform(5, 7, PARTICLES)).astype(np.float32)
        gas["MaterialIDs"] = mat
        gas["ParticleIDs"] = np.arange(PARTICLES, dtype=np.int64)
    return path, tables


def bench_snapshot() -> list[tuple[str, float, str]]:
    """A synthetic snapshot (30 % iron, 70 % forsterite) in one process, in 2 and on a 2-worker cluster."""
    from distributed import LocalCluster

    rows = []
    with tempfile.TemporaryDirectory(prefix="eostool-bench-") as folder:
        snap, tables = _snapshot(Path(folder))
        args = ["query", "--snapshot", str(snap), *tables, "-o", f"{folder}/eos.hdf5", "--force"]
        for spec in tables[1::2]:  # the tables' cached HDF5 copies, made before the timed runs
            key, path = spec.split("=", 1)
            run_cli(["query", key, "--table", path, "--rho", "5000", "--u", "1e6"])
        label = f"snapshot {PARTICLES:.0e} particles"
        wall_1, cpu_1, peak_1 = run_cli(args)
        rows += [
            (f"{label}, 1 process: wall time", wall_1, "s"),
            (f"{label}, 1 process: particles/s/core", PARTICLES / cpu_1, "1/s"),
            (f"{label}, 1 process: peak memory", peak_1, "MB"),
        ]
        wall_2, cpu_2, peak_2 = run_cli([*args, "-j", "2"])
        rows += [
            (f"{label}, -j 2: wall time", wall_2, "s"),
            (f"{label}, -j 2: speed-up over 1 process", wall_1 / wall_2, "x"),
            (f"{label}, -j 2: particles/s/core", PARTICLES / cpu_2, "1/s"),
            (f"{label}, -j 2: peak memory of one process", peak_2, "MB"),
        ]
        with LocalCluster(
            n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
        ) as cluster:
            wall_d, _, peak_d = run_cli([*args, "--scheduler", cluster.scheduler_address])
        rows += [
            (f"{label}, Dask 2 workers: wall time", wall_d, "s"),
            (f"{label}, Dask 2 workers: speed-up over 1 process", wall_1 / wall_d, "x"),
            (f"{label}, Dask 2 workers: client peak memory", peak_d, "MB"),
        ]
    return rows


def bench_aneos_text_and_cached_load() -> list[tuple[str, float, str]]:
    """``material("ANEOS_iron", table=...)``: from text (cache off), from the cached HDF5 copy, and
    the buckets of the first (rho, u) look-up."""
    table = real_table(IRON)
    if table is None:
        return []
    code = (  # CPU times: the machine is shared, and wall times there vary by a factor of two
        "import sys, time, numpy as np; import eostool; t = time.process_time(); "
        "m = eostool.material('ANEOS_iron', table=sys.argv[1]); t1 = time.process_time(); "
        "m.pressure(np.array([8000.0]), np.array([1e6])); t2 = time.process_time(); "
        "print(t1 - t, t2 - t1)"
    )

    def run(env: dict[str, str]) -> tuple[float, float]:
        out = subprocess.run(
            [sys.executable, "-c", code, str(table)], env=env, capture_output=True, check=True
        )
        load, first = out.stdout.split()
        return float(load), float(first)

    with tempfile.TemporaryDirectory(prefix="eostool-bench-") as folder:
        text = min(run({**os.environ, "EOSTOOL_CACHE_DIR": "off"}) for _ in range(3))
        cached_env = {**os.environ, "EOSTOOL_CACHE_DIR": folder}
        run(cached_env)  # writes the copy
        cached = min(run(cached_env) for _ in range(3))
    return [
        ("ANEOS_iron material() from gzipped text, cache off (CPU, target <= 0.3)", text[0], "s"),
        ("ANEOS_iron material() from the cached HDF5 copy (CPU, target <= 0.3)", cached[0], "s"),
        ("ANEOS_iron first (rho, u) look-up, ln u buckets built (CPU)", cached[1], "s"),
    ]
