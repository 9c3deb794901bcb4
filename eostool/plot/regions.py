"""The regions a figure sets apart, computed without matplotlib: floors and placeholders, the default
window where a table holds physical values, the two-phase region, the points SWIFT treats specially,
the cold curve, round isotherm temperatures.

Units are SI (rho kg/m^3, T K, u J/kg, P Pa, c m/s, s J/K/kg).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from eostool.eos.base import EoS, Flag
from eostool.eos.trust import DESCRIPTIONS, FLAG_OF, Kind, NodeTrust, classify, special
from eostool.eos.trust import Special as Special  # (the floor detection is the core's; figures use it here)
from eostool.eos.trust import floor_value as floor_value
from eostool.model import FloatArray, SesameTable

BoolArray = NDArray[np.bool_]

#: The default window keeps the shortest stretch of each log axis holding this share of the nodes
#: that carry physical values, widened by FOCUS_MARGIN decades on both sides (so a grid spaced
#: evenly in log keeps its whole span, and a sparse log tail -- ANEOS's 1e-17 kg/m^3 vapour -- is cut).
FOCUS_SHARE = 0.8
FOCUS_MARGIN = 2.5

#: Groups of SWIFT's special rules (eostool.eos.base.Flag bits), as the --flags overlay draws them.
FLAG_GROUPS = (
    ("outside the table (extrapolated)", Flag.RHO_BELOW | Flag.RHO_ABOVE | Flag.Y_BELOW | Flag.Y_ABOVE),
    ("lowest-T fall-back", Flag.LOWEST_T_FALLBACK),
    ("floor or cut-off", Flag.FLOOR),
    # the table's nodes not to trust (eostool.eos.trust), each named apart
    ("held or copied nodes", Flag.HELD),
    ("P falls with T", Flag.P_FALLS_WITH_T),
    ("tension, P < 0", Flag.TENSION),
    ("u below the cold curve", Flag.BELOW_COLD_CURVE),
)  # PHASE_EDGE is left out: the dome's outline (and the other transitions' lines) draw those cells


def focus(axis: FloatArray, keep: BoolArray) -> tuple[float, float]:
    """The default span of one log axis: the shortest stretch holding FOCUS_SHARE of the kept
    nodes, widened by FOCUS_MARGIN decades each side and clipped to the kept nodes' extent."""
    logs = np.log10(np.sort(axis[keep & (axis > 0)]))
    if logs.size == 0:
        return float(axis[axis > 0].min()), float(axis.max())
    count = max(int(np.ceil(FOCUS_SHARE * logs.size)), 1)
    widths = logs[count - 1 :] - logs[: logs.size - count + 1]
    start = int(np.argmin(widths))
    lo = max(logs[start] - FOCUS_MARGIN, logs[0])
    hi = min(logs[start + count - 1] + FOCUS_MARGIN, logs[-1])
    return float(10**lo), float(10**hi)


def default_node_window(x: FloatArray, y: FloatArray, values: FloatArray) -> tuple[BoolArray, BoolArray]:
    """Which rows (x nodes) and columns (y nodes) a map of ``values`` shows by default.

    Rows and columns that hold only floors, placeholders or non-finite values are dropped; of the
    rest, each axis keeps its :func:`focus`. The masks select a contiguous block.
    """
    physical = special(values).physical & (x[:, None] > 0) & (y[None, :] > 0)
    rows, cols = physical.any(axis=1), physical.any(axis=0)
    if not rows.any():
        return x > 0, y > 0
    out = []
    for axis, keep in ((x, rows), (y, cols)):
        lo, hi = focus(axis, keep)
        inside = (axis >= lo * (1 - 1e-12)) & (axis <= hi * (1 + 1e-12))
        index = np.flatnonzero(keep & inside)
        block = np.zeros(axis.shape, bool)
        block[index.min() : index.max() + 1] = True
        out.append(block)
    return out[0], out[1]


# --- two-phase region -----------------------------------------------------------------------------
def two_phase(rho: FloatArray, T: FloatArray, P: FloatArray) -> BoolArray:
    """Nodes on flat or falling isotherms, (dP/drho)_T <= 0: the two-phase region (vapour dome) of a
    (rho, T) table, or where its isotherms are unstable. Floors and non-physical values are left out.

    A node counts when an isotherm segment on either side of it is flat (equal within 1e-6) or falls.
    """
    good = special(P).physical
    with np.errstate(invalid="ignore"):
        step = np.diff(P, axis=0)
        flat = np.abs(step) <= 1e-6 * np.maximum(np.abs(P[1:]), np.abs(P[:-1]))
        segment = (flat | (step < 0)) & good[1:] & good[:-1]
    segment &= (rho[1:] > 0)[:, None] & (rho[:-1] > 0)[:, None]
    # a plateau on one isotherm alone is a stand-in column (ANEOS's 50 K one above 1.1e4 kg/m^3),
    # not a phase boundary: a two-phase region holds flat segments on neighbouring isotherms too
    neighbour = np.zeros(segment.shape, bool)
    neighbour[:, 1:] |= segment[:, :-1]
    neighbour[:, :-1] |= segment[:, 1:]
    segment &= neighbour
    node = np.zeros(P.shape, bool)
    node[1:] |= segment
    node[:-1] |= segment
    return node & (T[None, :] > 0)


# --- SWIFT's special rules -------------------------------------------------------------------------
def flag_masks(flags: NDArray[np.int64]) -> list[tuple[str, BoolArray]]:
    """``(label, mask)`` for each group of FLAG_GROUPS that some point has."""
    out = []
    for label, bits in FLAG_GROUPS:
        mask = (np.asarray(flags) & int(bits)) != 0
        if mask.any():
            out.append((label, mask))
    return out


def table_trust(eos: Any, table: SesameTable) -> NodeTrust:
    """The trust classification of a (rho, T) table's nodes: the evaluator's (kept with the table's
    cache) when it has one, else computed."""
    trust = getattr(eos, "trust", None)
    if isinstance(trust, NodeTrust) and trust.bits.shape == np.shape(table.P):
        return trust
    return classify(table.rho, table.T, table.P, table.u)


def trust_masks(
    trust: NodeTrust, kinds: Kind = ~(Kind.FLOOR | Kind.PHASE_EDGE)
) -> list[tuple[str, BoolArray]]:
    """``(label, mask)`` of each kind of untrusted node that the table has (labels as FLAG_GROUPS
    names the flag the kind raises); floors (maps grey them already) and phase edges (the dome's
    outline draws them) are left out by default."""
    labels = {int(bits): label for label, bits in FLAG_GROUPS}
    out = []
    for kind, flag in FLAG_OF.items():
        mask = trust.mask(kind)
        if kind & kinds and mask.any():
            out.append((labels.get(int(flag), DESCRIPTIONS[kind][0]), mask))
    return out


def node_flags(eos: EoS, table: SesameTable) -> NDArray[np.int64]:
    """The flags SWIFT's (rho, u) look-ups raise at each node (rho_i, u_ij) of a (rho, T) table, or
    in the cell just below it (at the geometric middle of u_i,j-1 and u_ij): where a particle in
    that state gets the lowest-T fall-back, a floor, or an extrapolation."""
    rho = np.broadcast_to(np.asarray(table.rho, float)[:, None], table.u.shape)
    u = np.asarray(table.u, float)
    below = u.copy()  # the geometric middle of the cell under each node (toward the next lower T)
    with np.errstate(invalid="ignore"):
        below[:, 1:] = np.sqrt(np.abs(u[:, 1:] * u[:, :-1]))
    with np.errstate(all="ignore"):
        return np.asarray(eos.flags(rho, u), dtype=np.int64) | np.asarray(
            eos.flags(rho, below), dtype=np.int64
        )


# --- cold curve --------------------------------------------------------------------------------------
def cold_curve(eos: EoS, table: Any, rho: FloatArray) -> tuple[FloatArray, FloatArray, str] | None:
    """``(rho, u, label)`` of the cold curve: Tillotson's u_cold(rho) (SWIFT's tabulated one), or a
    (rho, T) table's coldest isotherm that holds physical u; None for other models."""
    params = getattr(eos, "params", None)
    if params is not None and hasattr(params, "P_min"):
        from eostool.eos.tillotson import tillotson_cold_internal_energy

        with np.errstate(all="ignore"):
            u = np.asarray(tillotson_cold_internal_energy(rho, params), dtype=np.float64)
        return rho, u, "cold curve $u_{cold}(\\rho)$"
    if isinstance(table, SesameTable):
        # each density's coldest node whose u is physical and trusted (not a u floor, held or copied,
        # nor below a colder node's u): an isotherm would pass through the held nodes of ANEOS tables
        u_table, T = np.asarray(table.u, float), np.asarray(table.T, float)
        rho_table = np.asarray(table.rho, float)
        untrusted = table_trust(eos, table).mask(Kind.HELD | Kind.BELOW_COLD)  # (a P floor leaves u be)
        good = special(u_table).physical & (T[None, :] > 0) & ~untrusted
        keep = good.any(axis=1) & (rho_table > 0)
        if not keep.any():
            return None
        j = np.argmax(good, axis=1)[keep]
        T_used = T[j]
        u_cold = u_table[keep, j]
        lo, hi = float(T_used.min()), float(T_used.max())
        span = f"T = {lo:.4g} K" if lo == hi else f"T {lo:.4g}-{hi:.4g} K"
        return rho_table[keep], u_cold, f"coldest trusted node, {span}"
    return None


# --- isotherm temperatures -------------------------------------------------------------------------
def round_values(lo: float, hi: float, most: int = 7) -> list[float]:
    """Round values spanning [lo, hi]: 1 and 3 times powers of ten up to 3e4 (so that 300 to 3000 K
    are there), then powers of ten, at most ``most`` in all, thinned evenly above 1e4."""
    if not (lo > 0 and hi >= lo):
        return []
    start, stop = int(np.floor(np.log10(lo))), int(np.ceil(np.log10(hi)))
    candidates = sorted({m * 10.0**k for k in range(start, stop + 1) for m in (1, 3)})
    inside = [v for v in candidates if lo * (1 - 1e-9) <= v <= hi * (1 + 1e-9)]
    low = [v for v in inside if v <= 1e4 or float(np.log10(v)).is_integer()]
    cold = [v for v in low if v <= 1e4]
    hot = [v for v in low if v > 1e4]
    room = max(most - len(cold), 1)
    if len(cold) > most - 1:
        cold = cold[-(most - 1) :]
        room = 1
    if len(hot) > room:
        hot = [hot[int(i)] for i in np.unique(np.linspace(0, len(hot) - 1, room).round())]
    return cold + hot or [lo]


def snap_to_nodes(values: list[float], nodes: FloatArray, rtol: float = 1e-2) -> list[float]:
    """Each value replaced by a node within ``rtol`` of it (so the curve is the table's own column)."""
    out = []
    for v in values:
        close = np.flatnonzero(np.abs(nodes - v) <= rtol * v)
        out.append(float(nodes[close[np.argmin(np.abs(nodes[close] - v))]]) if close.size else v)
    return out


# --- findings ------------------------------------------------------------------------------------------
def is_file_wide(indices: NDArray[np.int64], shape: tuple[int, int]) -> bool:
    """Whether a finding concerns the file rather than points: no indices, at least half of all
    nodes, or whole grid lines (every node of each row, or of each column, that it touches)."""
    if indices.size == 0:
        return True
    n_rho, n_y = shape
    nodes = unique_nodes(indices, shape)
    if len(nodes) >= 0.5 * n_rho * n_y:
        return True
    for axis, length in ((0, n_y), (1, n_rho)):
        counts = np.bincount(nodes[:, axis])
        if np.all(counts[counts > 0] >= length):
            return True
    return False


def unique_nodes(indices: NDArray[np.int64], shape: tuple[int, int]) -> NDArray[np.int64]:
    """The distinct rows (i, j) of ``indices`` [n, 2] on a grid of ``shape``, sorted by i then j (as
    ``np.unique(indices, axis=0)``, by one sort of flat indices instead of rows)."""
    flat = np.unique(np.ravel_multi_index((indices[:, 0], indices[:, 1]), shape))
    return np.stack(np.unravel_index(flat, shape), axis=1).astype(np.int64)
