"""eostool: fetch, validate, convert, query and plot the EoS tables of SWIFT's planetary EoS.

The public API: :func:`material` gives an evaluable EoS for any SWIFT material; :func:`read_table`
reads a table file in any supported format; :func:`write_table` writes one.
"""

from eostool._version import __version__
from eostool.api import identify_material, load_table, material, read_table
from eostool.formats.registry import write_table


def evaluate(material, rho, u=None, *, T=None, quantities=None, flags=False):  # type: ignore[no-untyped-def]
    """A pandas DataFrame of a material's outputs at (rho, u) or (rho, T), SI units (see
    :func:`eostool.query.evaluate_frame`; needs ``eostool[xarray]``)."""
    from eostool.query import evaluate_frame

    return evaluate_frame(material, rho, u, T=T, quantities=quantities, flags=flags)


__all__ = [
    "__version__",
    "evaluate",
    "identify_material",
    "load_table",
    "material",
    "read_table",
    "write_table",
]
