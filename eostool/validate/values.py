"""Grid and value checks on a table's arrays (SesameTable or HM80Table), with places and counts.

Each check is a function of a :class:`Context` returning findings; ``indices`` on every finding are
the (i_rho, i_T) points ((i_rho, i_u) for HM80) it concerns, so that plots can mark them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from eostool.formats.swift_grammar import TextScan
from eostool.model import FloatArray, HM80Table, SesameTable
from eostool.validate.findings import FLOAT32_ROUND_OFF, HM80, SESAME, Finding, impact_of
from eostool.validate.impact import region_extent, relative_to_scale, subnormal_impact
from eostool.validate.releases import KEEPS_FIRST_NODES_SINCE, NEWEST, SwiftRelease

FLOAT32_MAX = float(np.finfo(np.float32).max)
FLOAT32_TINY = float(np.finfo(np.float32).tiny)
UNITS = {"rho": "kg/m^3", "T": "K", "u": "J/kg", "P": "Pa", "c": "m/s", "s": "J/K/kg"}


@dataclass
class Context:
    """A table under validation, with what the scan knows about where its numbers sit."""

    table: SesameTable | HM80Table
    limits: dict[str, float]
    scan: TextScan | None = None
    cache: dict[str, Any] = field(default_factory=dict)
    release: SwiftRelease = NEWEST

    @property
    def kind(self) -> str:
        return SESAME if isinstance(self.table, SesameTable) else HM80

    @property
    def y_name(self) -> str:
        """The second axis: T for SESAME-style tables, u for HM80."""
        return "T" if self.kind == SESAME else "u"

    @property
    def x(self) -> FloatArray:
        """The density nodes (kg/m^3)."""
        t = self.table
        return t.rho if isinstance(t, SesameTable) else np.exp(t.log_rho)

    @property
    def y(self) -> FloatArray:
        """The temperature (K) or, for HM80, specific internal energy (J/kg) nodes."""
        t = self.table
        return t.T if isinstance(t, SesameTable) else np.exp(t.log_u)

    def columns(self) -> list[tuple[str, FloatArray]]:
        """The tabulated quantities on the grid: u, P, c, s (SESAME-style) or P, T (HM80)."""
        t = self.table
        if isinstance(t, SesameTable):
            return [("u", t.u), ("P", t.P), ("c", t.c), ("s", t.s)]
        return [("P", t.P), ("T", t.T)]

    def parsed(self, quantity: str, shape: tuple[int, ...]) -> NDArray[np.bool_]:
        """True where the file held a number for ``quantity`` (missing or non-numeric: False)."""
        missing = self.scan.unparsed.get(quantity) if self.scan is not None else None
        return np.ones(shape, dtype=bool) if missing is None else ~missing

    def line(self, quantity: str, i: int, j: int = 0) -> int | None:
        return self.scan.line_of(quantity, i, j) if self.scan is not None else None

    def point(self, i: int, j: int) -> str:
        """``(i_rho=3, i_T=5: rho=1.2e+03 kg/m^3, T=300 K)``."""
        y = self.y_name
        return f"(i_rho={i}, i_{y}={j}: rho={self.x[i]:.4g} kg/m^3, {y}={self.y[j]:.4g} {UNITS[y]})"

    def in_file_order(self, idx: NDArray[np.intp]) -> NDArray[np.intp]:
        """``idx`` sorted as the file lists the points (rho fastest in SESAME-style tables)."""
        if self.kind == HM80 or not idx.size:
            return idx
        return idx[np.lexsort((idx[:, 0], idx[:, 1]))]

    def places(self, idx: NDArray[np.intp], quantity: str, limit: int = 3) -> tuple[str, int | None]:
        """The first ``limit`` points of ``idx`` as text (with file lines), and the first line."""
        parts = []
        first_line = None
        for i, j in idx[:limit]:
            line = self.line(quantity, int(i), int(j))
            first_line = line if first_line is None else first_line
            parts.append(self.point(int(i), int(j)) + (f" line {line}" if line else ""))
        more = f" and {idx.shape[0] - limit} more" if idx.shape[0] > limit else ""
        return ", ".join(parts) + more, first_line

    def ranges(self, idx: NDArray[np.intp]) -> str:
        """The rho and T (or u) span of the points ``idx``."""
        xs, ys = self.x[idx[:, 0]], self.y[idx[:, 1]]
        y = self.y_name
        return f"rho {xs.min():.3g}..{xs.max():.3g} kg/m^3, {y} {ys.min():.3g}..{ys.max():.3g} {UNITS[y]}"


def _pct(count: int, total: int) -> str:
    return f"{count} of {total} points ({100.0 * count / max(total, 1):.3g}%)"


def _points(mask: NDArray[np.bool_]) -> NDArray[np.intp]:
    return np.argwhere(mask).astype(np.intp)


# --- grids -----------------------------------------------------------------------------------------


def _hm80_grid_findings(ctx: Context, table: HM80Table) -> list[Finding]:
    """An HM80 table's ln rho and ln u bounds must increase."""
    findings = []
    for name, low, high, n in (
        ("ln rho", table.log_rho_min, table.log_rho_max, table.num_rho),
        ("ln u", table.log_u_min, table.log_u_max, table.num_u),
    ):
        if np.isfinite(low) and np.isfinite(high) and high > low:
            continue
        message = (
            f"the {name} grid must increase: expected {name}_max > {name}_min, found {low:g} to {high:g} "
            f"({n} nodes)"
        )
        findings.append(
            Finding(
                "grid-monotonic",
                "error",
                message,
                line=ctx.line("log_rho" if name == "ln rho" else "log_u", 0),
                indices=_points(np.ones(table.P.shape, dtype=bool)),
                stats={"min": low, "max": high},
            )
        )
    return findings


def _grid_problems(name: str, grid: FloatArray) -> tuple[list[str], NDArray[np.bool_]]:
    """What is wrong with a SESAME-style grid (non-finite, non-positive but a first zero, not
    increasing), and which entries."""
    problems = []
    bad = np.zeros(grid.shape, dtype=bool)
    nonfinite = np.flatnonzero(~np.isfinite(grid))
    if nonfinite.size:
        more = f" ({nonfinite.size} entries)" if nonfinite.size > 1 else ""
        problems.append(f"{name}[{nonfinite[0]}] is {grid[nonfinite[0]]}{more}")
        bad[nonfinite] = True
    nonpositive = np.flatnonzero(grid <= 0)
    nonpositive = nonpositive[nonpositive > 0] if grid.size and grid[0] == 0 else nonpositive
    if nonpositive.size:
        k = nonpositive[0]
        more = f" ({nonpositive.size} entries)" if nonpositive.size > 1 else ""
        problems.append(f"{name}[{k}] = {grid[k]:.6g} is not positive{more}")
        bad[nonpositive] = True
    with np.errstate(invalid="ignore"):
        falls = np.flatnonzero(np.diff(grid) <= 0) + 1
    if falls.size:
        k = falls[0]
        more = f" ({falls.size} places)" if falls.size > 1 else ""
        problems.append(f"{name}[{k}] = {grid[k]:.6g} <= {name}[{k - 1}] = {grid[k - 1]:.6g}{more}")
        bad[falls] = True
    return problems, bad


def check_grid_monotonic(ctx: Context) -> list[Finding]:
    """Grids strictly increasing and positive but for a first zero (HM80: ln bounds increasing)."""
    table = ctx.table
    if isinstance(table, HM80Table):
        return _hm80_grid_findings(ctx, table)
    findings = []
    for axis, name, grid in ((0, "rho", table.rho), (1, "T", table.T)):
        problems, bad = _grid_problems(name, grid)
        if not problems:
            continue
        where = np.flatnonzero(bad)
        mask = np.zeros(table.u.shape, dtype=bool)
        if axis == 0:
            mask[where, :] = True
        else:
            mask[:, where] = True
        findings.append(
            Finding(
                "grid-monotonic",
                "error",
                f"expected {name} strictly increasing and positive but for a first zero; found "
                + "; ".join(problems),
                line=ctx.line(name, int(where[0])),
                indices=_points(mask),
                stats={"entries": [int(k) for k in where[:100]], "num_entries": int(where.size)},
            )
        )
    return findings


def check_grid_first_entry(ctx: Context) -> list[Finding]:
    """A non-zero first rho or T: real data that SWIFT releases before v2026.01 throw away.

    ``load_table_SESAME`` in those releases reads the first rho, the first T and the row and column
    at them into an ``ignore`` variable; from v2026.01 on it keeps them (see
    :mod:`eostool.validate.releases`). A warning for a release that skips them, else a note (info).
    """
    table = ctx.table
    assert isinstance(table, SesameTable)
    release = ctx.release
    findings = []
    for axis, name, what in ((0, "rho", "density"), (1, "T", "temperature")):
        grid = table.rho if axis == 0 else table.T
        if grid.size and np.isfinite(grid[0]) and grid[0] != 0:
            mask = np.zeros(table.u.shape, dtype=bool)
            if axis == 0:
                mask[0, :] = True
            else:
                mask[:, 0] = True
            value = f"{name}[0] = {grid[0]:.6g} {UNITS[name]}"
            if release.skips_first_nodes:
                severity = "warning"
                summary = f"{value} != 0: SWIFT {release.name} drops it and the data at it"
                message = (
                    f"{value} is not zero: SWIFT {release.name} skips the first {what} as a zero "
                    f"placeholder and silently drops the {int(mask.sum())} points at it; releases "
                    f"from {KEEPS_FIRST_NODES_SINCE} on keep it"
                )
            else:
                severity = "info"
                summary = f"{value} != 0: dropped by SWIFT before {KEEPS_FIRST_NODES_SINCE}"
                message = (
                    f"{value} is not zero: SWIFT {release.name} keeps it; releases before "
                    f"{KEEPS_FIRST_NODES_SINCE} skip the first {what} as a zero placeholder and drop "
                    "the data at it (choose the SWIFT version to check against if you run one)"
                )
            findings.append(
                Finding(
                    "grid-first-entry",
                    severity,
                    message,
                    line=ctx.line(name, 0),
                    indices=_points(mask),
                    stats={"value": float(grid[0])},
                    summary=summary,
                    # a release that skips the node loses what the table says there: wholly changed
                    impact=impact_of(mask[mask], mask.size) if release.skips_first_nodes else None,
                )
            )
    return findings


# --- values ----------------------------------------------------------------------------------------


def check_finite(ctx: Context) -> list[Finding]:
    """NaN or inf anywhere in the tabulated quantities."""
    findings = []
    for name, values in ctx.columns():
        bad = ~np.isfinite(values) & ctx.parsed(name, values.shape)
        if not bad.any():
            continue
        idx = _points(bad)
        nan = int(np.isnan(values[bad]).sum())
        inf = int(bad.sum()) - nan
        where, line = ctx.places(ctx.in_file_order(idx), name)
        kinds = ", ".join(k for k in (f"{nan} NaN" if nan else "", f"{inf} inf" if inf else "") if k)
        findings.append(
            Finding(
                "finite",
                "error",
                f"{name}: expected finite numbers, found {kinds} at "
                f"{_pct(idx.shape[0], values.size)}: {where}",
                line=line,
                indices=idx,
                summary=f"{name}: {kinds} at {_pct(idx.shape[0], values.size)}",
                stats={"quantity": name, "nan": nan, "inf": inf, "fraction": idx.shape[0] / values.size},
                impact=math.inf,
                key=f"{name} holds {kinds} at {idx.shape[0]} points, first {ctx.point(*idx[0])}",
            )
        )
    return findings


def check_float32_range(ctx: Context) -> list[Finding]:
    """Magnitudes beyond float32 (error: SWIFT reads them as inf) or below its smallest normal (warning).

    An overflow does not stop SWIFT's loader (``fscanf("%f")`` gives inf, as for an ``inf`` token),
    so, like a non-finite value, it is an error that leaves ``swift_loads`` true.
    """
    findings = []
    arrays: list[tuple[str, FloatArray]] = ctx.columns()
    if isinstance(ctx.table, SesameTable):
        arrays = [("rho", ctx.table.rho), ("T", ctx.table.T), *arrays]
    for name, values in arrays:
        size = values.size
        with np.errstate(invalid="ignore"):
            magnitude = np.abs(values)
            over = np.isfinite(values) & (magnitude > FLOAT32_MAX)
            under = (magnitude > 0) & (magnitude < FLOAT32_TINY)
        read_by_swift = not (ctx.kind == HM80 and name == "T")
        for mask, severity, text in (
            (
                over,
                "error",
                f"beyond the float32 maximum {FLOAT32_MAX:.7g}"
                + (": SWIFT reads them as inf (it loads the table, with inf there)" if read_by_swift else ""),
            ),
            (
                under,
                "warning",
                f"below the smallest normal float32 {FLOAT32_TINY:.7g}: SWIFT "
                "would hold them as subnormals or zero",
            ),
        ):
            if not mask.any():
                continue
            if values.ndim == 1:
                where_idx = np.flatnonzero(mask)
                grid_mask = np.zeros(ctx.table.u.shape, dtype=bool)  # type: ignore[union-attr]
                if name == "rho":
                    grid_mask[where_idx, :] = True
                else:
                    grid_mask[:, where_idx] = True
                idx = _points(grid_mask)
                first = int(where_idx[0])
                where = f"{name}[{first}] = {values[first]:.6g}"
                line = ctx.line(name, first)
                count = f"{where_idx.size} of {size} {name} nodes"
            else:
                idx = _points(mask)
                where, line = ctx.places(ctx.in_file_order(idx), name)
                count = _pct(idx.shape[0], size)
                worst = float(
                    np.abs(values[mask]).max() if severity == "error" else np.abs(values[mask]).min()
                )
                where = f"{where} (|{name}| up to {worst:.3g})" if severity == "error" else where
            if severity == "error":
                impact = math.inf  # SWIFT holds inf there
            else:  # below 1.2e-38 it becomes a subnormal or 0: a change of at most that much
                impact = subnormal_impact(values, mask, ctx.table.P.size)
            findings.append(
                Finding(
                    "float32-range",
                    severity,
                    f"{name}: {count} {text}; first at {where}",
                    line=line,
                    indices=idx,
                    summary=f"{name}: {count} "
                    + ("beyond the float32 maximum" if severity == "error" else "below the float32 minimum"),
                    stats={"quantity": name, "count": int(mask.sum())},
                    impact=impact,
                )
            )
    return findings


def check_u_monotonic(ctx: Context) -> list[Finding]:
    """u falling with T at fixed rho; SWIFT v2026.04 then lowers the u below (a suffix minimum)."""
    table = ctx.table
    assert isinstance(table, SesameTable)
    # SWIFT holds the table as float32 (fscanf "%f"), then walks each row from the highest T down
    # and copies a lower u onto the node below it (prepare_table_SESAME in sesame.h): values that
    # differ below float32 resolution are equal there and are not changed.
    with np.errstate(over="ignore"):
        u = table.u.astype(np.float32).astype(np.float64)
    swift_u = np.fmin.accumulate(u[:, ::-1], axis=1)[:, ::-1]
    with np.errstate(invalid="ignore"):
        lowered = (swift_u < u) & ctx.parsed("u", u.shape)
    if not lowered.any():
        return []
    with np.errstate(divide="ignore", invalid="ignore"):
        change = np.abs((u - swift_u) / np.where(u != 0, u, 1))
    change = np.where(np.isfinite(change), change, np.inf)
    changed = lowered & (change > FLOAT32_ROUND_OFF)  # within float32 round-off: not a finding
    if not changed.any():
        n, largest = int(lowered.sum()), float(change[lowered].max())
        ulps = "one float32 ulp" if largest <= 1.5 * np.finfo(np.float32).eps else "float32 round-off"
        return [
            Finding(
                "u-monotonic-T",
                "info",
                f"u falls with T at {n} points by at most {largest:.2g} relative ({ulps}; SWIFT's "
                f"change there is within float32 round-off, {FLOAT32_ROUND_OFF:.2g}): not a finding",
                indices=_points(lowered),
                summary=f"u falls with T at {n} points by at most {largest:.2g} relative: float32 round-off",
                stats={"points": 0, "round_off_points": n, "max_relative_change": largest},
            )
        ]
    idx = _points(changed)
    relative = change[changed]
    rows = np.unique(idx[:, 0])
    worst = int(np.argmax(relative))
    where, line = ctx.places(idx[worst : worst + 1], "u", 1)
    within = int(lowered.sum()) - idx.shape[0]
    apart = f"; {within} more within float32 round-off not counted" if within else ""
    return [
        Finding(
            "u-monotonic-T",
            "warning",
            f"expected u to rise with T at each rho; it falls at "
            f"{rows.size} of {u.shape[0]} densities, so SWIFT overwrites {_pct(idx.shape[0], u.size)} "
            f"with the lower u above them (median change {np.median(relative):.3g} relative, largest "
            f"{relative[worst]:.3g} at {where}); span {ctx.ranges(idx)}{apart}",
            line=line,
            indices=idx,
            summary=f"u falls with T at {rows.size} of {u.shape[0]} rho: SWIFT lowers {idx.shape[0]} "
            f"points ({100.0 * idx.shape[0] / u.size:.3g}%) by up to {relative[worst]:.3g} relative",
            stats={
                "points": int(idx.shape[0]),
                "rows": int(rows.size),
                "median_relative_change": float(np.median(relative)),
                "max_relative_change": float(relative[worst]),
                "round_off_points": within,
            },
            impact=impact_of(relative, u.size),
            key=f"SWIFT lowers u at {idx.shape[0]} points by up to {100 * min(relative[worst], 1):.3g}%",
        )
    ]


def placeholder_mask(ctx: Context) -> NDArray[np.bool_]:
    """The points at a zero first rho or T: SWIFT's placeholder row and column, where P = 0 and
    c = 0 are what zero density or temperature give (all False for HM80 tables)."""
    shape = ctx.table.P.shape
    mask = np.zeros(shape, dtype=bool)
    if isinstance(ctx.table, SesameTable):
        if ctx.table.rho.size and ctx.table.rho[0] == 0:
            mask[0, :] = True
        if ctx.table.T.size and ctx.table.T[0] == 0:
            mask[:, 0] = True
    return mask


def _nonpositive(
    ctx: Context, name: str, values: FloatArray, severity: str, consequence: str, check: str
) -> list[Finding]:
    with np.errstate(invalid="ignore"):
        bad = (values <= 0) & np.isfinite(values) & ~placeholder_mask(ctx)
    if not bad.any():
        return []
    idx = _points(bad)
    zero = int((values[bad] == 0).sum())
    negative = int(bad.sum()) - zero
    lowest = float(values[bad].min())
    where, line = ctx.places(ctx.in_file_order(idx), name, 2)
    low = f"down to {lowest:.3g} {UNITS[name]}"
    detail = ", ".join(
        k for k in (f"{zero} zero" if zero else "", f"{negative} negative ({low})" if negative else "") if k
    )
    extent = region_extent(ctx, bad)
    # SWIFT uses a tiny positive value instead: the change is |value|, against the local scale
    impact = impact_of(relative_to_scale(values, values)[bad], values.size)
    key = f"{name} {low} at {idx.shape[0]} points ({extent})" if negative else None
    return [
        Finding(
            check,
            severity,
            f"expected {name} > 0, found {name} <= 0 at {_pct(idx.shape[0], values.size)}"
            f": {detail}; {extent}; first at {where}; {consequence}",
            line=line,
            indices=idx,
            summary=f"{name} <= 0 at {_pct(idx.shape[0], values.size)}: {detail}; {extent}",
            stats={
                "points": int(idx.shape[0]),
                "zero": zero,
                "negative": negative,
                "fraction": idx.shape[0] / values.size,
                "min": lowest,
            },
            impact=impact,
            key=key,
        )
    ]


def check_P_nonpositive(ctx: Context) -> list[Finding]:
    """Pressures <= 0: SWIFT interpolates past them (SESAME) or takes their log (HM80: NaN)."""
    table = ctx.table
    if isinstance(table, HM80Table):
        return _nonpositive(
            ctx,
            "P",
            table.P,
            "error",
            "SWIFT interpolates ln P in HM80 tables, so look-ups near them give NaN or zero",
            "P-nonpositive",
        )
    return _nonpositive(
        ctx,
        "P",
        table.P,
        "warning",
        "SWIFT replaces them with a tiny positive P (1e-3 of the smallest positive one) when it interpolates",
        "P-nonpositive",
    )


def check_c_nonpositive(ctx: Context) -> list[Finding]:
    """Sound speeds <= 0, which SWIFT replaces with a tiny value when it interpolates."""
    table = ctx.table
    assert isinstance(table, SesameTable)
    return _nonpositive(
        ctx,
        "c",
        table.c,
        "warning",
        "SWIFT replaces them with a tiny positive c when it interpolates, which can make time steps tiny",
        "c-nonpositive",
    )


def check_s_zero(ctx: Context) -> list[Finding]:
    """An entropy column that is all zero: entropy look-ups (u from s) cannot work."""
    table = ctx.table
    assert isinstance(table, SesameTable)
    s = table.s
    parsed = ctx.parsed("s", s.shape) & np.isfinite(s)
    if not parsed.any() or np.any(s[parsed] != 0):
        return []
    count = int(parsed.sum())
    meta = getattr(table, "meta", None) or {}
    if ctx.scan is None and "s" in str(meta.get("derived", "")).split(", "):
        # a LANL or Stewart file converted for the checks: the converter wrote the zeros
        what = (
            "the file holds no entropy (neither an entropy table nor a free energy A to derive it "
            f"from), so the SESAME-style table made from it has s = 0 at all {count} points"
        )
        short = f"the file holds no entropy: s = 0 at all {count} points"
    else:
        what = f"the entropy column is all zero ({count} values)"
        short = f"{what}: no u(rho, s) look-ups"
    return [
        Finding(
            "s-zero",
            "warning",
            f"{what}: SWIFT's u(rho, s) look-ups (initial conditions from an entropy profile) cannot "
            "work with this table",
            line=ctx.line("s", 0, 0),
            indices=_points(parsed),
            summary=short,
            stats={"points": int(parsed.sum())},
        )
    ]


def _axis_spikes(log: FloatArray, sign: FloatArray, axis: int) -> FloatArray:
    """Decades by which each point stands above (> 0) or below (< 0) both its neighbours along
    ``axis``, when they have its sign; 0 where it does not stand out from both, or has fewer than
    two neighbours there."""
    n = log.shape[axis]
    jump = np.zeros(log.shape)
    if n < 3:
        return jump
    mid = [slice(None)] * 2
    prev = [slice(None)] * 2
    nxt = [slice(None)] * 2
    mid[axis], prev[axis], nxt[axis] = slice(1, -1), slice(0, -2), slice(2, None)
    centre, before, after = log[tuple(mid)], log[tuple(prev)], log[tuple(nxt)]
    same = (sign[tuple(prev)] == sign[tuple(mid)]) & (sign[tuple(nxt)] == sign[tuple(mid)])
    with np.errstate(invalid="ignore"):
        rise, fall = centre - before, centre - after
        up = np.minimum(rise, fall)  # > 0: above both neighbours
        down = np.maximum(rise, fall)  # < 0: below both
        inner = np.where(up > 0, up, np.where(down < 0, down, 0.0))  # NaN compares False: 0
    jump[tuple(mid)] = np.where(same, inner, 0.0)
    return jump


def check_outliers(ctx: Context) -> list[Finding]:
    """Isolated spikes: points more than ``outliers`` decades above (or below) both of their
    neighbours along rho or along T (u for HM80), the neighbours having the point's sign."""
    decades = ctx.limits["outliers"]
    findings = []
    for name, values in ctx.columns():
        if values.ndim != 2:
            continue
        finite = np.isfinite(values) & (values != 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            log = np.where(finite, np.log10(np.abs(values)), np.nan)
        sign = np.where(finite, np.sign(values), 0.0)
        along_rho = _axis_spikes(log, sign, 0)
        along_y = _axis_spikes(log, sign, 1)
        jump = np.where(np.abs(along_rho) >= np.abs(along_y), along_rho, along_y)
        spike = np.abs(jump) > decades
        if not spike.any():
            continue
        idx = _points(spike)
        jumps = jump[spike]
        order = np.argsort(-np.abs(jumps))
        where, line = ctx.places(idx[order], name)
        up = int((jumps > 0).sum())
        count = idx.shape[0]
        findings.append(
            Finding(
                "outliers",
                "warning",
                f"{name}: {count} isolated spike{'s' if count > 1 else ''} more "
                f"than {decades:g} decades from both neighbours along rho or {ctx.y_name} ({up} above, "
                f"{count - up} below; up to {np.abs(jumps).max():.3g} decades): {where}",
                line=line,
                indices=idx,
                summary=f"{name}: {count} isolated spike{'s' if count > 1 else ''} over {decades:g} "
                f"decades (up to {np.abs(jumps).max():.3g})",
                stats={
                    "quantity": name,
                    "points": count,
                    "above": up,
                    "max_decades": float(np.abs(jumps).max()),
                    "threshold_decades": decades,
                },
                impact=impact_of(10.0 ** np.abs(jumps), values.size),  # SWIFT uses each spike as is
            )
        )
    return findings


VALUE_CHECKS: dict[str, Callable[[Context], list[Finding]]] = {
    "grid-monotonic": check_grid_monotonic,
    "grid-first-entry": check_grid_first_entry,
    "finite": check_finite,
    "float32-range": check_float32_range,
    "u-monotonic-T": check_u_monotonic,
    "P-nonpositive": check_P_nonpositive,
    "c-nonpositive": check_c_nonpositive,
    "s-zero": check_s_zero,
    "outliers": check_outliers,
}
