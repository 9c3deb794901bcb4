"""SESAME-style (rho, T) tables evaluated as SWIFT does, on numpy arrays.

The algorithm is that of SWIFT v2026.04, ``src/equation_of_state/planetary/sesame.h`` (called
``eos_sesame.h`` in some trees), with the bracket search ``find_value_in_monot_incr_array`` and
``vertical_find_value_in_monot_incr_array`` of ``src/utilities.h`` (see :mod:`eostool.eos.bracket`):

Preparing the table (``load_table_SESAME``, ``prepare_table_SESAME``):

- every grid entry is kept; a zero first density or temperature becomes 1e-5 times the second one;
- u is made non-decreasing in T at each density by walking down from the highest T and copying a
  lower value downward (u[i_T - 1] = u[i_T] wherever u[i_T] < u[i_T - 1]);
- the "tiny" values are 1e-3 times the smallest positive u, P, c and s of the table, searched over
  every T but the first (SWIFT's loop stops at i_T = 1; it starts from FLT_MAX, so a table with no
  positive value gets 1e-3 FLT_MAX); non-positive u and s become u_tiny and s_tiny and non-positive P
  becomes P_tiny (c keeps its values: the sound speed look-up handles them);
- rho, T, u and s are held as natural logs; P and c linear.

Look-ups from (rho, u) (``SESAME_pressure_from_internal_energy``, ``..._soundspeed_...``,
``..._temperature_...``):

- u <= 0 gives 0. The density cell comes from the bracket search in ln rho (clamped before the rows
  are used), then the u cells from searches of ln u in the rows of that density and the next one.
  The search returns -1 below the array and n at or above its last value; these are clamped to the
  edge cells 0 and n - 2, where the interpolation weights leave [0, 1]: linear extrapolation in logs.
  Equal neighbours give weight 1.
- P: ln P is bilinear in (ln rho, ln u) with weights (1 - a)((1 - b1) p1 + b1 p2) + a((1 - b2) p3 +
  b2 p4). Away from the first density cell, when u is below either row's range (b1 < 0 or b2 < 0)
  or P falls with T in either bracket, both u weights are set to 0: the lowest-T values of the
  bracket are used (Flag.LOWEST_T_FALLBACK). (SWIFT's rule for non-positive P corners can only
  act where P_tiny is 0, since the prepared table has none left.)
- c: as P on ln c, except that non-positive table values count first: more than two give c_tiny,
  one or two give c_tiny when extrapolating and are otherwise replaced by c_tiny; the fall-back then
  compares the ln c values.
- T: ln T is interpolated along each row with the u weights (no fall-back) and the line through the
  two row points is intersected with ln rho, as SWIFT writes it.

Other look-ups: u(rho, s) as P with the roles of u and s exchanged (``SESAME_internal_energy_from_
entropy``); rho(P, T) from the T cell, the vertical bracket search of linear P down the two T columns,
and the intersection of the line through the two points with ln T (``SESAME_density_from_pressure_
and_temperature``).

eostool's additions, which SWIFT does not have (its ``SESAME_entropy_from_internal_energy``
returns 0): s(rho, u) interpolates ln s with exactly the cell and weights that P(rho, u) uses
(fall-back included); P, u and s from (rho, T) interpolate ln P, ln u, ln s of the prepared table
bilinearly in (ln rho, ln T), with the same bracket search, clamping and edge extrapolation and no
fall-back; T <= 0 gives 0 there, as u <= 0 does for the (rho, u) look-ups.

Precision: ``Sesame(table)`` computes in float64; ``Sesame(table, precision="float32")`` as SWIFT does:
table values rounded to float32 as ``fscanf("%f")`` reads them (beyond its range: inf), the preparation,
the inputs and every log, search, weight, comparison, interpolation and exp in float32 (see
:mod:`eostool.eos.bracket`), results returned as float64 arrays of the float32 values. The modes differ
where float32 decides differently (values equal only in float32 flip the fall-back test or the
duplicate rule, cells a few float32 ulps wide give coarse weights, extrapolation magnifies float32
rounding, results below 1.4e-45 underflow to 0); elsewhere they agree to about 1e-5 relative.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from eostool.eos.base import EoS, Flag, FloatArray, as_float_arrays, vectorised
from eostool.eos.bracket import (
    ArrayStore,
    RowSearch,
    clamp_cell,
    complex_dtype,
    exp,
    log,
    precision_dtype,
    swift_find,
    weight,
)
from eostool.eos.compiled import kernels
from eostool.eos.sesame_prepare import (  # noqa: F401 (re-exported: the preparation's home was here)
    FIRST_ZERO_FRACTION,
    FLT_MAX,
    PREPARED_LAYOUT,
    TINY_FRACTION,
    PreparedTable,
    prepare_table,
)
from eostool.eos.trust import TRUST_LAYOUT, NodeTrust, classify, flag_table
from eostool.errors import InputError, UnsupportedError
from eostool.model import SesameTable

IntArray = NDArray[np.intp]
ComplexArray = NDArray[np.complexfloating[Any, Any]]

#: About how many buckets the bracket search of the rho and T grids uses.
GRID_BUCKETS = 1 << 15
#: Buckets per node of the ln u and ln s row searches (see :class:`RowSearch`).
U_BUCKETS_PER_NODE = 1.0
#: The layout of the per-cell arrays a store keeps (see :meth:`Sesame._kept`).
CELLS_LAYOUT = 1
#: Points evaluated at a time: small enough for the temporaries to stay in cache.
BLOCK = 1 << 15


def _pairs_along_T(table: FloatArray) -> ComplexArray:
    """Values at (i_rho, i_T) and (i_rho, i_T + 1) of each cell, flattened by i_rho * (num_T - 1),
    as complex numbers of the table's precision."""
    pairs = np.empty((table.shape[0], table.shape[1] - 1), dtype=complex_dtype(table.dtype))
    pairs.real = table[:, :-1]
    pairs.imag = table[:, 1:]
    return pairs.ravel()


@dataclass(frozen=True, eq=False)
class _Cells:
    """Where (rho, u) points fall: the density cell and the u cell in each of its two rows."""

    zero: NDArray[np.bool_]  # where SWIFT returns 0 (u <= 0, or s <= 0, T <= 0)
    log_rho: FloatArray
    log_u: FloatArray
    i_rho: IntArray
    w_rho: FloatArray
    cell_1: IntArray  # flat cell index i_rho * (num_T - 1) + i_u in the lower row
    cell_2: IntArray  # the same in the upper row (i_rho + 1)
    i_u_1: IntArray
    i_u_2: IntArray
    w_u_1: FloatArray
    w_u_2: FloatArray


def _between(w: FloatArray, pair: ComplexArray) -> FloatArray:
    """(1 - w) v1 + w v2 of pairs of nodes, in float64 (for the polish's slope, not a look-up)."""
    w = w.astype(np.float64)
    return (1.0 - w) * pair.real.astype(np.float64) + w * pair.imag.astype(np.float64)


def _rise(pair: ComplexArray) -> FloatArray:
    """v2 - v1 of pairs of nodes, in float64."""
    return pair.imag.astype(np.float64) - pair.real.astype(np.float64)


def _isentrope_slope(a: Any, b: Any, c: Any, d: Any, g_1: Any, g_2: Any, w: Any, width: Any) -> Any:
    """d ln P / d ln rho at fixed s inside a density cell ``width`` wide in ln rho, at density weight
    w: ln u = (1 - w) a + w b (a, b: u(rho, s) in the cell's two rows), ln P = (1 - w) c + w d with
    c, d each row's ln P at ln u, whose slopes in ln u are g_1, g_2. The compiled
    sesame_inverse._slopes_s computes the same, operation for operation."""
    return ((d - c) + ((1.0 - w) * g_1 + w * g_2) * (b - a)) / width


# ---------------------------------------------------------------------------------------------
# The equation of state
# ---------------------------------------------------------------------------------------------
class Sesame(EoS):
    """A SESAME-style table (SWIFT materials 300-307, 400-402, 900-909) evaluated as SWIFT does.

    ``Sesame(table)`` prepares the table once (see :func:`prepare_table`); ``prepared`` holds what
    SWIFT holds. Inputs and outputs are SI: rho kg/m^3, u J/kg, T K, P Pa, c m/s, s J/K/kg.
    ``precision`` is ``"float64"`` (the default) or ``"float32"``, which computes every step in
    float32 as SWIFT does (see the module notes); outputs are float64 arrays (floats for scalar
    inputs) either way. An unknown precision raises :class:`~eostool.errors.InputError`.
    """

    quantities_rho_T: tuple[str, ...] = ("P", "u", "s")

    def __init__(self, table: SesameTable, *, precision: str = "float64", store: ArrayStore | None = None):
        """``store`` keeps the ln u and ln s searches' buckets between runs (see :class:`RowSearch`)."""
        self.dtype = precision_dtype(precision)
        self.store = store
        self.precision = precision
        self.table = table
        self._phase: Any = None
        self.prepared = prep = self._prepare(table)
        self.num_rho, self.num_T = prep.rho.size, prep.T.size
        # the grids get finer buckets: they are small, and their spacing can vary a lot
        self._rho_cells = RowSearch(prep.log_rho[None, :], GRID_BUCKETS // self.num_rho + 2)
        self._T_cells = RowSearch(prep.log_T[None, :], GRID_BUCKETS // self.num_T + 2)
        P_cells = self._kept("P-cells", self._make_P_cells)
        self._log_P_pairs, self._P_falls = P_cells["log_P"], P_cells["falls"]
        self._P_nonpositive = P_cells.get("nonpositive")  # None unless P_tiny is 0 (SWIFT returns 0)
        self.has_entropy = prep.has_entropy
        self.quantities_rho_u = ("P", "c", "T", "s") if self.has_entropy else ("P", "c", "T")
        self.quantities_rho_T = ("P", "u", "s") if self.has_entropy else ("P", "u")

    def _make_P_cells(self) -> dict[str, np.ndarray]:
        prep = self.prepared
        cells = {"log_P": _pairs_along_T(prep.log_P), "falls": (prep.P[:, :-1] > prep.P[:, 1:]).ravel()}
        nonpositive = prep.P <= 0  # only left where P_tiny is 0; SWIFT then returns P = 0
        if nonpositive.any():
            cells["nonpositive"] = _pairs_along_T(nonpositive)
        return cells

    def _kept(self, name: str, make: Any) -> dict[str, np.ndarray]:
        """The per-cell arrays ``make()`` derives from the prepared table, from the store where it
        kept them (float32 tables only, as :meth:`_prepare`): a one-point query then maps them in
        a few milliseconds rather than making them in 15 (ANEOS_iron)."""
        if self.store is None or self.dtype != np.float32:  # nothing kept: no look in the store
            return make()
        key = f"{name}-{self.precision}-v{CELLS_LAYOUT}"
        cells = self.num_rho * (self.num_T - 1)
        kept = self.store.load(key)
        if kept is not None and all(a.shape == (cells,) for a in kept.values()):
            return kept
        made = make()
        self.store.save(key, made)
        return made

    def _prepare(self, table: SesameTable) -> PreparedTable:
        """:func:`prepare_table`, or the prepared values the store kept from a run before."""
        key = f"prepared-{self.precision}-v{PREPARED_LAYOUT}"
        kept = self.store.load(key) if self.store is not None else None
        if kept is not None:
            try:
                return PreparedTable.from_arrays(kept)
            except (KeyError, TypeError, ValueError):  # another layout: made again
                pass
        prep = prepare_table(table, self.dtype)
        if self.store is not None and self.dtype == np.float32:
            # float64's is not kept: it is made again from the table in under 0.1 s (ANEOS_iron) and
            # would add 37 MB to the 19 MB of SWIFT's float32 copy, which every query uses
            self.store.save(key, prep.to_arrays())
        return prep

    def phase_structure(self) -> Any:
        """The table's liquid-vapour dome, critical point and other transitions, found once from the
        table as read (:func:`eostool.eos.phase.phase_structure`) and kept on this object."""
        if self._phase is None:
            from eostool.eos.phase import phase_structure

            try:
                self._phase = phase_structure(self.table)
            except UnsupportedError as err:  # no dome: said once, then again without the search
                self._phase = err
        if isinstance(self._phase, UnsupportedError):
            raise UnsupportedError(str(self._phase))
        return self._phase

    # --- shared machinery ---------------------------------------------------------------------
    @functools.cached_property
    def _u_cells(self) -> RowSearch:
        """The bracket search of ln u along T, built on the first (rho, u) look-up: building its
        buckets costs about as much as reading a large table, and (rho, T) look-ups never need it.
        One bucket per node: on ANEOS_iron (836 x 812) it builds in about half the time and 3/4 of
        the memory of two, and look-ups are as fast (the results are the same for any number)."""
        return self._row_search("log_u", self.prepared.log_u)

    @functools.cached_property
    def _log_u_pairs(self) -> ComplexArray:
        return _pairs_along_T(self.prepared.log_u)

    @functools.cached_property
    def _log_s_pairs(self) -> ComplexArray:
        return self._kept("s-cells", lambda: {"log_s": _pairs_along_T(self.prepared.log_s)})["log_s"]

    @functools.cached_property
    def _s_cells(self) -> RowSearch:
        return self._row_search("log_s", self.prepared.log_s)

    def _row_search(self, name: str, values: FloatArray) -> RowSearch:
        """The bracket search along T of ``values``, its buckets from the store when it has them."""
        key = f"{name}-{self.precision}-rowsearch{RowSearch.LAYOUT}"
        state = self.store.load(key) if self.store is not None else None
        search = RowSearch(values, U_BUCKETS_PER_NODE, state=state)
        if self.store is not None and not search.restored:
            self.store.save(key, search.state())
        return search

    @functools.cached_property
    def _c_has_nonpositive(self) -> bool:
        """Whether any tabulated c is <= 0 (SWIFT's c_tiny rule can only fire then)."""
        return bool((self.prepared.c <= 0).any())

    @functools.cached_property
    def _c_tables(self) -> tuple[ComplexArray, ComplexArray]:
        """ln c with c_tiny for non-positive values, and the non-positive flags, as T pairs."""

        def make() -> dict[str, np.ndarray]:
            c = self.prepared.c
            nonpositive = c <= 0
            with np.errstate(divide="ignore", invalid="ignore"):
                log_c = log(np.where(nonpositive, c.dtype.type(self.prepared.c_tiny), c))
            return {
                "log_c": _pairs_along_T(log_c),
                "nonpositive": _pairs_along_T(nonpositive.astype(c.dtype)),
            }

        kept = self._kept("c-cells", make)
        return kept["log_c"], kept["nonpositive"]

    @functools.cached_property
    def trust(self) -> NodeTrust:
        """Which nodes of the table as read not to trust (:func:`eostool.eos.trust.classify`), kept
        in the store between runs."""
        table = self.table
        key = f"trust-v{TRUST_LAYOUT}"
        kept = self.store.load(key) if self.store is not None else None
        if kept is not None and np.shape(kept.get("bits")) == (self.num_rho, self.num_T):
            grids = np.asarray(table.rho, float), np.asarray(table.T, float)
            return NodeTrust(*grids, np.asarray(kept["bits"]))
        trust = classify(table.rho, table.T, table.P, table.u)
        if self.store is not None:
            self.store.save(key, {"bits": trust.bits})
        return trust

    @functools.cached_property
    def _trust_flags(self) -> NDArray[np.int64] | None:
        """The :class:`Flag` bits of each node (flat, i_rho * num_T + i_T), or None when all are trusted."""
        bits = self.trust.bits
        return flag_table(bits).ravel() if bits.any() else None

    def _corner_flags(self, corners: list[tuple[IntArray, FloatArray]]) -> NDArray[np.int64]:
        """The trust flags of the nodes (flat indices) that carry non-zero weight."""
        node_flags = self._trust_flags
        out = np.zeros(corners[0][0].shape, np.int64)
        if node_flags is None:
            return out
        for index, w in corners:
            out |= np.where(w != 0, np.take(node_flags, index), 0)
        return out

    def _rho_cell(self, log_rho: FloatArray) -> tuple[IntArray, FloatArray]:
        i_rho, low, high = self._rho_cells.cells(None, log_rho)
        return i_rho.astype(np.intp), weight(log_rho, low, high)

    def _locate(self, rho: FloatArray, u: FloatArray) -> _Cells:
        """SWIFT's cells and weights for (rho, u) points (1-D arrays)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            log_rho = log(rho)
            log_u = log(u)
        i_rho, w_rho = self._rho_cell(log_rho)
        i_u_1, low_1, high_1 = self._u_cells.cells(i_rho, log_u)
        i_u_2, low_2, high_2 = self._u_cells.cells(i_rho + 1, log_u)
        cell_1 = i_rho * (self.num_T - 1)
        cell_2 = cell_1 + (self.num_T - 1)
        cell_1 += i_u_1
        cell_2 += i_u_2
        return _Cells(
            u <= 0,
            log_rho,
            log_u,
            i_rho,
            w_rho,
            cell_1,
            cell_2,
            i_u_1,
            i_u_2,
            weight(log_u, low_1, high_1),
            weight(log_u, low_2, high_2),
        )

    def _fallback(self, cells: _Cells, falls: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """Where SWIFT uses the lowest-T values of the brackets (away from the first rho cell)."""
        fire = (cells.w_u_1 < 0) | (cells.w_u_2 < 0)
        fire |= falls
        fire &= cells.i_rho > 0
        return fire

    @staticmethod
    def _bilinear(
        cells: _Cells,
        w_1: FloatArray,
        w_2: FloatArray,
        pair_1: ComplexArray,
        pair_2: ComplexArray,
    ) -> FloatArray:
        """SWIFT's (1 - a)((1 - b1) v1 + b1 v2) + a((1 - b2) v3 + b2 v4)."""
        lower = (1.0 - w_1) * pair_1.real
        lower += w_1 * pair_1.imag
        upper = (1.0 - w_2) * pair_2.real
        upper += w_2 * pair_2.imag
        result = (1.0 - cells.w_rho) * lower
        result += cells.w_rho * upper
        return result

    def _P_weights(self, cells: _Cells) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
        fire = self._fallback(
            cells, np.take(self._P_falls, cells.cell_1) | np.take(self._P_falls, cells.cell_2)
        )
        w_1 = cells.w_u_1.copy()
        w_2 = cells.w_u_2.copy()
        w_1[fire] = 0.0
        w_2[fire] = 0.0
        return w_1, w_2, fire

    def _pressure(self, cells: _Cells) -> FloatArray:
        w_1, w_2, _ = self._P_weights(cells)
        pair_1 = np.take(self._log_P_pairs, cells.cell_1)
        pair_2 = np.take(self._log_P_pairs, cells.cell_2)
        with np.errstate(invalid="ignore", over="ignore"):
            P = exp(self._bilinear(cells, w_1, w_2, pair_1, pair_2))
        if self._P_nonpositive is not None:  # SWIFT: non-positive corners and P_tiny == 0
            flags_1 = self._P_nonpositive[cells.cell_1]
            flags_2 = self._P_nonpositive[cells.cell_2]
            P[(flags_1 != 0) | (flags_2 != 0)] = 0.0
        P[cells.zero] = 0.0
        return P

    def _sound_speed(self, cells: _Cells) -> FloatArray:
        log_c_pairs, nonpositive_pairs = self._c_tables
        pair_1 = np.take(log_c_pairs, cells.cell_1)
        pair_2 = np.take(log_c_pairs, cells.cell_2)
        to_tiny = None
        if self._c_has_nonpositive:  # else no corner is non-positive and c_tiny never applies
            flags_1 = np.take(nonpositive_pairs, cells.cell_1)
            flags_2 = np.take(nonpositive_pairs, cells.cell_2)
            num_nonpositive = flags_1.real + flags_1.imag + flags_2.real + flags_2.imag
            extrapolating = (cells.w_rho < 0) | (cells.w_u_1 < 0) | (cells.w_u_2 < 0)
            to_tiny = (num_nonpositive > 2) | ((num_nonpositive > 0) & extrapolating)
        falls = (pair_1.real > pair_1.imag) | (pair_2.real > pair_2.imag)
        fire = self._fallback(cells, falls)
        w_1 = cells.w_u_1.copy()
        w_2 = cells.w_u_2.copy()
        w_1[fire] = 0.0
        w_2[fire] = 0.0
        with np.errstate(invalid="ignore", over="ignore"):
            c = exp(self._bilinear(cells, w_1, w_2, pair_1, pair_2))
        if to_tiny is not None:
            c[to_tiny] = self.prepared.c_tiny
        c[cells.zero] = 0.0
        return c

    @functools.cached_property
    def _log_T_pairs(self) -> ComplexArray:
        """(ln T[i], ln T[i + 1]) of each T cell, one complex number each: one gather per point."""
        log_T = self.prepared.log_T
        pairs = np.empty(log_T.size - 1, dtype=complex_dtype(log_T.dtype))
        pairs.real, pairs.imag = log_T[:-1], log_T[1:]
        return pairs

    def _temperature(self, cells: _Cells) -> FloatArray:
        log_rho_grid = self.prepared.log_rho
        return self._temperature_from(
            cells, log_rho_grid[cells.i_rho], log_rho_grid[cells.i_rho + 1], cells.w_u_1, cells.w_u_2
        )

    def _temperature_from(
        self, cells: Any, log_rho_1: FloatArray, log_rho_2: FloatArray, w_u_1: FloatArray, w_u_2: FloatArray
    ) -> FloatArray:
        """SWIFT's T: ln T interpolated along each row's u cell, then the line through the two rows'
        (ln rho, ln T) points met at ln rho. ``cells`` needs zero, log_rho, i_u_1 and i_u_2."""
        pair_1 = np.take(self._log_T_pairs, cells.i_u_1)
        pair_2 = np.take(self._log_T_pairs, cells.i_u_2)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            # ln T[i] + w (ln T[i + 1] - ln T[i]), as SWIFT's log_T_1 += intp_u_1 * (...)
            log_T_1 = pair_1.imag - pair_1.real
            log_T_1 *= w_u_1
            log_T_1 += pair_1.real
            log_T_2 = pair_2.imag - pair_2.real
            log_T_2 *= w_u_2
            log_T_2 += pair_2.real
            slope = log_rho_1 - log_rho_2
            step = log_T_1 - log_T_2
            slope /= step
            intercept = slope * log_T_1
            np.subtract(log_rho_1, intercept, out=intercept)
            result = np.subtract(cells.log_rho, intercept, out=intercept)
            result /= slope
            same = log_T_1 == log_T_2
            np.copyto(result, log_T_1, where=same)
            T = exp(result, out=result)
        T[cells.zero] = 0.0
        return T

    def _temperature_points(self, rho: FloatArray, u: FloatArray) -> FloatArray:
        """T(rho, u) on a block: the cells as :meth:`_locate` finds them, without the density
        weight (T does not use it) and with the density cell's ends from the search itself."""
        with np.errstate(divide="ignore", invalid="ignore"):
            log_rho = log(rho)
            log_u = log(u)
        i_rho, log_rho_1, log_rho_2 = self._rho_cells.cells(None, log_rho)
        i_rho = i_rho.astype(np.intp)
        i_u_1, low_1, high_1 = self._u_cells.cells(i_rho, log_u)
        i_u_2, low_2, high_2 = self._u_cells.cells(i_rho + 1, log_u)
        cells = _Cells(u <= 0, log_rho, log_u, i_rho, None, None, None, i_u_1, i_u_2, None, None)  # type: ignore[arg-type]
        return self._temperature_from(
            cells, log_rho_1, log_rho_2, weight(log_u, low_1, high_1), weight(log_u, low_2, high_2)
        )

    def _entropy(self, cells: _Cells) -> FloatArray:
        if not self.has_entropy:
            raise self._unsupported("s(rho, u): the table holds no positive entropy")
        w_1, w_2, _ = self._P_weights(cells)
        pair_1 = np.take(self._log_s_pairs, cells.cell_1)
        pair_2 = np.take(self._log_s_pairs, cells.cell_2)
        with np.errstate(invalid="ignore", over="ignore"):
            s = exp(self._bilinear(cells, w_1, w_2, pair_1, pair_2))
        s[cells.zero] = 0.0
        return s

    def _flags(self, cells: _Cells) -> NDArray[np.int64]:
        flags = np.zeros(cells.log_rho.shape, dtype=np.int64)
        log_rho_grid = self.prepared.log_rho
        flags[cells.log_rho < log_rho_grid[0]] |= Flag.RHO_BELOW
        flags[cells.log_rho > log_rho_grid[-1]] |= Flag.RHO_ABOVE
        _, _, fire = self._P_weights(cells)
        usable = ~cells.zero
        # u outside the range of either row, from the rows themselves: a row whose first (or last) two
        # u are equal gives SWIFT's duplicate weight 1, which the weights alone would not show
        log_u_rows = self.prepared.log_u
        rows = (cells.i_rho, cells.i_rho + 1)
        below = np.logical_or.reduce([cells.log_u < log_u_rows[r, 0] for r in rows])
        above = np.logical_or.reduce([cells.log_u > log_u_rows[r, -1] for r in rows])
        flags[usable & below] |= Flag.Y_BELOW
        flags[usable & above] |= Flag.Y_ABOVE
        flags[usable & fire] |= Flag.LOWEST_T_FALLBACK
        flags[cells.zero] |= Flag.FLOOR
        # trust: a corner read by P (after the fall-back) or T (without it) with non-zero weight
        a, n_T = cells.w_rho, self.num_T
        low, high = cells.i_rho * n_T, (cells.i_rho + 1) * n_T
        w_1 = np.where(fire, 0.0, cells.w_u_1)
        w_2 = np.where(fire, 0.0, cells.w_u_2)
        with np.errstate(invalid="ignore", over="ignore"):  # NaN or extrapolated weights
            corners = [
                (low + cells.i_u_1, (1 - a) * np.maximum(np.abs(1 - w_1), np.abs(1 - cells.w_u_1))),
                (low + cells.i_u_1 + 1, (1 - a) * cells.w_u_1),
                (high + cells.i_u_2, a * np.maximum(np.abs(1 - w_2), np.abs(1 - cells.w_u_2))),
                (high + cells.i_u_2 + 1, a * cells.w_u_2),
            ]
        flags[usable] |= self._corner_flags(corners)[usable]
        return flags

    def _on_points(self, rho: FloatArray, y: FloatArray, compute: Any) -> Any:
        """Run ``compute(rho, y)`` on the flattened points a block at a time (so that temporaries stay
        in cache) and give its result, an array or a tuple of arrays, the inputs' shape. The inputs
        are rounded to the precision first (float32: beyond its range, inf); float results are
        returned as float64."""
        shape = rho.shape
        rho, y = np.ravel(rho), np.ravel(y)

        def run(start: int, stop: int) -> Any:
            if self.dtype is np.float64:
                return compute(rho[start:stop], y[start:stop])
            with np.errstate(over="ignore"):
                return compute(rho[start:stop].astype(self.dtype), y[start:stop].astype(self.dtype))

        def as_output(values: NDArray[Any]) -> NDArray[Any]:
            return values.astype(np.float64) if values.dtype == np.float32 else values

        if rho.size <= BLOCK:
            result = run(0, rho.size)
            if isinstance(result, tuple):
                return tuple(as_output(part).reshape(shape) for part in result)
            return as_output(result).reshape(shape)
        parts = [run(start, start + BLOCK) for start in range(0, rho.size, BLOCK)]
        if isinstance(parts[0], tuple):
            return tuple(
                as_output(np.concatenate(group)).reshape(shape) for group in zip(*parts, strict=True)
            )
        return as_output(np.concatenate(parts)).reshape(shape)

    def _points(self, name: str, rho: FloatArray, y: FloatArray, compute: Any) -> Any:
        """The compiled kernel ``name`` (:mod:`eostool.eos.kernels.sesame`) when
        :func:`~eostool.eos.compiled.kernels` chooses it for this many points, else
        ``_on_points(rho, y, compute)``: the same numbers either way."""
        module = kernels("sesame", rho.size)
        if module is not None:
            return module.evaluate(self, name, rho, y)
        return self._on_points(rho, y, compute)

    # --- (rho, u) look-ups ------------------------------------------------------------------------
    @vectorised
    def pressure(self, rho: ArrayLike, u: ArrayLike) -> Any:
        """Pressure P (Pa) from rho (kg/m^3) and u (J/kg): SWIFT's SESAME_pressure_from_internal_energy."""
        return self._points("pressure", rho, u, lambda r, y: self._pressure(self._locate(r, y)))

    @vectorised
    def sound_speed(self, rho: ArrayLike, u: ArrayLike) -> Any:
        """Sound speed c (m/s) from rho (kg/m^3) and u (J/kg), as SWIFT interpolates the table's c."""
        return self._points("sound_speed", rho, u, lambda r, y: self._sound_speed(self._locate(r, y)))

    @vectorised
    def temperature(self, rho: ArrayLike, u: ArrayLike) -> Any:
        """Temperature T (K) from rho (kg/m^3) and u (J/kg): SWIFT's SESAME_temperature_from_..."""
        return self._points("temperature", rho, u, self._temperature_points)

    @vectorised
    def entropy(self, rho: ArrayLike, u: ArrayLike) -> Any:
        """Specific entropy s (J/K/kg) from rho (kg/m^3) and u (J/kg); eostool's addition (ln s
        with P's cells and weights), as SWIFT's own returns 0."""
        if not self.has_entropy:
            raise self._unsupported("s(rho, u): the table holds no positive entropy")
        return self._points("entropy", rho, u, lambda r, y: self._entropy(self._locate(r, y)))

    @vectorised
    def flags(self, rho: ArrayLike, u: ArrayLike) -> Any:
        """Bitwise :class:`Flag` values of the (rho, u) look-ups (P's fall-back decides the
        LOWEST_T_FALLBACK flag; FLOOR marks u <= 0, where SWIFT returns 0)."""
        module = kernels("sesame", rho.size, "sesame_state")
        if module is not None:
            return module.flags_of(self, rho, u)
        return self._on_points(rho, u, lambda r, y: self._flags(self._locate(r, y)))

    @vectorised
    def internal_energy_from_entropy(self, rho: ArrayLike, s: ArrayLike) -> Any:
        """Specific internal energy u (J/kg) from rho (kg/m^3) and s (J/K/kg): SWIFT's
        SESAME_internal_energy_from_entropy (u = 0 for s <= 0)."""
        return self._points("internal_energy_from_entropy", rho, s, self._internal_energy_from_entropy)

    def _internal_energy_from_entropy(self, rho: FloatArray, s: FloatArray) -> FloatArray:
        return self._u_of_s(rho, s)[0]

    def _u_of_s(self, rho: FloatArray, s: FloatArray) -> tuple[FloatArray, tuple]:
        """u(rho, s) and what it interpolates in the two rows: the ln s weights (after the fall-back)
        and the ln u pairs."""
        with np.errstate(divide="ignore", invalid="ignore"):
            log_rho = log(rho)
            log_s = log(s)
        i_rho, w_rho = self._rho_cell(log_rho)
        i_s_1, low_1, high_1 = self._s_cells.cells(i_rho, log_s)
        i_s_2, low_2, high_2 = self._s_cells.cells(i_rho + 1, log_s)
        cell_1 = i_rho * (self.num_T - 1) + i_s_1
        cell_2 = (i_rho + 1) * (self.num_T - 1) + i_s_2
        cells = _Cells(
            s <= 0,
            log_rho,
            log_s,
            i_rho,
            w_rho,
            cell_1,
            cell_2,
            i_s_1,
            i_s_2,
            weight(log_s, low_1, high_1),
            weight(log_s, low_2, high_2),
        )
        pair_1 = np.take(self._log_u_pairs, cell_1)
        pair_2 = np.take(self._log_u_pairs, cell_2)
        falls = (pair_1.real > pair_1.imag) | (pair_2.real > pair_2.imag)
        fire = self._fallback(cells, falls)
        w_1 = cells.w_u_1.copy()
        w_2 = cells.w_u_2.copy()
        w_1[fire] = 0.0
        w_2[fire] = 0.0
        with np.errstate(invalid="ignore", over="ignore"):
            u = exp(self._bilinear(cells, w_1, w_2, pair_1, pair_2))
        u[cells.zero] = 0.0
        return u, (w_1, w_2, pair_1, pair_2)

    def _pressure_along_entropy(self, rho: ArrayLike, s: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """P(rho, u(rho, s)) (Pa; the two look-ups' own bits) and d ln P / d ln rho at fixed s of
        their interpolants inside the point's cells (ln u linear in the density weight, ln P
        bilinear in it and ln u): the slope the polish of (P, s) takes its first step on."""
        rho, s = (np.asarray(a, np.float64) for a in (rho, s))
        return self._on_points(rho, s, self._isentrope_points)

    def _isentrope_points(self, rho: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        u, (w_1, w_2, u_1, u_2) = self._u_of_s(rho, s)
        cells = self._locate(rho, u)
        P = self._pressure(cells)
        v_1, v_2, fire = self._P_weights(cells)
        P_1, P_2 = (np.take(self._log_P_pairs, c) for c in (cells.cell_1, cells.cell_2))
        L_1, L_2 = (np.take(self._log_u_pairs, c) for c in (cells.cell_1, cells.cell_2))
        i = cells.i_rho
        log_rho = self.prepared.log_rho.astype(np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):  # a fall-back's ln P is flat in ln u
            slopes = [np.where(fire, 0.0, _rise(P) / _rise(L)) for P, L in ((P_1, L_1), (P_2, L_2))]
            slope = _isentrope_slope(
                _between(w_1, u_1),
                _between(w_2, u_2),
                _between(v_1, P_1),
                _between(v_2, P_2),
                *slopes,
                cells.w_rho.astype(np.float64),
                log_rho[i + 1] - log_rho[i],
            )
        return P, slope

    # --- (rho, T) look-ups ------------------------------------------------------------------------
    def _from_temperature(self, rho: FloatArray, T: FloatArray, pairs: ComplexArray) -> FloatArray:
        with np.errstate(divide="ignore", invalid="ignore"):
            log_rho = log(rho)
            log_T = log(T)
        i_rho, w_rho = self._rho_cell(log_rho)
        i_T, low, high = self._T_cells.cells(None, log_T)
        w_T = weight(log_T, low, high)
        cell = i_rho * (self.num_T - 1) + i_T
        pair_1 = pairs[cell]
        pair_2 = pairs[cell + (self.num_T - 1)]
        cells = _Cells(T <= 0, log_rho, log_T, i_rho, w_rho, cell, cell, i_T, i_T, w_T, w_T)
        with np.errstate(invalid="ignore", over="ignore"):
            result = exp(self._bilinear(cells, w_T, w_T, pair_1, pair_2))
        result[cells.zero] = 0.0
        return result

    @vectorised
    def pressure_from_temperature(self, rho: ArrayLike, T: ArrayLike) -> Any:
        """Pressure P (Pa) from rho (kg/m^3) and T (K): ln P bilinear in (ln rho, ln T)."""
        compute = functools.partial(self._from_temperature, pairs=self._log_P_pairs)
        return self._points("pressure_from_temperature", rho, T, compute)

    @vectorised
    def internal_energy_from_temperature(self, rho: ArrayLike, T: ArrayLike) -> Any:
        """Specific internal energy u (J/kg) from rho (kg/m^3) and T (K), from the prepared
        (monotonic) u table: ln u bilinear in (ln rho, ln T)."""
        compute = functools.partial(self._from_temperature, pairs=self._log_u_pairs)
        return self._points("internal_energy_from_temperature", rho, T, compute)

    @vectorised
    def entropy_from_temperature(self, rho: ArrayLike, T: ArrayLike) -> Any:
        """Specific entropy s (J/K/kg) from rho (kg/m^3) and T (K): ln s bilinear in (ln rho, ln T)."""
        if not self.has_entropy:
            raise self._unsupported("s(rho, T): the table holds no positive entropy")
        compute = functools.partial(self._from_temperature, pairs=self._log_s_pairs)
        return self._points("entropy_from_temperature", rho, T, compute)

    @vectorised
    def flags_rho_T(self, rho: ArrayLike, T: ArrayLike) -> Any:
        """Bitwise :class:`Flag` values of the (rho, T) look-ups: outside the grids, or T <= 0."""

        def compute(r: FloatArray, y: FloatArray) -> NDArray[np.int64]:
            with np.errstate(divide="ignore", invalid="ignore"):
                log_rho, log_T = log(r), log(y)
            prep = self.prepared
            flags = np.zeros(r.shape, dtype=np.int64)
            flags[log_rho < prep.log_rho[0]] |= Flag.RHO_BELOW
            flags[log_rho > prep.log_rho[-1]] |= Flag.RHO_ABOVE
            flags[(y > 0) & (log_T < prep.log_T[0])] |= Flag.Y_BELOW
            flags[log_T > prep.log_T[-1]] |= Flag.Y_ABOVE
            flags[y <= 0] |= Flag.FLOOR
            i_rho, w_rho = self._rho_cell(log_rho)
            i_T, low, high = self._T_cells.cells(None, log_T)
            w_T = weight(log_T, low, high)
            node = i_rho * self.num_T + i_T
            corners = [
                (node, (1 - w_rho) * (1 - w_T)),
                (node + 1, (1 - w_rho) * w_T),
                (node + self.num_T, w_rho * (1 - w_T)),
                (node + self.num_T + 1, w_rho * w_T),
            ]
            usable = y > 0
            flags[usable] |= self._corner_flags(corners)[usable]
            return flags

        return self._on_points(rho, T, compute)

    def _density_search(
        self, P: FloatArray, u: FloatArray, rho_ref: FloatArray, rho_sph: FloatArray
    ) -> tuple[FloatArray, Any]:
        from eostool.eos.sesame_density import sesame_density_search  # SWIFT's rho(P, u) search

        return sesame_density_search(self.prepared, P, u, rho_ref, rho_sph)

    @vectorised
    def density_from_pressure_temperature(self, P: ArrayLike, T: ArrayLike) -> Any:
        """Density rho (kg/m^3) from P (Pa) and T (K): SWIFT's
        SESAME_density_from_pressure_and_temperature (rho = 0 for P <= 0)."""
        return self._on_points(P, T, self._density_from_pressure_temperature)

    def _density_from_pressure_temperature(self, P: FloatArray, T: FloatArray) -> FloatArray:
        prep = self.prepared
        num_rho, num_T = self.num_rho, self.num_T
        with np.errstate(divide="ignore", invalid="ignore"):
            log_T = log(T)
        i_T, log_T_1, log_T_2 = self._T_cells.cells(None, log_T)
        flat_P = prep.P.ravel()
        log_rho_points = []
        for column in (i_T, i_T + 1):
            found = swift_find(flat_P, column, num_T, num_rho, P, high=num_rho - 1)
            i_P = clamp_cell(found, num_rho)
            low = flat_P[i_P * num_T + column]
            high = flat_P[(i_P + 1) * num_T + column]
            w_P = weight(P, low, high)
            with np.errstate(invalid="ignore", over="ignore"):  # inf table P (float32): as IEEE does
                log_rho_points.append((1.0 - w_P) * prep.log_rho[i_P] + w_P * prep.log_rho[i_P + 1])
        log_rho_1, log_rho_2 = log_rho_points
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            slope = (log_T_1 - log_T_2) / (log_rho_1 - log_rho_2)
            intercept = log_T_1 - slope * log_rho_1
            log_rho = (log_T - intercept) / slope
            same = log_rho_1 == log_rho_2
            log_rho[same] = log_rho_1[same]
            rho = exp(log_rho)
        rho[(P <= 0)] = 0.0
        return rho

    def state_bounds(self) -> dict[str, tuple[float, float]]:
        """The rho grid (kg/m^3) and the range of positive u (J/kg) of every row: where
        :mod:`eostool.eos.inverse` searches."""
        prep = self.prepared
        u = prep.u[np.isfinite(prep.u) & (prep.u > 0)]
        return {"rho": (float(prep.rho[0]), float(prep.rho[-1])), "u": (float(u.min()), float(u.max()))}

    def partials(self, rho: FloatArray, u: FloatArray, with_T: bool) -> dict[str, FloatArray]:
        """The derivatives of the look-up's own interpolant in its cell (:mod:`eostool.eos.derivatives`)."""
        from eostool.eos.derivatives import sesame_partials
        from eostool.eos.parallel import split_map

        arrays, _ = as_float_arrays(rho, u)
        names = ["P", "dP_dlnrho", "dP_dlnu"] + (["T", "dT_dlnrho", "dT_dlnu"] if with_T else [])
        values = split_map(lambda r, y: sesame_partials(self, r, y, with_T), arrays)
        return dict(zip(names, values, strict=True))

    # --- many quantities at once ------------------------------------------------------------------
    def evaluate(
        self,
        rho: ArrayLike | None = None,
        u: ArrayLike | None = None,
        *,
        T: ArrayLike | None = None,
        quantities: tuple[str, ...] | None = None,
        **others: Any,
    ) -> dict[str, Any]:
        """Several quantities at once (see :meth:`EoS.evaluate`); the (rho, u) cells are found once."""
        plain = rho is not None and u is not None and T is None and not others
        if not plain or any(q not in ("P", "c", "T", "s") for q in quantities or ()):
            return super().evaluate(rho, u, T=T, quantities=quantities, **others)
        (rho_a, u_a), scalar = as_float_arrays(rho, u)
        chosen = tuple(quantities or self.quantities_rho_u)
        compute = {"P": self._pressure, "c": self._sound_speed, "T": self._temperature, "s": self._entropy}
        unknown = [q for q in chosen if q not in compute]
        if unknown:
            msg = f"unknown quantities {unknown}; choose from {sorted(compute)}"
            raise InputError(msg)

        def all_of(r: FloatArray, y: FloatArray) -> tuple[FloatArray, ...]:
            cells = self._locate(r, y)
            return tuple(compute[name](cells) for name in chosen)

        if kernels("sesame", rho_a.size) is not None:  # the compiled look-ups, each on every core
            methods = {"P": self.pressure, "c": self.sound_speed, "T": self.temperature, "s": self.entropy}
            values = tuple(methods[name](rho_a, u_a) for name in chosen)
        else:
            values = self._on_points(rho_a, u_a, all_of)
        return {name: value.item() if scalar else value for name, value in zip(chosen, values, strict=True)}
