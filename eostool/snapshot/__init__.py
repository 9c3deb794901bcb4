"""SWIFT snapshots and initial conditions: read the gas particles in SI, evaluate each with its
material's EoS (serially, in processes or on a Dask cluster), write the results."""

from eostool.snapshot.reader import Snapshot, open_snapshot, read_particles
from eostool.snapshot.run import query_snapshot

__all__ = ["Snapshot", "open_snapshot", "query_snapshot", "read_particles"]
