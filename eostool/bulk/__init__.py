"""Many points at once: points files in and out, a chunk at a time (:mod:`eostool.bulk.points`,
:mod:`eostool.bulk.output`), and each point dispatched to its material (:mod:`eostool.bulk.dispatch`)."""

from eostool.bulk.dispatch import MaterialSet
from eostool.bulk.output import query_arrays, query_file
from eostool.bulk.points import open_points

__all__ = ["MaterialSet", "open_points", "query_arrays", "query_file"]
