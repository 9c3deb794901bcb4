"""Figures about a table file rather than its physics: where ``eostool validate`` flags it, and where
its grid nodes lie. Units are SI (rho kg/m^3, T K, u J/kg)."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from eostool.errors import UnsupportedError
from eostool.model import SesameTable
from eostool.plot import data, draw, regions
from eostool.plot.data import PLANES, RHO_T, RHO_U, FloatArray, PlotError, Range, resolve

MARKERS = ("o", "s", "^", "v", "D", "P", "X", "*", "<", ">")
FINDINGS_FLOOR_COLOUR = "#c6dbef"  # pale blue under the grey findings map
PLACEHOLDER_COLOUR = "0.45"


# --- findings --------------------------------------------------------------------------------------
def _split_findings(report: Any, shape: tuple[int, int]) -> tuple[dict[tuple[str, str], Any], list[str]]:
    """Located findings' indices by (check, severity); the file-wide ones as lines of text."""
    located: dict[tuple[str, str], list[Any]] = {}
    file_wide: list[str] = []
    for finding in report.findings:
        indices = np.asarray(getattr(finding, "indices", ()), dtype=np.int64).reshape(-1, 2)
        key = (finding.check, finding.severity)
        if regions.is_file_wide(indices, shape):
            message = str(getattr(finding, "message", "")).split(";")[0].split(": SWIFT")[0]
            line = f"{key[0]} ({key[1]}): {message}" if message else f"{key[0]} ({key[1]})"
            if line not in file_wide:
                file_wide.append(textwrap.shorten(line, 110, placeholder=" …"))
        else:
            located.setdefault(key, []).append(indices)
    return {k: np.unique(np.concatenate(v), axis=0) for k, v in located.items()}, file_wide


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
    figsize: Sequence[float] | None = None,
    style: str | None = None,
) -> Figure:
    """The table's ``var`` in grey, with the grid points ``eostool validate`` flags marked by check.

    ``source`` is a table file or a material name (its table from ``table`` or the data directory),
    validated here by ``validate_file(path, material=...)``; or, when a ``report`` (a ``FileReport``)
    is given, any table. Findings about the file as a whole (no points, whole grid lines, or half
    the nodes and more) are listed as text under the axes; only located ones are marked, rarest on
    top. Markers have gids ``finding:<check>``.
    """
    title = draw.check_title(title)
    with draw.styled(style):
        if report is None:
            path = data.table_file(source, table, data_dir)
            from eostool.validate import validate_file

            if material is None and path != Path(str(source)):
                material = str(source)  # a material name whose table this is
            report = validate_file(path, material=material)
            source, table = path, None
        src = resolve(source, table=table, material=material, data_dir=data_dir)
        fig = _findings(src, report, var, rho_range, T_range, u_range, title, figsize)
        fig.eostool_style = style  # type: ignore[attr-defined]
    return fig


def _findings(
    src: Any,
    report: Any,
    var: str,
    rho_range: Range,
    T_range: Range,
    u_range: Range,
    title: str | None,
    figsize: Any,
) -> Figure:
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
    located, file_wide = _split_findings(report, tabulated.shape)
    fig = draw.new_figure(figsize, (6.4, 5.2 + 0.17 * len(file_wide)))
    ax = fig.add_subplot()
    greys = ListedColormap(colormaps["Greys"](np.linspace(0.12, 0.75, 256)))
    handles, _ = draw.draw_mesh(
        fig,
        ax,
        x,
        y,
        values,
        label=draw.LABELS[var],
        var=var,
        cmap=greys,
        nonfinite_colour=FINDINGS_FLOOR_COLOUR,
    )
    marks, off_axes = _mark_findings(ax, located, nodes_x, nodes_y, max(x.size * y.size, 1))
    handles += marks
    draw.log_axes(ax, plane, data.node_window(x, y, rho_range, y_range))
    if off_axes:
        handles.append(draw.text_entry(f"{len(off_axes)} flagged points at ρ = 0 or T = 0 (off the axes)"))
    if not located:
        handles.append(draw.text_entry("no finding concerns single grid points"))
    draw.legend_below(ax, handles, ncols=1)
    if file_wide:
        lines = ["About the whole file:", *file_wide]
        fig.text(0.01, 0.005, "\n".join(lines), fontsize="x-small", va="bottom", ha="left", gid="file-wide")
        fig.get_layout_engine().set(rect=(0, 0.03 + 0.025 * len(lines), 1, 1 - 0.03 - 0.025 * len(lines)))
    status = getattr(report, "status", "?")
    ax.set_title(title or f"{src.label}: validate says {status}", fontsize="medium")
    return fig


def _mark_findings(
    ax: Any, located: dict[tuple[str, str], Any], nodes_x: FloatArray, nodes_y: FloatArray, visible_nodes: int
) -> tuple[list[Any], set[tuple[int, int]]]:
    """Mark each located finding's nodes (the commonest underneath, in small markers; the rarest on
    top, in large ones); returns the legend handles in the report's order and the nodes off the axes."""
    off_axes: set[tuple[int, int]] = set()
    ranked = sorted(enumerate(located.items()), key=lambda item: -len(item[1][1]))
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
            rasterized=visible.sum() > 2000,
        )
    return [marks[k] for k in sorted(marks)], off_axes


# --- coverage --------------------------------------------------------------------------------------
def coverage_nodes(source: Any) -> dict[str, tuple[FloatArray, FloatArray, Any]]:
    """The table's nodes in each plane with a mask of placeholder nodes: ``{plane: (rho, y, placeholder)}``.

    SESAME-style: the (rho_i, T_j) grid and the (rho_i, u_ij) it maps to; HM80: the (rho_i, u_j) grid
    and the (rho_i, T_ij) it maps to. Placeholders are nodes whose mapped value is the table's floor or
    placeholder, or that lie on a T = 0 (or u = 0) grid line; points with a non-positive or non-finite
    coordinate are dropped.
    """
    src = resolve(source)
    table = src.table
    if table is None:
        msg = f"{src.label} is a model without a table: it has no grid to show"
        raise UnsupportedError(msg)
    if isinstance(table, SesameTable):
        rho, grid_y, mapped = np.asarray(table.rho), np.asarray(table.T), np.asarray(table.u)
        grid_plane, mapped_plane = RHO_T, RHO_U
    else:
        rho, grid_y, mapped = np.exp(table.log_rho), np.exp(table.log_u), np.asarray(table.T)
        grid_plane, mapped_plane = RHO_U, RHO_T
    grid_rho, grid_yy = np.meshgrid(rho, grid_y, indexing="ij")
    mapped_rho = np.broadcast_to(rho[:, None], mapped.shape)
    placeholder = regions.special(mapped).floor | (grid_y[None, :] <= 0)
    out = {}
    for plane, px, py in ((grid_plane, grid_rho, grid_yy), (mapped_plane, mapped_rho, mapped)):
        keep = np.isfinite(py) & (py > 0) & (px > 0)
        out[plane] = (px[keep], py[keep], placeholder[keep])
    return out


def coverage_figure(
    *sources: Any,
    rho_range: Range = None,
    T_range: Range = None,
    u_range: Range = None,
    title: str | None = None,
    figsize: Sequence[float] | None = None,
    style: str | None = None,
) -> Figure:
    """Where the grid nodes of one or more tables lie, in the (rho, T) and (rho, u) planes: one small
    marker per node (rasterised), each table its own colour and marker; placeholder nodes (see
    :func:`coverage_nodes`) set apart in grey in a band under the rest. Point sets have gids
    ``nodes:<k>:<plane>`` (and ``placeholders:<k>:<plane>``)."""
    if not sources:
        raise PlotError("coverage needs at least one table")
    title = draw.check_title(title)
    with draw.styled(style):
        resolved = [resolve(s) for s in sources]
        ranges = {RHO_T: data.check_range("T", T_range), RHO_U: data.check_range("u", u_range)}
        rho_range = data.check_range("rho", rho_range)
        fig = draw.new_figure(figsize, (10.0, 4.6 + 0.25 * len(resolved)))
        fig.eostool_style = style  # type: ignore[attr-defined]
        axes = fig.subplots(1, 2)
        points = [coverage_nodes(src) for src in resolved]
        for plane in PLANES:
            if not any(p[plane][0].size for p in points):
                y = data.y_name(plane)
                msg = f"{', '.join(s.label for s in resolved)}: no nodes with positive rho and {y} to draw"
                raise PlotError(msg)
        for ax, plane in zip(axes, PLANES, strict=True):
            _coverage_panel(ax, plane, resolved, [p[plane] for p in points], rho_range, ranges[plane])
        fig.suptitle(title or "grid coverage: " + ", ".join(s.label for s in resolved), fontsize="medium")
    return fig


def _coverage_panel(
    ax: Any, plane: str, sources: list[Any], points: list[Any], rho_range: Range, y_range: Range
) -> None:
    draw.log_axes(ax, plane)
    real = [py[~ph] for _, py, ph in points if (~ph).any()]
    lo = min(float(r.min()) for r in real) if real else None
    hi = max(float(r.max()) for r in real) if real else None
    band = None
    if lo is not None and any(ph.any() for _, _, ph in points):
        span = np.log10(hi / lo) if hi > lo else 1.0
        band = (lo / 10 ** (0.12 * span), lo / 10 ** (0.04 * span))
        ax.axhspan(*band, color="0.92", zorder=0, gid=f"placeholder-band:{plane}")
    markers = ("o", "s", "D", "^")
    for k, (src, (px, py, ph)) in enumerate(zip(sources, points, strict=True)):
        total = data.num_nodes(src.table)
        size = 6.0 if px.size < 3000 else 1.5 if px.size < 40000 else 0.6
        ax.scatter(
            px[~ph],
            py[~ph],
            s=size,
            marker=markers[k % 4],
            color=f"C{k % 10}",
            alpha=0.6 if k else 0.8,
            linewidths=0,
            rasterized=True,
            gid=f"nodes:{k}:{plane}",
            zorder=2 + k,
            label=f"{src.label}: {int((~ph).sum())} of {total} nodes",
        )
        if ph.any() and band is not None:
            y_band = np.full(int(ph.sum()), np.sqrt(band[0] * band[1]))
            ax.scatter(
                px[ph],
                y_band,
                s=size,
                marker="x" if px.size < 3000 else "o",
                color=PLACEHOLDER_COLOUR,
                linewidths=0.6 if px.size < 3000 else 0,
                rasterized=True,
                gid=f"placeholders:{k}:{plane}",
                label=f"{src.label}: {int(ph.sum())} placeholder nodes (in the grey band)",
            )
    if lo is not None:
        bottom = band[0] / 1.5 if band else lo / 1.5
        ax.set_ylim(bottom, hi * 1.5)
    if rho_range:
        ax.set_xlim(*rho_range)
    if y_range:
        ax.set_ylim(*y_range)
    handles = [
        _legend_marker(c, markers)
        for c in ax.collections
        if str(c.get_gid()).startswith(("nodes:", "placeholders:"))
    ]
    if band:
        handles.append(Patch(facecolor="0.92", label="placeholder band"))
    ax.legend(
        handles=handles, fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False
    )
    ax.set_title("nodes in (ρ, T)" if plane == RHO_T else "nodes in (ρ, u)", fontsize="medium")


def _legend_marker(points: Any, markers: Sequence[str]) -> Line2D:
    """A legend symbol of readable size for a set of (tiny) node markers."""
    placeholder = str(points.get_gid()).startswith("placeholders:")
    k = int(str(points.get_gid()).split(":")[1])
    colour = PLACEHOLDER_COLOUR if placeholder else f"C{k % 10}"
    marker = "x" if placeholder else markers[k % len(markers)]
    return Line2D([], [], ls="", marker=marker, color=colour, ms=5, label=points.get_label())
