"""Figures of EoS tables and models: maps, isotherms, comparisons, validation findings, grid coverage.

Every function returns a :class:`matplotlib.figure.Figure` (no pyplot, no global state, headless) and
takes its inputs as EoS objects (``eostool.material(...)``), tables (``SesameTable``, ``HM80Table``),
file paths or material names; :func:`save_figure` writes one to PNG, SVG or PDF. What is drawn is
computed in :mod:`eostool.plot.data`; this is the only module of eostool that imports matplotlib.
Units are SI: rho in kg/m^3, T in K, u in J/kg, P in Pa, c in m/s, s in J/K/kg.

>>> from eostool import plot
>>> fig = plot.map_figure("Til_iron", "P", u_range=(1e4, 1e8))  # doctest: +SKIP
>>> plot.save_figure(fig, "til_iron_P.png")                     # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps, patheffects
from matplotlib.colors import ListedColormap, LogNorm, Normalize, SymLogNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import SymmetricalLogLocator

from eostool.files import atomic_path
from eostool.model import SesameTable
from eostool.plot import data
from eostool.plot.data import (
    DEFAULT_RESOLUTION,
    PLANES,
    RHO_T,
    RHO_U,
    VARIABLES,
    Curve,
    FloatArray,
    PlotError,
    PlotSource,
    Range,
    Window,
    coverage_points,
    curves,
    resolve,
)

__all__ = [
    "FIGURE_TYPES",
    "LABELS",
    "PLANES",
    "VARIABLES",
    "Curve",
    "PlotError",
    "PlotSource",
    "compare_figure",
    "coverage_figure",
    "coverage_points",
    "curves",
    "figure_type",
    "findings_figure",
    "isotherms_figure",
    "map_figure",
    "resolve",
    "save_figure",
]

FIGURE_TYPES = ("png", "svg", "pdf")
DEFAULT_DPI = 100

#: Axis and colour-bar labels, with SI units (matplotlib mathtext).
LABELS = {
    "rho": r"density $\rho$ (kg m$^{-3}$)",
    "T": r"temperature $T$ (K)",
    "u": r"specific internal energy $u$ (J kg$^{-1}$)",
    "P": r"pressure $P$ (Pa)",
    "c": r"sound speed $c$ (m s$^{-1}$)",
    "s": r"specific entropy $s$ (J K$^{-1}$ kg$^{-1}$)",
}
NAMES = {
    "P": "pressure",
    "u": "specific internal energy",
    "c": "sound speed",
    "s": "specific entropy",
    "T": "temperature",
}
UNITS = {"T": "K", "u": r"J kg$^{-1}$"}

NONPOSITIVE_COLOUR = "0.62"  # grey: in none of the colour maps used for values
NONFINITE_COLOUR = "tab:red"
FINDINGS_NONPOSITIVE_COLOUR = "#c6dbef"  # pale blue under the grey findings map
MARKERS = ("o", "s", "^", "v", "D", "P", "X", "*", "<", ">")


# --- shared drawing --------------------------------------------------------------------------------
def _num(value: float) -> str:
    """A number for a label: plain when short, else mantissa x 10^exponent (mathtext)."""
    if value == 0 or not np.isfinite(value):
        return f"{value:g}"
    if 1e-2 <= abs(value) < 1e4:
        return f"{value:.4g}"
    mantissa, exponent = f"{value:.2e}".split("e")
    mantissa = mantissa.rstrip("0").rstrip(".")
    power = rf"10^{{{int(exponent)}}}"
    return f"${power}$" if mantissa == "1" else rf"${mantissa}\times{power}$"


def _new_figure(width: float = 6.4, height: float = 4.8) -> Figure:
    return Figure(figsize=(width, height), layout="constrained")


def log_norm(positive: FloatArray) -> tuple[LogNorm, str]:
    """The log colour scale of positive values (see :func:`eostool.plot.data.colour_range`), and
    which ends the colour bar extends past."""
    lo, hi, extend = data.colour_range(positive)
    return LogNorm(lo, hi), extend


def _symlog_ticks(linthresh: float, top: float) -> list[float]:
    """Colour-bar ticks of a symmetric log scale: 0 and the decades above the linear band."""
    decades = 10.0 ** np.arange(np.floor(np.log10(linthresh)) + 1, np.floor(np.log10(top)) + 1)
    return [*(-decades[::-1]), 0.0, *decades]


def _draw_mesh(
    fig: Figure,
    ax: Any,
    x: FloatArray,
    y: FloatArray,
    values: FloatArray,
    *,
    label: str,
    var: str = "values",
    cmap: Any = "viridis",
    norm: Normalize | None = None,
    levels: int | Sequence[float] | None = None,
    nonpositive_colour: str = NONPOSITIVE_COLOUR,
    nonfinite_label: str = "NaN or inf",
    nonfinite_colour: str = NONFINITE_COLOUR,
    extend: str = "neither",
) -> list[Any]:
    """Draw ``values`` (shape (len(x), len(y))) as cells around the nodes, with a colour bar.

    With the default log colour scale non-positive values get a colour and legend entry of their own;
    non-finite values always do. Returns the legend handles. Gids: "values", "nonpositive",
    "nonfinite", "contours".
    """
    finite = np.isfinite(values)
    shown = finite & (values > 0) if norm is None else finite
    if norm is None:
        norm, extend = log_norm(values[shown])
    ex, ey = data.edges(x), data.edges(y)
    mesh = ax.pcolormesh(ex, ey, np.ma.masked_where(~shown, values).T, cmap=cmap, norm=norm, rasterized=True)
    mesh.set_gid("values")
    bar = fig.colorbar(mesh, ax=ax, label=label, extend=extend)
    if isinstance(norm, SymLogNorm):
        bar.set_ticks(_symlog_ticks(norm.linthresh, norm.vmax))
    handles = []
    layers = [
        (finite & ~shown, nonpositive_colour, "nonpositive", f"${var}$ ≤ 0"),
        (~finite, nonfinite_colour, "nonfinite", nonfinite_label),
    ]
    for mask, colour, gid, text in layers:
        if mask.any():
            layer = ax.pcolormesh(
                ex,
                ey,
                np.ma.masked_where(~mask, np.zeros(values.shape)).T,
                cmap=ListedColormap([colour]),
                rasterized=True,
            )
            layer.set_gid(gid)
            handles.append(Patch(facecolor=colour, label=f"{text} ({int(mask.sum())} points)"))
    if levels is not None:
        _draw_contours(ax, x, y, np.ma.masked_where(~shown, values), norm, levels)
    return handles


def _draw_contours(
    ax: Any,
    x: FloatArray,
    y: FloatArray,
    masked: np.ma.MaskedArray,
    norm: Normalize,
    levels: int | Sequence[float],
) -> None:
    # white lines with a dark edge read on every colour of the map
    halo = [patheffects.withStroke(linewidth=2.0, foreground="0.15")]
    chosen = data.contour_levels(norm.vmin, norm.vmax, levels, log=isinstance(norm, LogNorm))
    contours = ax.contour(x, y, masked.T, levels=chosen, colors="white", linewidths=0.8)
    contours.set(path_effects=halo)
    contours.set_gid("contours")
    for label in ax.clabel(contours, fontsize=8, fmt=_num, colors="black"):
        label.set_path_effects([patheffects.withStroke(linewidth=2.0, foreground="white")])


def _draw_extent(
    ax: Any, table: Any, plane: str, y_floor: float, ls: str = "--", label: str = "table grid extent"
) -> list[Any]:
    """Outline the table's grid on an evaluated figure (gid "extent"); returns the legend handle.

    In (rho, u) a SESAME-style grid covers the band between its lowest and highest isotherms."""
    if isinstance(table, SesameTable) and plane == RHO_U:
        rho = np.asarray(table.rho)
        keep = rho > 0
        lower = np.maximum(np.asarray(table.u)[keep, 0], y_floor)
        upper = np.maximum(np.asarray(table.u)[keep, -1], y_floor)
        xs = np.concatenate([rho[keep], rho[keep][::-1], rho[keep][:1]])
        ys = np.concatenate([lower, upper[::-1], lower[:1]])
    else:
        ext = data.extent(table, plane)
        if ext is None:
            return []
        xs = np.array([ext[0], ext[1], ext[1], ext[0], ext[0]])
        ys = np.array([ext[2], ext[2], ext[3], ext[3], ext[2]])
    ax.plot(xs, ys, color="white", lw=2.4, gid="extent-halo")
    ax.plot(xs, ys, color="black", lw=1.2, ls=ls, gid="extent")
    return [Line2D([], [], color="black", ls=ls, lw=1.2, label=label)]


def _log_axes(ax: Any, plane: str, win: Window | None = None) -> None:
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(LABELS["rho"])
    ax.set_ylabel(LABELS[data.y_name(plane)])
    if win is not None:
        ax.set_xlim(win[0], win[1])
        ax.set_ylim(win[2], win[3])


def _legend_below(ax: Any, handles: list[Any], ncols: int = 2) -> None:
    if handles:
        ax.legend(
            handles=handles,
            loc="upper center",
            bbox_to_anchor=(0.5, -0.13),
            ncols=ncols,
            fontsize="small",
            frameon=False,
        )


def _text_entry(text: str) -> Patch:
    """A legend line with no symbol, for notes."""
    return Patch(facecolor="none", edgecolor="none", label=text)


# --- map -------------------------------------------------------------------------------------------
def map_figure(
    source: Any,
    var: str = "P",
    *,
    plane: str | None = None,
    rho_range: Range = None,
    T_range: Range = None,
    u_range: Range = None,
    levels: int | Sequence[float] | None = None,
    title: str | None = None,
    resolution: int = DEFAULT_RESOLUTION,
) -> Figure:
    """A colour map of ``var`` (P, u, c, s or T) over (rho, T) or (rho, u): log axes, log colours.

    SESAME-style tables are drawn from their own nodes in (rho, T) (their default plane), HM80 tables
    from theirs in (rho, u) for P and T. Anything else is evaluated by the core on a ``resolution`` x
    ``resolution`` log grid, with the table's grid extent outlined. Non-positive values are grey,
    NaN/inf red, each with a legend entry. ``levels`` (a count, or values) adds contours.
    """
    src = resolve(source)
    data.check_var(var)
    plane = data.choose_plane(src, var, plane, T_range, u_range)
    y_range = T_range if plane == RHO_T else u_range
    fig = _new_figure()
    ax = fig.add_subplot()
    tabulated = data.table_values(src.table, plane, var)
    if tabulated is not None:
        nodes_x, nodes_y = data.table_nodes(src.table, plane)  # type: ignore[misc]
        x, y, values = data.select_nodes(
            src.label, nodes_x, nodes_y, tabulated, rho_range, y_range, data.y_name(plane)
        )
        win = data.node_window(x, y, rho_range, y_range)
        how = "table nodes"
    else:
        win = data.window(src, plane, rho_range, y_range)
        x = np.geomspace(win[0], win[1], resolution)
        y = np.geomspace(win[2], win[3], resolution)
        values = data.evaluate(src.eos, var, plane, x[:, None], y[None, :])
        how = "evaluated"
    handles = _draw_mesh(fig, ax, x, y, values, label=LABELS[var], var=var, levels=levels)
    if tabulated is None and src.table is not None:
        handles += _draw_extent(ax, src.table, plane, win[2] * 1e-3)
    _log_axes(ax, plane, win)
    _legend_below(ax, handles)
    ax.set_title(title or f"{src.label}: {NAMES[var]} ({how})", fontsize="medium")
    return fig


# --- isotherms -------------------------------------------------------------------------------------
def _set_value_scale(ax: Any, ys: list[FloatArray]) -> None:
    """Log y when every value is positive, else symmetric log with a line at zero: linear below the
    smallest non-zero magnitude (a power of ten, at most 12 decades under the largest)."""
    finite = [y[np.isfinite(y)] for y in ys]
    values = np.concatenate(finite) if finite else np.array([])
    if values.size == 0 or np.all(values > 0):
        ax.set_yscale("log")
        return
    magnitudes = np.abs(values[values != 0])
    big = float(magnitudes.max()) if magnitudes.size else 1.0
    small = float(magnitudes.min()) if magnitudes.size else 1.0
    linthresh = float(10 ** np.floor(np.log10(max(small, big * 1e-12))))
    ax.set_yscale("symlog", linthresh=linthresh, linscale=0.5)
    locator = SymmetricalLogLocator(linthresh=linthresh, base=10)
    locator.set_params(numticks=9)
    ax.yaxis.set_major_locator(locator)

    low, high = float(values.min()), float(values.max())
    # a factor of two beyond the data (in log terms), or the linear band when the data sit in it
    low = low * 2 if low < -linthresh else low / 2 if low > linthresh else -linthresh
    high = high * 2 if high > linthresh else high / 2 if high < -linthresh else linthresh
    ax.set_ylim(low, high)
    ax.axhline(0.0, color="0.5", lw=0.6, gid="zero")


def _draw_curves(ax: Any, found: list[Curve], colours: list[Any], ls: str, marker: str, prefix: str) -> None:
    for curve, colour in zip(found, colours, strict=True):
        ax.plot(
            curve.rho,
            curve.y,
            color=colour,
            ls=ls,
            lw=1.3,
            marker=marker if curve.at_nodes else "",
            ms=3,
            mew=0.7,
            mfc="none",
            gid=f"{prefix}{curve.kind}={curve.value!r}",
        )


def _value_text(curve: Curve) -> str:
    return f"${curve.kind}$ = {_num(curve.value)} {UNITS[curve.kind]}"


def _colours(count: int) -> list[Any]:
    """Colours rising with the curve's T or u (dark = cold)."""
    return list(colormaps["plasma"](np.linspace(0.0, 0.85, max(count, 1))))[:count]


def _curve_axes(ax: Any, var: str, found: list[Curve]) -> None:
    ax.set_xscale("log")
    _set_value_scale(ax, [c.y for c in found])
    ax.set_xlabel(LABELS["rho"])
    ax.set_ylabel(LABELS[var])


def isotherms_figure(
    source: Any,
    var: str = "P",
    *,
    T: Sequence[float] | None = None,
    u: Sequence[float] | None = None,
    rho_range: Range = None,
    title: str | None = None,
    resolution: int = 200,
) -> Figure:
    """``var`` (default P) against rho at chosen T (tables) or u (any material); see
    :func:`eostool.plot.data.curves`. Table nodes are marked; colour rises with T or u. The value
    axis is logarithmic, or symmetric-logarithmic when a curve reaches zero or below.
    Lines have gids ``curve:0:T=<value>`` (or ``u=``)."""
    src = resolve(source)
    found = curves(src, var, T=T, u=u, rho_range=rho_range, resolution=resolution)
    fig = _new_figure()
    ax = fig.add_subplot()
    colours = _colours(len(found))
    _draw_curves(ax, found, colours, "-", "o", "curve:0:")
    _curve_axes(ax, var, found)
    handles = [
        Line2D(
            [],
            [],
            color=col,
            marker="o" if c.at_nodes else "",
            mfc="none",
            ms=3,
            label=_value_text(c) + (" (interpolated)" if c.interpolated else ""),
        )
        for c, col in zip(found, colours, strict=True)
    ]
    ax.legend(handles=handles, fontsize="small")
    what = "isotherms" if found[0].kind == "T" else "at constant u"
    ax.set_title(title or f"{src.label}: {NAMES[var]} {what}", fontsize="medium")
    return fig


# --- compare ---------------------------------------------------------------------------------------
def compare_figure(
    first: Any,
    second: Any,
    var: str = "P",
    *,
    mode: str = "overlay",
    T: Sequence[float] | None = None,
    u: Sequence[float] | None = None,
    plane: str | None = None,
    rho_range: Range = None,
    T_range: Range = None,
    u_range: Range = None,
    levels: int | Sequence[float] | None = None,
    title: str | None = None,
    resolution: int = DEFAULT_RESOLUTION,
) -> Figure:
    """Two materials or tables compared, ``mode`` "overlay" or "difference".

    Overlay draws both sets of curves on one axes at the same T or u, the first (A) solid, the second
    (B) dashed. Difference maps (B - A) / |A| of ``var`` on a common grid (see
    :func:`eostool.plot.data.common_grid`): red where B is larger, blue where smaller, white equal.
    """
    a, b = resolve(first), resolve(second)
    if mode == "overlay":
        return _overlay(a, b, var, T, u, rho_range, title, resolution)
    if mode != "difference":
        msg = f"unknown compare mode {mode!r}; choose overlay or difference"
        raise PlotError(msg)
    data.check_var(var)
    both_rho_T = isinstance(a.table, SesameTable) and isinstance(b.table, SesameTable)
    if plane is None and T_range is None and u_range is None and var != "u":
        plane = RHO_T if both_rho_T and var != "T" else RHO_U
    plane = data.choose_plane(a, var, plane, T_range, u_range)
    y_range = T_range if plane == RHO_T else u_range
    x, y = data.common_grid(a, b, plane, rho_range, y_range, resolution)
    diff = data.relative_difference(data.values_on(a, var, plane, x, y), data.values_on(b, var, plane, x, y))
    finite = np.abs(diff[np.isfinite(diff)])
    top = float(np.clip(finite.max(), 1e-12, 10.0)) if finite.size else 1.0
    norm = SymLogNorm(linthresh=max(top * 1e-4, 1e-15), linscale=0.5, vmin=-top, vmax=top)
    beyond = (bool(np.nanmin(diff) < -top), bool(np.nanmax(diff) > top)) if finite.size else (0, 0)
    extend = {(True, True): "both", (True, False): "min", (False, True): "max"}.get(beyond, "neither")
    fig = _new_figure()
    ax = fig.add_subplot()
    label = f"relative difference of ${var}$: (B − A)/|A|"
    handles = _draw_mesh(
        fig,
        ax,
        x,
        y,
        diff,
        label=label,
        cmap="RdBu_r",
        norm=norm,
        levels=levels,
        nonfinite_label="undefined (A = 0, or NaN)",
        nonfinite_colour=NONPOSITIVE_COLOUR,  # red and blue mean larger and smaller here
        extend=extend,
    )
    on_nodes = [data.node_indices(src, plane, var, x, y) is not None for src in (a, b)]
    # a grid of table nodes shows its cells whole; an evaluated log grid ends at its window
    win = data.node_window(x, y, rho_range, y_range) if any(on_nodes) else (x[0], x[-1], y[0], y[-1])
    handles = [_text_entry(f"A: {a.label}"), _text_entry(f"B: {b.label}"), *handles]
    for name, src, ls, own in zip("AB", (a, b), ("--", ":"), on_nodes, strict=True):
        if src.table is not None and not own:
            handles += _draw_extent(ax, src.table, plane, win[2] * 1e-3, ls, f"grid of {name}")
    _log_axes(ax, plane, win)
    _legend_below(ax, handles)
    stats = (
        f"|B − A|/|A|: median {_num(float(np.median(finite)))}, max {_num(float(finite.max()))}"
        if finite.size
        else "no comparable points"
    )
    ax.set_title(title or f"{NAMES[var]}: B against A\n{stats}", fontsize="medium")
    return fig


def _overlay(
    a: PlotSource,
    b: PlotSource,
    var: str,
    T: Any,
    u: Any,
    rho_range: Range,
    title: str | None,
    resolution: int,
) -> Figure:
    kind = data.curve_kind(a, T, u)
    chosen = T if kind == "T" else u
    if chosen is None and isinstance(a.table, SesameTable) and kind == "T":
        chosen = data.pick_nodes(np.asarray(a.table.T))
        ext_b = data.extent(b.table, RHO_T)
        if ext_b is not None:
            chosen = [v for v in chosen if ext_b[2] <= v <= ext_b[3]] or chosen
    first = curves(a, var, rho_range=rho_range, resolution=resolution, **{kind: chosen})
    second = curves(b, var, rho_range=rho_range, resolution=resolution, **{kind: [c.value for c in first]})
    fig = _new_figure()
    ax = fig.add_subplot()
    colours = _colours(len(first))
    _draw_curves(ax, first, colours, "-", "o", "curve:0:")
    _draw_curves(ax, second, colours, "--", "s", "curve:1:")
    _curve_axes(ax, var, first + second)
    values = [Line2D([], [], color=col, label=_value_text(c)) for c, col in zip(first, colours, strict=True)]
    sources = [
        Line2D([], [], color="k", ls="-", marker="o", mfc="none", ms=3, label=a.label),
        Line2D([], [], color="k", ls="--", marker="s", mfc="none", ms=3, label=b.label),
    ]
    ax.add_artist(ax.legend(handles=values, fontsize="small", loc="upper left"))
    ax.legend(handles=sources, fontsize="small", loc="lower right")
    ax.set_title(title or f"{NAMES[var]}: {a.label} (solid), {b.label} (dashed)", fontsize="medium")
    return fig


# --- findings --------------------------------------------------------------------------------------
def findings_figure(
    source: Any,
    report: Any = None,
    *,
    var: str = "P",
    material: str | None = None,
    table: str | Path | None = None,
    data_dir: str | Path | None = None,
    rho_range: Range = None,
    T_range: Range = None,
    u_range: Range = None,
    title: str | None = None,
) -> Figure:
    """The table's ``var`` in grey, with the grid points ``eostool validate`` flags marked by check.

    ``source`` is a table file or a material name (its table from ``table`` or the data directory),
    validated here by ``validate_file(path, material=...)``; or, when a ``report`` (a ``FileReport``)
    is given, any table. SESAME-style tables are drawn in (rho, T), HM80 ones in (rho, u). The
    legend lists each check with its severity and point count, the findings without grid points,
    and how many flagged points sit at rho = 0 or T = 0 (off the log axes). Markers have gids
    ``finding:<check>``.
    """
    if report is None:
        path = data.table_file(source, table, data_dir)
        from eostool.validate import validate_file

        if material is None and path != Path(str(source)):
            material = str(source)  # a material name whose table this is
        report = validate_file(path, material=material)
        source, table = path, None
    src = resolve(source, table=table, material=material, data_dir=data_dir)
    plane = RHO_T if isinstance(src.table, SesameTable) else RHO_U
    data.choose_plane(src, var, plane, T_range, u_range)
    tabulated = data.table_values(src.table, plane, var)
    if tabulated is None:
        held = "P, u, c or s" if plane == RHO_T else "P or T"
        msg = f"{src.label}: findings are drawn on the table's own {held}, not {var}"
        raise PlotError(msg)
    y_range = T_range if plane == RHO_T else u_range
    nodes_x, nodes_y = data.table_nodes(src.table, plane)  # type: ignore[misc]
    x, y, values = data.select_nodes(
        src.label, nodes_x, nodes_y, tabulated, rho_range, y_range, data.y_name(plane)
    )
    fig = _new_figure(6.4, 5.6)
    ax = fig.add_subplot()
    greys = ListedColormap(colormaps["Greys"](np.linspace(0.12, 0.75, 256)))
    handles = _draw_mesh(
        fig,
        ax,
        x,
        y,
        values,
        label=LABELS[var],
        var=var,
        cmap=greys,
        nonpositive_colour=FINDINGS_NONPOSITIVE_COLOUR,
    )
    groups, pointless = data.group_findings(report)
    off_axes: set[tuple[int, int]] = set()
    visible_nodes = max(x.size * y.size, 1)
    # the commonest checks go underneath, in small markers; the rarest on top, in large ones
    ranked = sorted(enumerate(groups.items()), key=lambda item: -len(item[1][1]))
    marks = {}
    for rank, (k, ((check, severity), indices)) in enumerate(ranked):
        px, py = nodes_x[indices[:, 0]], nodes_y[indices[:, 1]]
        visible = (px > 0) & (py > 0)
        off_axes |= {(int(i), int(j)) for i, j in indices[~visible]}
        share = visible.sum() / visible_nodes
        marks[k] = ax.scatter(
            px[visible],
            py[visible],
            s=6 if share > 0.3 else 14 if share > 0.05 else 28,
            marker=MARKERS[k % len(MARKERS)],
            color=f"C{k % 10}",
            edgecolors="black",
            linewidths=0.3 if share > 0.3 else 0.5,
            zorder=3 + rank,
            gid=f"finding:{check}",
            label=f"{check} ({severity}): {len(indices)} points",
        )
    handles += [marks[k] for k in sorted(marks)]  # the legend in the report's order
    _log_axes(ax, plane, data.node_window(x, y, rho_range, y_range))
    if pointless:
        handles.append(_text_entry("without grid points: " + ", ".join(pointless)))
    if off_axes:
        handles.append(_text_entry(f"{len(off_axes)} flagged points at ρ = 0 or T = 0 (off the axes)"))
    if not groups:
        handles.append(_text_entry("no finding concerns grid points"))
    _legend_below(ax, handles, ncols=1)
    status = getattr(report, "status", "?")
    ax.set_title(title or f"{src.label}: validate says {status}", fontsize="medium")
    return fig


# --- coverage --------------------------------------------------------------------------------------
def coverage_figure(
    *sources: Any,
    rho_range: Range = None,
    T_range: Range = None,
    u_range: Range = None,
    title: str | None = None,
) -> Figure:
    """Where the grid nodes of one or more tables lie, in the (rho, T) and (rho, u) planes
    (see :func:`eostool.plot.data.coverage_points`). Point sets have gids ``nodes:<k>:<plane>``."""
    if not sources:
        raise PlotError("coverage needs at least one table")
    resolved = [resolve(s) for s in sources]
    ranges = {RHO_T: data.check_range("T", T_range), RHO_U: data.check_range("u", u_range)}
    rho_range = data.check_range("rho", rho_range)
    fig = _new_figure(10.0, 4.6 + 0.25 * len(resolved))
    axes = fig.subplots(1, 2)
    # filled dots for the first table, crosses over them for the next: overlapping grids stay legible
    styles = [{"marker": "o", "lw": 0, "alpha": 0.8}, {"marker": "+", "lw": 0.9}, {"marker": "x", "lw": 0.9}]
    for k, src in enumerate(resolved):
        points = coverage_points(src)
        for ax, plane in zip(axes, PLANES, strict=True):
            px, py = points[plane]
            size = 14 if px.size < 2000 else 5 if px.size < 20000 else 0.5
            ax.scatter(
                px,
                py,
                s=size * (2 if k else 1),
                color=f"C{k % 10}",
                gid=f"nodes:{k}:{plane}",
                label=f"{src.label}: {px.size} of {data.num_nodes(src.table)} nodes",
                **styles[k % len(styles)],
            )
    for ax, plane in zip(axes, PLANES, strict=True):
        _log_axes(ax, plane)
        if rho_range:
            ax.set_xlim(*rho_range)
        if ranges[plane]:
            ax.set_ylim(*ranges[plane])
        ax.legend(
            fontsize="small", markerscale=2, loc="upper center", bbox_to_anchor=(0.5, -0.13), frameon=False
        )
        ax.set_title("nodes in (ρ, T)" if plane == RHO_T else "nodes in (ρ, u)", fontsize="medium")
    fig.suptitle(title or "grid coverage: " + ", ".join(s.label for s in resolved), fontsize="medium")
    return fig


# --- output ----------------------------------------------------------------------------------------
def figure_type(path: str | Path) -> str:
    """The figure type (png, svg or pdf) a file name asks for; another suffix is a PlotError."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FIGURE_TYPES:
        msg = f"{path}: cannot tell the figure type from the suffix; use .png, .svg or .pdf"
        raise PlotError(msg)
    return suffix


def save_figure(
    fig: Figure,
    path: str | Path,
    *,
    dpi: int = DEFAULT_DPI,
    force: bool = False,
    inputs: Sequence[str | Path] = (),
) -> Path:
    """Write ``fig`` to ``path`` (type from the suffix) via a temporary name renamed into place;
    an existing file is replaced only with ``force``. SVG and PDF carry no date, so that drawing the
    same figure again gives the same file."""
    kind = figure_type(path)
    metadata = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}.get(kind)
    with atomic_path(path, force=force, inputs=inputs) as tmp:  # never over an input
        fig.savefig(tmp, format=kind, dpi=dpi, metadata=metadata)
    return Path(path)
