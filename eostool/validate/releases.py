"""The SWIFT releases whose table loaders validation models, and what each one changes.

Read from SWIFT's own history (repository SWIFTSIM/SWIFT, ``src/equation_of_state/planetary/``):

- v2025.04 and v2025.10 have the same loaders; between them only ``get_eos_tables.sh`` changed (its
  download URLs went from http to https).
- v2026.01 takes commit 6ad6b93d0 "Fix EoS edge cases" (2025-11-19), which changes
  ``load_table_SESAME`` in ``sesame.h``: before it, the loader decremented ``num_rho`` and ``num_T``
  and read the first density, the first temperature and the whole row and column at them into an
  ``ignore`` variable (the "rho = 0, T = 0" placeholders), whatever they held; from it on, every
  node is kept, and a first density or temperature that is zero is replaced by 1e-5 times the next
  one before the logarithms are taken. The same commit clamps the density index into the table
  before the u slice is looked up in ``SESAME_pressure_from_internal_energy`` and its siblings
  (before, a density outside the table read outside the u array).
- v2026.04 has the same planetary loaders as v2026.01.

``hm80.h``, the version dates SWIFT requires (``set_*`` in ``sesame.h`` and ``hm80.h``) and the
monotonic-u fix in ``prepare_table_SESAME`` are the same in all four releases.
"""

from __future__ import annotations

from dataclasses import dataclass

from eostool.errors import EosToolError


@dataclass(frozen=True)
class SwiftRelease:
    """One SWIFT release and the loader behaviour validation depends on.

    ``skips_first_nodes``: ``load_table_SESAME`` discards the first rho and T and the data at them.
    ``fills_zero_first_node``: a zero first rho or T is replaced by 1e-5 times the second.
    ``clamps_rho_first``: look-ups clamp the density index before reading a u slice.
    """

    name: str
    skips_first_nodes: bool
    fills_zero_first_node: bool
    clamps_rho_first: bool


#: The releases eostool knows, oldest first; the last is the default.
RELEASES: dict[str, SwiftRelease] = {
    r.name: r
    for r in (
        SwiftRelease("v2025.04", skips_first_nodes=True, fills_zero_first_node=False, clamps_rho_first=False),
        SwiftRelease("v2025.10", skips_first_nodes=True, fills_zero_first_node=False, clamps_rho_first=False),
        SwiftRelease("v2026.01", skips_first_nodes=False, fills_zero_first_node=True, clamps_rho_first=True),
        SwiftRelease("v2026.04", skips_first_nodes=False, fills_zero_first_node=True, clamps_rho_first=True),
    )
}
NEWEST = next(reversed(RELEASES.values()))
#: The first release that keeps the first rho and T nodes.
KEEPS_FIRST_NODES_SINCE = "v2026.01"


def swift_release(name: str | SwiftRelease | None = None) -> SwiftRelease:
    """The release called ``name`` (``v2026.04`` or ``2026.04``); None gives the newest."""
    if isinstance(name, SwiftRelease):
        return name
    if name is None:
        return NEWEST
    key = str(name).strip()
    key = key if key.startswith("v") else f"v{key}"
    if key not in RELEASES:
        msg = f"unknown SWIFT release {name!r}; known: {', '.join(RELEASES)}"
        raise EosToolError(msg)
    return RELEASES[key]
