"""A Tillotson material as a SWIFT custom-Tillotson parameter file: ``eostool convert Til_granite
--to tillotson-params -o my_til.txt``, the starting point of a Til_custom_0..9 material.

The file is laid out as SWIFT v2026.04's ``set_Til_custom`` (``tillotson.h``) reads it, each number
written with the fewest digits that read back (as a double, and so as the float SWIFT stores) to the
value of the material's ``set_Til_<name>``.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from eostool import materials, resolve
from eostool.errors import FormatError, UnsupportedError
from eostool.formats import registry
from eostool.formats.tillotson_params import read_tillotson_params
from eostool.model import TillotsonParams

#: The name ``--to`` gives the format (the registry's is ``tillotson_params``).
TO = "tillotson-params"


def tillotson_params_of(name: str | Path, *, material: str | None = None) -> TillotsonParams:
    """The parameters of a Tillotson material: a built-in one (Til_iron ... Til_ice, or its ID) or
    a parameter file (Til_custom_0..9). Anything else is an UnsupportedError."""
    if material is None and not resolve.looks_like_path(name):
        _require_tillotson(materials.lookup(name))  # before looking for a table it would not use
    source = resolve.resolve(name, material=material)
    _require_tillotson(source.info)
    if source.info.user_file:
        return read_tillotson_params(source.path)  # type: ignore[arg-type]
    from eostool.eos.tillotson import PARAMS

    return PARAMS[source.info.name]


def _require_tillotson(info: materials.MaterialInfo) -> None:
    if info.kind != materials.TILLOTSON:
        msg = (
            f"{info.name} is not a Tillotson material: only Til_iron, Til_granite, Til_water, "
            "Til_basalt, Til_ice and Til_custom parameter files have Tillotson parameters"
        )
        raise UnsupportedError(msg, argument="to")


def write_params_file(
    name: str | Path, output: str | Path, *, material: str | None = None, force: bool = False
) -> Path:
    """Write the Tillotson material ``name`` to ``output`` as a parameter file SWIFT reads back to the
    same numbers; an existing file is replaced only with ``force``. Returns the path."""
    if Path(output).name.lower().endswith(".gz"):
        msg = "SWIFT opens the parameter file with fopen and reads it as text: do not gzip it"
        raise FormatError(msg, output)
    params = tillotson_params_of(name, material=material)
    label = Path(name).name if resolve.looks_like_path(name) else str(name)
    return registry.write_table(replace(params, name=label), output, "tillotson_params", force=force)
