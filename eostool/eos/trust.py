"""Which nodes of a SESAME-style (rho, T) table to trust, judged locally: one classification that
query flags, figures and ``validate`` share.

Each node (rho_i, T_j) of the table as read (not SWIFT's prepared copy) gets a bit field of
:class:`Kind`:

- ``FLOOR``: a floor or placeholder, not a state: P or u at the table's repeated smallest positive
  value (ANEOS's P = 1e-21 Pa and u = 1e-4 J/kg; see :func:`floor_value`), P = 0 where P does not
  change sign across the node (SWIFT's rho = 0 placeholder row, SS08's T = 0 column, a lone 0 inside
  CMS19_H; a SESAME cold curve's P = 0 between tension and compression is a value), or u <= 0 along
  at least FLOOR_MIN_COUNT nodes of a grid line, or a non-finite P or u (a stand-in: CMS19_H's u = inf
  at 7.1e6 kg/m^3, 631 K).
- ``HELD``: held or copied values: P and u both equal (to 1e-12) to an adjacent node along T (u must
  rise with T at fixed rho, c_v > 0), or to an adjacent node along rho in a run of equal P that reaches
  the table's highest density (ANEOS_forsterite above ~3500 kg/m^3 from 120 K). A run of equal P that
  ends below it is a coexistence plateau, where the condensed branch takes over: inside a dome P is
  flat along rho at fixed T, and at low T so is u (the vapour mass fraction ~ rho_vapour / rho is ~0:
  ANEOS_iron at 1900 K), and SS08_water's sublimation plateau ends where its ice branch begins.
- ``P_FALLS``: non-monotonic P in T: P falls with T at fixed rho by more than P_FALL_RTOL of
  max(P, rho abs(dP/drho)_T), between two non-floor nodes outside a plateau (the single-phase part of the
  table), neither in tension. Both nodes of the falling step are marked.
- ``TENSION``: P < 0 (SWIFT replaces the value by P_tiny, so a look-up there does not return it).
- ``PHASE_EDGE``: both nodes of a grid step between a coexistence plateau (see ``HELD``) and a
  single-phase node, along rho or T: a look-up in such a cell interpolates across the edge of the
  dome and mixes two phases. P is still bracketed by its corners, but c and the derivatives are not
  those of either phase: ANEOS_iron's 1-bar liquid at 2000 K (rho 6865 kg/m^3) lies in the cell
  above the dome's edge, where ln c interpolates between 3e-6 and 4e3 m/s and gives 1.5 m/s (liquid
  iron: about 3.8 km/s). It is a limit of the table's resolution, not a defect of its values.
- ``BELOW_COLD``: below the cold curve. The tables carry no separate cold curve; at each density the
  coldest state bounds u from below (u rises with T), so a node whose u lies below that of a colder
  node of its density is below the cold curve through that node. Marked are such nodes and the
  colder nodes above them: the nodes SWIFT's monotonic u fix (``prepare_table_SESAME``) rewrites or
  copies from. Floors and placeholders, and falls below U_FALL_RTOL, are left out.

:func:`classify` returns a :class:`NodeTrust` with the bit field and :meth:`NodeTrust.regions`: each
4-connected region of one kind with its rho and T extent and node count. Units are SI (rho kg/m^3,
T K, P Pa, u J/kg). numpy only; ANEOS's 836 x 812 nodes take about 0.1 s (``Sesame.trust`` keeps the
bits in the table cache).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from eostool.eos.base import Flag
from eostool.model import FloatArray

BoolArray = NDArray[np.bool_]

#: A table's smallest positive value is a floor or placeholder when at least this share of the
#: nodes hold it (ANEOS's 1e-21 Pa, Tillotson's P_min = 0.01 Pa, a c or u stand-in value).
FLOOR_SHARE = 0.001
FLOOR_MIN_COUNT = 5  #: fewer repeats than this are a coincidence, not a floor
#: Relative tolerance within which a value counts as the floor (the files round to 9 digits).
FLOOR_RTOL = 1e-6
#: A repeated minimum along a single grid line is a placeholder only this far below the rest.
FLOOR_GAP = 1e4
#: Two values are "equal" (held or copied) within this relative tolerance: the files print 9 digits,
#: so a copied value is the same number, and a physical step of the grids changes P or u by far more.
EQUAL_RTOL = 1e-12
#: P falling with T at fixed rho by less than this share of max(P, rho abs(dP/drho)_T) is rounding or
#: mild physics (negative thermal expansion: water near 4 C falls by ~1e-4 of its bulk modulus per
#: grid step); more is a defect in a single-phase region.
P_FALL_RTOL = 0.01
#: u falling with T by less than this share is left alone: SESAME tables carry falls of 1e-9 to 1e-6
#: (a rewrite by SWIFT's monotonic fix that changes nothing); CMS19's and ANEOS's are 0.1-99 %.
U_FALL_RTOL = 1e-4


class Kind(enum.IntFlag):
    """Why a node is not to be trusted (bits of :attr:`NodeTrust.bits`)."""

    NONE = 0
    FLOOR = 1
    HELD = 2
    P_FALLS = 4
    TENSION = 8
    BELOW_COLD = 16
    PHASE_EDGE = 32


#: Each kind's name and what it means, as reports and legends give them.
DESCRIPTIONS: dict[Kind, tuple[str, str]] = {
    Kind.FLOOR: (
        "floor",
        "floor or placeholder values (P or u at the table's repeated minimum, P = 0, u <= 0)",
    ),
    Kind.HELD: ("held", "held or copied nodes (P and u equal to a neighbour where they must change)"),
    Kind.P_FALLS: ("P falls with T", "P falls with T at fixed rho in a single-phase region"),
    Kind.TENSION: ("tension", "P < 0 (SWIFT uses P_tiny there)"),
    Kind.BELOW_COLD: ("below cold curve", "u below that of a colder node at the same rho"),
    Kind.PHASE_EDGE: (
        "phase edge",
        "a step between a coexistence plateau and a single phase (a cell across the dome's edge)",
    ),
}


#: The query flag each kind raises (a point interpolating from such a node carries it).
FLAG_OF: dict[Kind, Flag] = {
    Kind.FLOOR: Flag.FLOOR,
    Kind.HELD: Flag.HELD,
    Kind.P_FALLS: Flag.P_FALLS_WITH_T,
    Kind.TENSION: Flag.TENSION,
    Kind.BELOW_COLD: Flag.BELOW_COLD_CURVE,
    Kind.PHASE_EDGE: Flag.PHASE_EDGE,
}
#: The version of the kept bits (bumped when the classification changes, so kept copies are not used).
TRUST_LAYOUT = 3


def flag_table(bits: NDArray[np.uint8]) -> NDArray[np.int64]:
    """The :class:`Flag` bits of each node's :class:`Kind` bits (same shape)."""
    lookup = np.zeros(1 << len(FLAG_OF), np.int64)
    for value in range(lookup.size):
        for kind, flag in FLAG_OF.items():
            if value & kind:
                lookup[value] |= int(flag)
    return lookup[bits]


# --- floors ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Special:
    """Where ``values`` are not physical: ``floor`` (the repeated smallest positive value, whose
    value is ``floor_value``, or None), ``nonpositive`` (<= 0) and ``nonfinite`` masks."""

    floor: BoolArray
    floor_value: float | None
    nonpositive: BoolArray
    nonfinite: BoolArray

    @property
    def physical(self) -> BoolArray:
        """Finite, positive values that are not the floor."""
        return ~(self.floor | self.nonpositive | self.nonfinite)


def floor_value(values: FloatArray, floor: float | None = None) -> float | None:
    """The floor or placeholder of ``values``: ``floor`` if given (a model's P_min), else the smallest
    positive value when at least FLOOR_SHARE of the entries (and FLOOR_MIN_COUNT) hold it, spread over
    two rows and two columns or at least FLOOR_GAP times below the next value (a plateau along one
    isotherm is physics: the two-phase region); else None."""
    if floor is not None:
        return float(floor)
    values = np.asarray(values, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        positive = np.isfinite(values) & (values > 0)
    if np.count_nonzero(positive) < 2:
        return None
    low = float(values[positive].min())
    at = positive & (values <= low * (1 + FLOOR_RTOL))
    count = int(np.count_nonzero(at))
    if count < max(FLOOR_MIN_COUNT, FLOOR_SHARE * values.size):
        return None
    if at.ndim == 2 and (at.any(axis=1).sum() >= 2 and at.any(axis=0).sum() >= 2):
        return low
    above = values[positive & ~at]
    return low if above.size == 0 or above.min() >= FLOOR_GAP * low else None


def special(values: FloatArray, floor: float | None = None, *, detect: bool = True) -> Special:
    """The non-physical entries of ``values`` (see :class:`Special`); the floor is ``floor``, else
    (with ``detect``) the repeated smallest value (:func:`floor_value`)."""
    values = np.asarray(values, dtype=np.float64)
    nonfinite = ~np.isfinite(values)
    with np.errstate(invalid="ignore"):
        nonpositive = ~nonfinite & (values <= 0)
        low = floor_value(values, floor) if detect or floor is not None else None
        at_floor = np.zeros(values.shape, bool) if low is None else ~nonfinite & (values > 0)
        if low is not None:
            at_floor &= values <= low * (1 + FLOOR_RTOL)
    return Special(at_floor, low, nonpositive, nonfinite)


# --- regions -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Region:
    """A 4-connected set of nodes of one kind: its rho (kg/m^3) and T (K) extent, the index ranges
    (inclusive), the number of nodes and their (i_rho, i_T) indices ``nodes`` (count, 2)."""

    kind: Kind
    rho_min: float
    rho_max: float
    T_min: float
    T_max: float
    i_rho: tuple[int, int]
    i_T: tuple[int, int]
    count: int
    nodes: NDArray[np.intp] = field(default_factory=lambda: np.zeros((0, 2), np.intp), repr=False)

    @property
    def name(self) -> str:
        return DESCRIPTIONS[self.kind][0]

    def describe(self) -> str:
        """One line: kind, count and extent."""
        return (
            f"{self.name}: {self.count} node(s), rho {self.rho_min:.4g}-{self.rho_max:.4g} kg/m^3, "
            f"T {self.T_min:.4g}-{self.T_max:.4g} K"
        )


def components(mask: BoolArray) -> tuple[NDArray[np.int32], int]:
    """Labels 1..n of the 4-connected components of a 2-D ``mask`` (0 outside), and n: runs along
    axis 0 in each column, joined across neighbouring columns by union-find."""
    mask = np.asarray(mask, bool)
    n_rows, n_cols = mask.shape
    padded = np.zeros((n_rows + 2, n_cols), np.int8)
    padded[1:-1] = mask
    edges = np.diff(padded, axis=0)
    start_j, start_i = np.nonzero(edges.T == 1)  # (column, row) of each run's start, by column
    stop_i = np.nonzero(edges.T == -1)[1]  # matching ends (exclusive), same order
    parent = list(range(start_i.size))

    def root(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    bounds = np.searchsorted(start_j, np.arange(n_cols + 1))
    for j in range(n_cols - 1):
        a, a_end, b, b_end = bounds[j], bounds[j + 1], bounds[j + 1], bounds[j + 2]
        while a < a_end and b < b_end:  # overlapping runs of neighbouring columns
            if start_i[a] < stop_i[b] and start_i[b] < stop_i[a]:
                ra, rb = root(a), root(b)
                if ra != rb:
                    parent[max(ra, rb)] = min(ra, rb)
            if stop_i[a] <= stop_i[b]:
                a += 1
            else:
                b += 1
    roots = np.array([root(k) for k in range(start_i.size)], dtype=np.int64)
    unique, run_label = np.unique(roots, return_inverse=True)
    labels = np.zeros(mask.shape, np.int32)
    lengths = stop_i - start_i
    offsets = np.arange(lengths.sum()) - np.repeat(lengths.cumsum() - lengths, lengths)
    rows = np.repeat(start_i, lengths) + offsets  # start + 0..length-1 of each run
    labels[rows, np.repeat(start_j, lengths)] = np.repeat(run_label + 1, lengths)
    return labels, int(unique.size)


@dataclass(frozen=True)
class NodeTrust:
    """The trust classification of a table's nodes: ``bits`` (n_rho, n_T) of :class:`Kind` on the
    grids ``rho`` (kg/m^3) and ``T`` (K)."""

    rho: FloatArray
    T: FloatArray
    bits: NDArray[np.uint8]

    def mask(self, kind: Kind) -> BoolArray:
        """Where nodes carry ``kind``."""
        return (self.bits & np.uint8(kind)) != 0

    def regions(self, kinds: Kind | None = None) -> list[Region]:
        """Each 4-connected region of one kind (``kinds``: which, default all), largest first within
        a kind, kinds in the order of :class:`Kind`."""
        out = []
        for kind in DESCRIPTIONS:
            if kinds is not None and not (kind & kinds):
                continue
            labels, count = components(self.mask(kind))
            if count == 0:
                continue
            flat = labels.ravel()
            order = np.argsort(flat, kind="stable")
            sizes = np.bincount(flat, minlength=count + 1)
            ends = np.cumsum(sizes)
            for label in range(1, count + 1):
                index = order[ends[label - 1] : ends[label]]
                i, j = np.unravel_index(index, labels.shape)
                out.append(self._region(kind, i, j))
        rank = {kind: n for n, kind in enumerate(DESCRIPTIONS)}
        return sorted(out, key=lambda r: (rank[r.kind], -r.count, r.i_rho, r.i_T))

    def _region(self, kind: Kind, i: NDArray[np.intp], j: NDArray[np.intp]) -> Region:
        i_lo, i_hi, j_lo, j_hi = int(i.min()), int(i.max()), int(j.min()), int(j.max())
        return Region(
            kind,
            float(self.rho[i_lo]),
            float(self.rho[i_hi]),
            float(self.T[j_lo]),
            float(self.T[j_hi]),
            (i_lo, i_hi),
            (j_lo, j_hi),
            int(i.size),
            np.column_stack([i, j]).astype(np.intp),
        )


# --- the classification ----------------------------------------------------------------------------
def _equal(a: FloatArray, b: FloatArray) -> BoolArray:
    return np.abs(a - b) <= EQUAL_RTOL * np.maximum(np.abs(a), np.abs(b))


def _sign_change(values: FloatArray) -> BoolArray:
    """Nodes between a negative and a positive neighbour along rho or along T."""
    out = np.zeros(values.shape, bool)
    with np.errstate(invalid="ignore"):
        sign = np.sign(values)
    out[1:-1] |= sign[:-2] * sign[2:] < 0
    out[:, 1:-1] |= sign[:, :-2] * sign[:, 2:] < 0
    return out


def _long_runs(mask: BoolArray, length: int) -> BoolArray:
    """Nodes of ``mask`` in a run of at least ``length`` along rho or along T."""
    out = np.zeros(mask.shape, bool)
    for axis in (0, 1):
        if mask.shape[axis] < length:
            continue
        windows = np.lib.stride_tricks.sliding_window_view(mask, length, axis=axis).all(axis=-1)
        for k in range(length):  # each full window marks its nodes
            index = [slice(None), slice(None)]
            index[axis] = slice(k, k + windows.shape[axis])
            out[tuple(index)] |= windows
    return out


def _both_sides(step: BoolArray, axis: int) -> BoolArray:
    """Nodes at either end of the marked steps along ``axis``."""
    node = np.zeros((step.shape[0] + (axis == 0), step.shape[1] + (axis == 1)), bool)
    if axis == 0:
        node[1:] |= step
        node[:-1] |= step
    else:
        node[:, 1:] |= step
        node[:, :-1] |= step
    return node


def plateau_steps(flat: BoolArray) -> BoolArray:
    """Of the steps along rho where P is ``flat`` (n_rho - 1, n_T), those on a coexistence plateau:
    their run of flat steps ends below the table's last density (where the condensed branch takes
    over). A run that reaches the last density is copied values, not a plateau."""
    reaches_top = np.logical_and.accumulate(flat[::-1], axis=0)[::-1]  # flat from here to the top
    return flat & ~reaches_top


def classify(rho: FloatArray, T: FloatArray, P: FloatArray, u: FloatArray) -> NodeTrust:
    """The :class:`NodeTrust` of a table with grids ``rho`` (kg/m^3, n_rho) and ``T`` (K, n_T) and
    values ``P`` (Pa) and ``u`` (J/kg) of shape (n_rho, n_T), as read (see the module notes)."""
    rho, T = np.asarray(rho, np.float64), np.asarray(T, np.float64)
    P, u = np.asarray(P, np.float64), np.asarray(u, np.float64)
    bits = np.zeros(P.shape, np.uint8)
    sp, su = special(P), special(u)
    with np.errstate(invalid="ignore"):
        zeros = ((P == 0) & ~_sign_change(P)) | _long_runs(u <= 0, FLOOR_MIN_COUNT)
    finite = ~(sp.nonfinite | su.nonfinite)
    floor = sp.floor | su.floor | zeros | ~finite
    bits[floor] |= np.uint8(Kind.FLOOR)
    good = ~floor & finite
    with np.errstate(invalid="ignore"):
        tension = ~sp.nonfinite & (P < 0)
    bits[tension] |= np.uint8(Kind.TENSION)

    # held along T: P and u both unchanged from one isotherm to the next
    same_T = _equal(P[:, 1:], P[:, :-1]) & _equal(u[:, 1:], u[:, :-1]) & good[:, 1:] & good[:, :-1]
    # held along rho: equal (P, u) that are not a dome plateau
    flat_rho = _equal(P[1:], P[:-1]) & good[1:] & good[:-1]
    same_rho = flat_rho & _equal(u[1:], u[:-1])
    plateau = plateau_steps(flat_rho)
    held = _both_sides(same_T, 1) | _both_sides(same_rho & ~plateau, 0)
    bits[held] |= np.uint8(Kind.HELD)

    # P falling with T outside plateaus (both nodes positive, not floors)
    in_plateau = _both_sides(plateau, 0)
    usable = good & ~tension & ~in_plateau
    with np.errstate(invalid="ignore"):
        drop = P[:, :-1] - P[:, 1:]
        # the bulk-modulus scale rho |dP/drho|_T at each node, from its steps along rho
        modulus = np.abs(np.diff(P, axis=0)) / np.diff(np.log(np.where(rho > 0, rho, np.nan)))[:, None]
        K = np.zeros(P.shape)
        K[1:] = np.nan_to_num(modulus)
        K[:-1] = np.maximum(K[:-1], np.nan_to_num(modulus))
        scale = np.maximum(P[:, :-1], np.maximum(K[:, 1:], K[:, :-1]))
        falls = drop > P_FALL_RTOL * scale
    falls &= usable[:, 1:] & usable[:, :-1]
    bits[_both_sides(falls, 1)] |= np.uint8(Kind.P_FALLS)

    # below the cold curve: u below the largest u of the colder nodes of its density
    u_good = np.where(good, u, -np.inf)
    colder_max = np.maximum.accumulate(u_good, axis=1)
    below = np.zeros(P.shape, bool)
    below[:, 1:] = good[:, 1:] & (u[:, 1:] < colder_max[:, :-1] - U_FALL_RTOL * np.abs(colder_max[:, :-1]))
    # and the colder nodes above them: u above the smallest u of the hotter nodes
    u_hot = np.where(good, u, np.inf)
    hotter_min = np.minimum.accumulate(u_hot[:, ::-1], axis=1)[:, ::-1]
    above = np.zeros(P.shape, bool)
    above[:, :-1] = good[:, :-1] & (u[:, :-1] > hotter_min[:, 1:] + U_FALL_RTOL * np.abs(u[:, :-1]))
    bits[below | above] |= np.uint8(Kind.BELOW_COLD)
    bits[_phase_edges(in_plateau, good & ~tension)] |= np.uint8(Kind.PHASE_EDGE)
    return NodeTrust(rho, T, bits)


def _phase_edges(in_plateau: BoolArray, usable: BoolArray) -> BoolArray:
    """Both nodes of each step, along rho or T, from a plateau node to a usable node off it."""
    on, off = in_plateau & usable, ~in_plateau & usable
    along_rho = (on[1:] & off[:-1]) | (off[1:] & on[:-1])
    along_T = (on[:, 1:] & off[:, :-1]) | (off[:, 1:] & on[:, :-1])
    return _both_sides(along_rho, 0) | _both_sides(along_T, 1)
