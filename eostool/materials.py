"""The registry of SWIFT's planetary materials, kept as data.

SWIFT numbers its materials ``material_ID = type * 100 + unit`` (``src/equation_of_state/planetary/``
``equation_of_state.h``). Each entry says which evaluation core serves it, which table file SWIFT's
download script provides for it and which ``version_date`` SWIFT's loader demands in that file.

Sources, all SWIFT v2026.04 (tag v2026.04, ``src/equation_of_state/planetary/``): the IDs from
``equation_of_state.h`` (``enum eos_planetary_material_id``; 190-199 from
``eos_planetary_Til_custom_base_id`` = 190 and the ``Til_custom[10]`` of ``struct eos_parameters``;
900-909 from ``eos_planetary_type_custom`` = 9 and ``custom[10]``); HM80 version dates from
``hm80.h`` ``set_HM80_HHe`` / ``_ice`` / ``_rock``; SESAME-style ones from ``sesame.h``
``set_SESAME_iron`` ... ``set_ANEOS_Fe85Si15`` (``set_custom`` sets 0: not checked); file names from
``examples/Planetary/EoSTables/get_eos_tables.sh``.
Other modules (query, validate, fetch, plot) read this registry; none of them repeat its facts.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from pathlib import Path

from eostool.errors import MaterialError

#: Kinds of evaluation core.
IDEAL_GAS = "ideal_gas"
TILLOTSON = "tillotson"
HM80 = "hm80"
SESAME = "sesame"


@dataclass(frozen=True)
class MaterialInfo:
    """One SWIFT material: its ID, name, evaluation kind, table file and required version_date.

    ``table_file`` is None for analytic materials and for user-supplied (custom) tables;
    ``version_date`` is None where SWIFT does not check it (analytic and custom materials).
    ``user_file`` is True where SWIFT reads a file the user provides (custom Tillotson, custom tables).
    """

    id: int
    name: str
    kind: str
    table_file: str | None = None
    version_date: int | None = None
    user_file: bool = False
    description: str = ""

    @property
    def needs_file(self) -> bool:
        """Whether evaluating this material needs a file (a table or a parameter file)."""
        return self.table_file is not None or self.user_file


def _build_registry() -> tuple[MaterialInfo, ...]:
    entries = [
        # equation_of_state.h: eos_planetary_id_idg_def = 0, eos_planetary_id_Til_iron = 100, ...
        MaterialInfo(0, "idg_def", IDEAL_GAS, description="ideal gas, gamma = 5/3 by default"),
        MaterialInfo(100, "Til_iron", TILLOTSON, description="Tillotson iron (Melosh 1989)"),
        MaterialInfo(101, "Til_granite", TILLOTSON, description="Tillotson granite (Melosh 1989)"),
        MaterialInfo(102, "Til_water", TILLOTSON, description="Tillotson water (Melosh 1989)"),
        MaterialInfo(103, "Til_basalt", TILLOTSON, description="Tillotson basalt (Benz & Asphaug 1999)"),
        MaterialInfo(104, "Til_ice", TILLOTSON, description="Tillotson ice (Benz & Asphaug 1999)"),
    ]
    entries += [
        MaterialInfo(
            190 + i,
            f"Til_custom_{i}",
            TILLOTSON,
            user_file=True,
            description="Tillotson, parameters from a user file",
        )
        for i in range(10)
    ]
    hm80 = [
        ("HM80_HHe", "Hubbard & MacFarlane (1980) H-He atmosphere"),
        ("HM80_ice", "Hubbard & MacFarlane (1980) ice mix"),
        ("HM80_rock", "Hubbard & MacFarlane (1980) rock mix"),
    ]
    # hm80.h set_HM80_*: version_date = 20230710 for all three
    entries += [
        MaterialInfo(200 + i, name, HM80, f"{name}.txt", 20230710, description=desc)
        for i, (name, desc) in enumerate(hm80)
    ]
    # sesame.h set_SESAME_iron ... set_ANEOS_Fe85Si15: the version_date of each
    sesame = [
        (300, "SESAME_iron", "SESAME_iron_2140.txt", 20220714, "SESAME 2140 iron"),
        (301, "SESAME_basalt", "SESAME_basalt_7530.txt", 20220714, "SESAME 7530 basalt"),
        (302, "SESAME_water", "SESAME_water_7154.txt", 20220714, "SESAME 7154 water"),
        (303, "SS08_water", "SS08_water.txt", 20220714, "Senft & Stewart (2008) water"),
        (304, "AQUA", "AQUA_H20.txt", 20220714, "AQUA water (Haldemann et al. 2020)"),
        (305, "CMS19_H", "CMS19_H.txt", 20220905, "Chabrier et al. (2019) hydrogen"),
        (306, "CMS19_He", "CMS19_He.txt", 20220905, "Chabrier et al. (2019) helium"),
        (307, "CD21_HHe", "CD21_HHe.txt", 20220905, "Chabrier & Debras (2021) H-He, Y = 0.245"),
        (
            400,
            "ANEOS_forsterite",
            "ANEOS_forsterite_S19.txt",
            20220714,
            "ANEOS forsterite (Stewart et al. 2019)",
        ),
        (401, "ANEOS_iron", "ANEOS_iron_S20.txt", 20220714, "ANEOS iron (Stewart 2020)"),
        (402, "ANEOS_Fe85Si15", "ANEOS_Fe85Si15_S20.txt", 20220714, "ANEOS Fe85Si15 (Stewart 2020)"),
    ]
    entries += [MaterialInfo(i, n, SESAME, f, d, description=desc) for i, n, f, d, desc in sesame]
    entries += [
        MaterialInfo(
            900 + i,
            f"custom_{i}",
            SESAME,
            user_file=True,
            description="SESAME-style table from a user file; version_date not checked",
        )
        for i in range(10)
    ]
    return tuple(entries)


MATERIALS: tuple[MaterialInfo, ...] = _build_registry()
_BY_ID = {m.id: m for m in MATERIALS}
_BY_NAME = {m.name.lower(): m for m in MATERIALS}
_BY_FILE = {m.table_file.lower(): m for m in MATERIALS if m.table_file}


def _normalise(text: str) -> str:
    return re.sub(r"[\s\-]+", "_", text.strip()).lower()


def lookup(name_or_id: str | int) -> MaterialInfo:
    """Return the material named by ``name_or_id``: a name in any case (``ANEOS_iron``) or an ID (401).

    An unknown one raises :class:`MaterialError` that lists the close matches.
    """
    key = str(name_or_id).strip()
    if re.fullmatch(r"\d+", key):
        if int(key) in _BY_ID:
            return _BY_ID[int(key)]
        msg = f"unknown material ID {key}; SWIFT's IDs are {describe_id_ranges()}"
        raise MaterialError(msg)
    found = _BY_NAME.get(_normalise(key))
    if found is not None:
        return found
    close = difflib.get_close_matches(_normalise(key), list(_BY_NAME), n=4, cutoff=0.5)
    hint = (
        "did you mean " + ", ".join(_BY_NAME[c].name for c in close) + "?"
        if close
        else "known materials: " + known_names()
    )
    msg = f"unknown material {key!r}; {hint}"
    raise MaterialError(msg)


def by_table_file(path: str | Path) -> MaterialInfo | None:
    """The material whose published table file has this file name (``.gz`` allowed), or None."""
    name = Path(path).name.lower()
    name = name.removesuffix(".gz")
    return _BY_FILE.get(name)


def by_material_line(line: str) -> MaterialInfo | None:
    """The material named on a table's ``# Material ...`` header line, or None when it names none.

    ``# Material SESAME iron`` and ``# Material ANEOS_iron`` both name a registry entry.
    """
    match = re.match(r"\s*#\s*Material\s+(.+)", line)
    if not match:
        return None
    return _BY_NAME.get(_normalise(match.group(1)))


def known_names() -> str:
    """All material names in one line, the numbered custom ones folded (``custom_0..9``)."""
    names = [m.name for m in MATERIALS if not re.search(r"custom_[1-9]$", m.name)]
    return ", ".join(n.replace("custom_0", "custom_0..9") for n in names)


def describe_id_ranges() -> str:
    """A one-line summary of the ID ranges, for messages and help."""
    return (
        "0 (ideal gas), 100-104 and 190-199 (Tillotson), 200-202 (HM80), "
        "300-307 and 400-402 (SESAME-style), 900-909 (custom tables)"
    )
