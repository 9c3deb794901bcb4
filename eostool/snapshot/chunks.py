"""One chunk of a snapshot: which particles, and their evaluation, run in whichever process gets it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from eostool.bulk.dispatch import MaterialSet, distinct, evaluate_mixed, output_dtype
from eostool.snapshot.reader import SnapshotFile, read_particles


@dataclass(frozen=True)
class ChunkTask:
    """Particles start..stop of one snapshot file, and how to evaluate them."""

    file: SnapshotFile
    start: int
    stop: int
    materials: MaterialSet
    quantities: tuple[str, ...]


@dataclass
class ChunkResult:
    ids: NDArray[np.int64]
    material_ids: NDArray[np.int32]
    outputs: dict[str, NDArray[Any]]
    flags: NDArray[np.int32]


def evaluate_chunk(task: ChunkTask) -> ChunkResult:
    """Read and evaluate one chunk (in any process: materials are built once per process)."""
    ids, material_ids, rho, u = read_particles(task.file, task.start, task.stop)
    eoses = {str(k): task.materials.eos(k) for k in distinct(material_ids).tolist()}
    outputs, flags = evaluate_mixed(eoses, material_ids, rho, u, "u", task.quantities, True)
    dtype = output_dtype(list(eoses.values()))
    # float32 when the materials of the whole snapshot compute in float32 (decided by the caller)
    # small types: the result travels back from a worker process or a Dask worker
    outputs = {q: v.astype(dtype) for q, v in outputs.items()}
    return ChunkResult(ids, material_ids.astype(np.int32), outputs, flags.astype(np.int32))
