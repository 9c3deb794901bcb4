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
from common import best_time, plain_copy, real_table

IRON, FORSTERITE = "swift/ANEOS_iron_S20.txt.gz", "swift/ANEOS_forsterite_S19.txt.gz"
ROWS = 1_000_000
TEXT_BLOCK = 1 << 15  # rows of CSV text made at a time, about what one 1 MB block of input holds
PARTICLES = int(float(os.environ.get("EOSTOOL_BENCH_PARTICLES", "1e7")))
EOSTOOL = [sys.executable, "-m", "eostool"]


def cli_env(extra: dict[str, str] | None = None) -> dict[str, str]:
    """The environment of a timed command: as an installed eostool runs, from compiled bytecode
    (a sandbox that sets PYTHONDONTWRITEBYTECODE would recompile every module at each start)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return env | (extra or {})


def _compile_eostool() -> None:
    import compileall

    import eostool

    compileall.compile_dir(Path(eostool.__file__).parent, quiet=1)


def run_cli(args: list[str], env: dict[str, str] | None = None) -> tuple[float, float, float]:
    """Wall time (s), CPU time (s, user + system, worker processes included) and peak memory (MB,
    the largest resident set of the command's own process) of one ``eostool`` command."""
    with tempfile.NamedTemporaryFile("r", suffix=".time") as report:
        command = ["/usr/bin/time", "-o", report.name, "-f", "%e %U %S %M", *EOSTOOL, *args]
        done = subprocess.run(
            command, env=env or cli_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
        )
        if done.returncode != 0:
            raise RuntimeError(done.stderr.decode())
        wall, user, system, peak_kb = report.read().split()[-4:]
    return float(wall), float(user) + float(system), float(peak_kb) / 1024


def best_of(runs: list[tuple[float, float, float]]) -> tuple[float, float, float]:
    """The least wall time, CPU time and memory of several runs of a command."""
    return min(r[0] for r in runs), min(r[1] for r in runs), min(r[2] for r in runs)


def best_cpu_time(func: Any, repeats: int) -> float:
    """The least CPU time (s) of ``repeats`` calls: on a shared machine wall times vary by 2x."""
    func()
    times = []
    for _ in range(repeats):
        start = time.process_time()
        func()
        times.append(time.process_time() - start)
    return min(times)


def _points_csv(folder: Path, rows: int = ROWS) -> tuple[Path, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(1)
    rho, u = 10 ** rng.uniform(2, 4.5, rows), 10 ** rng.uniform(4, 8, rows)
    path = folder / f"pts{rows}.csv"
    with open(path, "w") as f:
        f.write("rho,u\n")
        np.savetxt(f, np.c_[rho, u], delimiter=",", fmt="%.17g")
    return path, rho, u


def bench_query_input_csv() -> list[tuple[str, float, str]]:
    """``eostool query ANEOS_iron --input pts.csv -o out.csv`` on 1e6 rows, in one thread and in the
    default threads (the cores, up to 4), against the API's evaluation plus pyarrow's parse; and the
    command's fixed cost (start-up, the table, its kept buckets), measured on 10 rows."""
    import pyarrow.csv as pa_csv

    import eostool

    table = real_table(IRON)
    if table is None:
        return []
    _compile_eostool()
    with tempfile.TemporaryDirectory(prefix="eostool-bench-") as folder:
        points, rho, u = _points_csv(Path(folder))
        few, _, _ = _points_csv(Path(folder), 10)
        iron = eostool.material("ANEOS_iron", table=table)
        evaluate_cpu = best_cpu_time(lambda: iron.evaluate(rho, u), 3)
        evaluate_wall = best_time(lambda: iron.evaluate(rho, u), 3)
        parse_cpu = best_cpu_time(lambda: pa_csv.read_csv(points), 3)
        parse_wall = best_time(lambda: pa_csv.read_csv(points), 3)
        base = ["query", "ANEOS_iron", "--table", str(table), "-o", f"{folder}/o.csv", "--force"]
        run_cli([*base, "--input", str(few)])  # warm: the table's cached copy and buckets exist
        one = best_of([run_cli([*base, "--input", str(points), "-j", "1"]) for _ in range(3)])
        default = best_of([run_cli([*base, "--input", str(points)]) for _ in range(3)])
        fixed = best_of([run_cli([*base, "--input", str(few)]) for _ in range(3)])
        outputs = iron.evaluate(rho, u)
        text_cpu = best_cpu_time(lambda: _csv_text(rho, u, outputs), 3)
    label = "query --input 1e6 CSV rows"
    api_wall, api_cpu = evaluate_wall + parse_wall, evaluate_cpu + parse_cpu
    return [
        (f"{label}: API evaluate (P, c, T, s), wall", evaluate_wall, "s"),
        (f"{label}: pyarrow read_csv, wall (its threads)", parse_wall, "s"),
        (f"{label}: API evaluate + parse, CPU", api_cpu, "s"),
        (f"{label}, -j 1: CLI wall", one[0], "s"),
        (f"{label}, -j 1: CLI CPU", one[1], "s"),
        (f"{label}, default threads: CLI wall", default[0], "s"),
        (f"{label}, default threads: CLI CPU", default[1], "s"),
        (
            f"{label}, default threads: CLI wall / (API + parse) wall (target <= 1.5)",
            default[0] / api_wall,
            "x",
        ),
        (f"{label}, -j 1: CLI CPU / (API + parse) CPU", one[1] / api_cpu, "x"),
        (f"{label}: the command on 10 rows (start-up, table, buckets), wall", fixed[0], "s"),
        (
            f"{label}, default threads: (CLI - 10-row CLI) / (API + parse), wall",
            (default[0] - fixed[0]) / api_wall,
            "x",
        ),
        (f"{label}, -j 1: CLI peak memory (target <= 300)", one[2], "MB"),
        (f"{label}, default threads: CLI peak memory (target <= 300)", default[2], "MB"),
        (f"{label}: of which start-up imports, CPU", _startup_cpu(), "s"),
        (
            f"{label}: of which shortest-text CSV of 6 columns, CPU",
            text_cpu,
            "s",
        ),
    ]


def _csv_text(rho: np.ndarray, u: np.ndarray, outputs: dict[str, np.ndarray]) -> bytes:
    """The CSV body the CLI writes: inputs as float64, outputs as float32, shortest round-trip text."""
    from eostool.bulk.csv_text import csv_rows

    columns = [rho, u, *(v.astype(np.float32) for v in outputs.values())]
    return b"".join(csv_rows([c[i : i + TEXT_BLOCK] for c in columns]) for i in range(0, ROWS, TEXT_BLOCK))


def _startup_cpu() -> float:
    """CPU time (s) of the imports of ``eostool query --input``, the best of 3 fresh processes."""
    code = (
        "import time; t = time.process_time(); import eostool.cli.main, eostool.cli.query, "
        "eostool.bulk.output, pyarrow.csv, pyarrow.compute, orjson, h5py; print(time.process_time() - t)"
    )
    runs = [
        subprocess.run([sys.executable, "-c", code], capture_output=True, check=True, env=cli_env())
        for _ in range(3)
    ]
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
        for spec in tables[1::2]:  # the tables' cached copies, made before the timed runs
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
        import dask

        # README, "On a cluster": eostool's tasks raise the workers' mmap threshold; a user's own
        # MALLOC_MMAP_THRESHOLD_ of 128 kB shows what Dask's trim setting alone gives
        for name, mmap in (("Dask's settings", None), ("mmap threshold kept at 128 kB", 128 << 10)):
            setting = (
                {} if mmap is None else {"distributed.nanny.pre-spawn-environ.MALLOC_MMAP_THRESHOLD_": mmap}
            )
            with (
                dask.config.set(setting),
                LocalCluster(
                    n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0"
                ) as cluster,
            ):
                wall_cold = run_cli([*args, "--scheduler", cluster.scheduler_address])[
                    0
                ]  # workers load tables
                wall_d, _, peak_d = run_cli([*args, "--scheduler", cluster.scheduler_address])
            rows += [
                (f"{label}, Dask 2 workers ({name}): wall time, new workers", wall_cold, "s"),
                (f"{label}, Dask 2 workers ({name}): wall time, workers that ran it before", wall_d, "s"),
                (f"{label}, Dask 2 workers ({name}): speed-up over 1 process", wall_1 / wall_d, "x"),
                (f"{label}, Dask 2 workers ({name}): client peak memory", peak_d, "MB"),
            ]
    return rows


def bench_aneos_text_and_cached_load() -> list[tuple[str, float, str]]:
    """``material("ANEOS_iron", table=...)``: from the 41 MB text table and from its gzipped file
    (cache off), from the cached copy; and the first (rho, u) look-up, with its buckets built
    and with the buckets kept beside the copy."""
    gz = real_table(IRON)
    if gz is None:
        return []
    code = (  # CPU times: the machine is shared, and wall times there vary by a factor of two
        "import sys, time, numpy as np; import eostool; t = time.process_time(); "
        "m = eostool.material('ANEOS_iron', table=sys.argv[1]); t1 = time.process_time(); "
        "m.pressure(np.array([8000.0]), np.array([1e6])); t2 = time.process_time(); "
        "print(t1 - t, t2 - t1)"
    )

    def run(table: Path, env: dict[str, str]) -> tuple[float, float]:
        out = subprocess.run(
            [sys.executable, "-c", code, str(table)], env=env, capture_output=True, check=True
        )
        load, first = out.stdout.split()
        return float(load), float(first)

    _compile_eostool()
    with tempfile.TemporaryDirectory(prefix="eostool-bench-") as folder:
        text = plain_copy(gz, Path(folder))
        off = cli_env({"EOSTOOL_CACHE_DIR": "off"})
        from_text = min(run(text, off) for _ in range(3))
        from_gz = min(run(gz, off) for _ in range(3))
        cached_env = cli_env({"EOSTOOL_CACHE_DIR": f"{folder}/cache"})
        run(text, cached_env)  # writes the copy and the buckets
        cached = min(run(text, cached_env) for _ in range(3))
    return [
        ("ANEOS_iron material() from its 41 MB text, cache off (CPU, target <= 0.3)", from_text[0], "s"),
        ("ANEOS_iron material() from the .txt.gz, cache off (CPU)", from_gz[0], "s"),
        ("ANEOS_iron material() from the cached copy (CPU)", cached[0], "s"),
        ("ANEOS_iron first (rho, u) look-up, buckets built (CPU)", from_text[1], "s"),
        ("ANEOS_iron first (rho, u) look-up, buckets kept from a run before (CPU)", cached[1], "s"),
    ]
