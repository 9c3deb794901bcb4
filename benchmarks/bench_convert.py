"""Conversion speed: the ANEOS_iron text parse, and a batch of every real SWIFT table to HDF5 with -j 2.

Real tables come from ``$EOSTOOL_REAL_TABLES`` or ``../shared/tables`` beside the repo; each benchmark
returns ``[]`` when they are absent.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from common import real_table


def _real_tables() -> Path | None:
    folder = real_table("swift")
    return folder if folder is not None and folder.is_dir() else None


def bench_convert_aneos_parse() -> list[tuple[str, float, str]]:
    """Seconds to parse ANEOS_iron_S20.txt(.gz), 41 MB of SWIFT text (best of 3)."""
    from eostool.formats import swift

    base = _real_tables()
    path = (
        None
        if base is None
        else next(
            (p for p in (base / "ANEOS_iron_S20.txt", base / "ANEOS_iron_S20.txt.gz") if p.exists()), None
        )
    )
    if path is None:
        return []
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        swift.read(path)
        best = min(best, time.perf_counter() - start)
    return [(f"convert: parse {path.name} (SWIFT text)", best, "s")]


def bench_convert_batch_to_hdf5() -> list[tuple[str, float, str]]:
    """Wall time of converting every table in the real swift/ folder to HDF5 with 2 worker processes."""
    from eostool import convert as conv

    base = _real_tables()
    if base is None:
        return []
    options = conv.ConvertOptions(to="hdf5", force=True)
    with tempfile.TemporaryDirectory(prefix="eostool-bench-") as out:
        start = time.perf_counter()
        plan = conv.plan_batch([base], options, out_dir=out)
        results = conv.run_batch(plan, options, jobs=2)
        wall = time.perf_counter() - start
    failed = [r for r in results if r.status != conv.CONVERTED]
    if failed:
        msg = f"batch conversion failed for {', '.join(str(r.source) for r in failed)}"
        raise RuntimeError(msg)
    return [(f"convert: batch of {len(results)} swift/ tables to HDF5, -j 2 (wall)", wall, "s")]
