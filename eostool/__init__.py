"""eostool: fetch, validate, convert, query and plot the EoS tables of SWIFT's planetary EoS.

The public API: :func:`material` gives an evaluable EoS for any SWIFT material; :func:`read_table`
reads a table file in any supported format; :func:`write_table` writes one; :func:`hugoniot` and
:func:`isentrope` give shock curves (:mod:`eostool.shock`).
"""

from eostool._version import __version__
from eostool.api import identify_material, load_table, material, read_table
from eostool.formats.registry import write_table
from eostool.query import evaluate_frame as evaluate  # a DataFrame of results (eostool[xarray])
from eostool.shock import hugoniot, isentrope

__all__ = [
    "__version__",
    "evaluate",
    "hugoniot",
    "identify_material",
    "isentrope",
    "load_table",
    "material",
    "read_table",
    "write_table",
]
