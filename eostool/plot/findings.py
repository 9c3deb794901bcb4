"""``plot findings``: where ``eostool validate`` flags a table, on the table's own values in grey.

The grey map and each check flagging many nodes are drawn as images made at the output's resolution
(:mod:`eostool.plot.raster`), so that a 680k-node ANEOS table draws in a fraction of a second. When
more than three such checks overlap, each gets its own small panel (small multiples); checks of few
nodes are markers on the first panel. Analytic materials are tabulated on the fly
(:mod:`eostool.plot.analytic`). Units are SI (rho kg/m^3, T K, u J/kg).
"""

from __future__ import annotations

import re
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps, rcParams
from matplotlib.cm import ScalarMappable
from matplotlib.colors import ListedColormap, to_rgba
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import LogFormatterSciNotation, LogLocator, NullLocator

from eostool.model import SesameTable
from eostool.plot import analytic, data, draw, panels, regions
from eostool.plot.data import RHO_T, RHO_U, FloatArray, PlotError, Range, resolve
from eostool.plot.raster import CellRaster

MARKERS = ("o", "s", "^", "v", "D", "P", "X", "*", "<", ">")
FINDINGS_FLOOR_COLOUR = "#c6dbef"  # pale blue under the grey findings map
#: Okabe-Ito colours (colour-blind safe), then two of Tol's, for the checks, in the report's order.
FINDING_COLOURS = (
    *("#e69f00", "#56b4e9", "#009e73", "#f0e442", "#0072b2", "#d55e00", "#cc79a7", "#000000"),
    *("#882255", "#44aa99"),  # two of Paul Tol's, for the ninth and tenth check
)
#: A check flagging more nodes than this is drawn as shaded cells (more markers would bury the map).
DENSE_FINDING = 50
#: More overlapping dense checks than this get one small panel each (mixed colours cannot be told apart).
MAX_SHADED_TOGETHER = 3
PANEL_COLUMNS = 3


@dataclass
class Check:
    """One located check: its report order ``k``, name, severity and flagged nodes [n, 2]."""

    k: int
    name: str
    severity: str
    indices: Any
    visible: Any  # the flagged nodes with rho > 0 and y > 0 (on the log axes)

    @property
    def colour(self) -> str:
        return FINDING_COLOURS[self.k % len(FINDING_COLOURS)]

    @property
    def label(self) -> str:
        return f"{self.name} ({self.severity}): {len(self.indices)} points"

    @property
    def dense(self) -> bool:
        return len(self.visible) > DENSE_FINDING


def split_findings(report: Any, shape: tuple[int, int]) -> tuple[dict[tuple[str, str], Any], list[str]]:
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
    return {k: regions.unique_nodes(np.concatenate(v), shape) for k, v in located.items()}, file_wide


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
    validated here by ``validate_file(path, material=...)``; an analytic material (Tillotson) is
    tabulated on :func:`eostool.plot.analytic.default_grid` and that table validated; or, when a
    ``report`` (a ``FileReport``) is given, any table. Findings about the file as a whole (no points,
    whole grid lines, or half the nodes and more) are listed as text; located ones are marked: a
    check of more than DENSE_FINDING points as cells in its colour, a rarer one as markers on top.
    More than MAX_SHADED_TOGETHER dense checks that overlap get one panel each, the rare ones marked
    on the first. Marks have gids ``finding:<check>``, the grey map ``values``.
    """
    title = draw.check_title(title)
    with draw.styled(style):
        if report is None and analytic.is_analytic(source):
            src = analytic.tabulated(source, table, data_dir)
            report = analytic.validated(src)
        else:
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
    title: Any,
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
    located, file_wide = split_findings(report, tabulated.shape)
    checks = [
        Check(k, name, severity, idx, idx[(nodes_x[idx[:, 0]] > 0) & (nodes_y[idx[:, 1]] > 0)])
        for k, ((name, severity), idx) in enumerate(located.items())
    ]
    grid = _Grid(nodes_x, nodes_y, x, y)
    dense = [c for c in checks if c.dense]
    shaded = np.zeros((x.size, y.size), np.int64)  # how many dense checks flag a node
    for check in dense:
        shaded += grid.mask(check.visible)
    together = len(dense) <= MAX_SHADED_TOGETHER or not (shaded > 1).any()
    window = data.node_window(x, y, rho_range, y_range)
    status = getattr(report, "status", "?")
    default_title = f"{src.label}: validate says {status}"
    colours, norm, extend, handles = value_colours(values, var)
    on_axes = (nodes_x[:, None] > 0) & (nodes_y[None, :] > 0)
    off_axes = np.zeros(on_axes.shape, bool)
    for check in checks:
        off_axes[check.indices[:, 0], check.indices[:, 1]] = True
    off_axes = int((off_axes & ~on_axes).sum())
    lines = ["About the whole file:", *file_wide] if file_wide else []
    mappable = ScalarMappable(norm=norm, cmap=GREYS)
    if together:
        fig = draw.new_figure(figsize, (6.4, 5.2 + 0.17 * len(file_wide)))
        axes = [fig.add_subplot()]
        bar = fig.colorbar(mappable, ax=axes[0], label=draw.LABELS[var], extend=extend)
    else:
        entries = len(handles) + len(checks) + bool(off_axes)
        layout = panels.panel_grid(len(dense) + 1, PANEL_COLUMNS, -(-entries // 2), len(lines), figsize)
        fig, axes = layout.fig, layout.axes
        bar = fig.colorbar(mappable, cax=layout.bar_axes, label=draw.LABELS[var], extend=extend)
    bar.solids.set_rasterized(True)
    colours = np.round(colours * 255).astype(np.uint8)  # once for every panel
    shown = np.ma.masked_invalid(_shown(values))
    grey: dict[Any, Any] = {}  # the panels share one size and window: the grey map's pixels are made once
    for ax in axes:
        ax.add_artist(grid.raster(ax, colours=colours, cells=shown, gid="values", cache=grey))
        draw.log_axes(ax, plane, window)
    _plain_decades([bar.ax.yaxis, *(axis for ax in axes for axis in (ax.xaxis, ax.yaxis))])
    marks: dict[int, Any] = {}
    for check in checks:
        if check.dense and together:
            ax = axes[0]
            ax.add_artist(
                grid.raster(ax, mask=grid.mask(check.visible), colour=check.colour, alpha=0.5, zorder=3)
            )
            ax.artists[-1].set_gid(f"finding:{check.name}")
            label = check.label + " (shaded cells)"
            marks[check.k] = Patch(facecolor=check.colour, alpha=0.5, edgecolor=check.colour, label=label)
        elif check.dense:
            ax = axes[1 + dense.index(check)]
            ax.add_artist(grid.raster(ax, mask=grid.mask(check.visible), colour=check.colour, zorder=3))
            ax.artists[-1].set_gid(f"finding:{check.name}")
            _panel_title(ax, check.label)
            _ring_if_small(ax, check, nodes_x, nodes_y, window)
            marks[check.k] = Patch(facecolor=check.colour, edgecolor="0.3", lw=0.5, label=check.label)
        else:
            marks[check.k] = _markers(axes[0], check, nodes_x, nodes_y)
    handles += [marks[k] for k in sorted(marks)]
    if off_axes:
        handles.append(draw.text_entry(f"{off_axes} flagged points at ρ = 0 or T = 0 (off the axes)"))
    if not checks:
        handles.append(draw.text_entry("no finding concerns single grid points"))
    if together and (shaded > 1).any():
        overlap = int((shaded > 1).sum())
        handles.append(draw.text_entry(f"where shaded checks overlap ({overlap} cells), their colours mix"))
    if together:
        draw.legend_below(axes[0], handles, ncols=1)
        axes[0].set_title(title or default_title, fontsize="medium")
    else:
        for n, ax in enumerate(axes):  # tick labels and axis labels on the outer panels only
            below = n + PANEL_COLUMNS < len(axes)
            ax.tick_params(labelbottom=not below, labelleft=n % PANEL_COLUMNS == 0)
            ax.set_xlabel("" if below else ax.get_xlabel())
            ax.set_ylabel(ax.get_ylabel() if n % PANEL_COLUMNS == 0 else "")
            for axis in (ax.xaxis, ax.yaxis):  # no minor ticks: a blur on small panels, and slow
                axis.set_minor_locator(NullLocator())
        rare = [c for c in checks if not c.dense]
        _panel_title(axes[0], "rare checks, as markers" if rare else "the table")
        fig.legend(
            handles=handles,
            loc="upper center",
            bbox_to_anchor=(0.5, layout.legend_top),
            ncols=2,
            fontsize="small",
            frameon=False,
        )
        default_title += f" ({len(dense)} checks flag many points: one panel each)"
        fig.suptitle(title or default_title, y=1 - 0.12 / fig.get_figheight(), va="top")
    if lines:
        fig.text(0.01, 0.005, "\n".join(lines), fontsize="x-small", va="bottom", ha="left", gid="file-wide")
    if lines and together:
        fig.get_layout_engine().set(rect=(0, 0.03 + 0.025 * len(lines), 1, 1 - 0.03 - 0.025 * len(lines)))
    fig.eostool_panels = axes  # type: ignore[attr-defined]
    return fig


GREYS = ListedColormap(colormaps["Greys"](np.linspace(0.12, 0.75, 256)))


def _shown(values: FloatArray) -> FloatArray:
    """``values`` with what the grey scale does not show (floors, <= 0, non-finite) as NaN."""
    return np.where(regions.special(values).physical, values, np.nan)


def value_colours(values: FloatArray, var: str) -> tuple[Any, Any, str, list[Any]]:
    """RGBA per node [i_x, i_y, 4] of ``values`` on the grey log scale, the floor or placeholder,
    values <= 0 and non-finite ones in their own colours; with the norm, the colour bar's extension
    and legend entries for those colours (as :func:`eostool.plot.draw.draw_mesh` draws them)."""
    found = regions.special(values)
    norm, extend = draw.log_norm(values[found.physical])
    with np.errstate(all="ignore"):
        rgba = GREYS(norm(np.where(found.physical, values, norm.vmin)))
    rgba[~found.physical] = (0.0, 0.0, 0.0, 0.0)
    handles = []
    layers = [
        (found.floor, draw.FLOOR_COLOUR, draw._floor_text(var, found)),
        (found.nonpositive, draw.NONPOSITIVE_COLOUR, f"${var}$ ≤ 0"),
        (found.nonfinite, FINDINGS_FLOOR_COLOUR, "NaN or inf"),
    ]
    for mask, colour, text in layers:
        if mask.any():
            rgba[mask] = to_rgba(colour)
            handles.append(
                Patch(facecolor=colour, edgecolor="0.3", lw=0.5, label=f"{text} ({int(mask.sum())} points)")
            )
    return rgba, norm, extend, handles


class _Grid:
    """The drawn nodes (x, y: the positive ones in range) within the table's grid (nodes_x, nodes_y)."""

    def __init__(self, nodes_x: FloatArray, nodes_y: FloatArray, x: FloatArray, y: FloatArray) -> None:
        self.row = np.full(nodes_x.size, -1)
        self.row[np.isin(nodes_x, x)] = np.arange(x.size)
        self.col = np.full(nodes_y.size, -1)
        self.col[np.isin(nodes_y, y)] = np.arange(y.size)
        self.x_edges, self.y_edges = data.edges(x), data.edges(y)

    def mask(self, indices: Any) -> Any:
        """[i_x, i_y] of the drawn nodes: True at those of ``indices`` (table indices [n, 2])."""
        out = np.zeros((self.x_edges.size - 1, self.y_edges.size - 1), bool)
        i, j = self.row[indices[:, 0]], self.col[indices[:, 1]]
        keep = (i >= 0) & (j >= 0)
        out[i[keep], j[keep]] = True
        return out

    def raster(self, ax: Any, **kwargs: Any) -> CellRaster:
        gid = kwargs.pop("gid", None)
        image = CellRaster(ax, self.x_edges, self.y_edges, zorder=kwargs.pop("zorder", 1), **kwargs)
        image.set_gid(gid)
        image.set_in_layout(False)
        return image


def _ring_if_small(ax: Any, check: Check, nodes_x: FloatArray, nodes_y: FloatArray, window: Any) -> None:
    """Ring a dense check's nodes when they span under 3 % of the panel each way (else a few pixels)."""
    lx, ly = np.log10(nodes_x[check.visible[:, 0]]), np.log10(nodes_y[check.visible[:, 1]])
    span_x, span_y = np.log10(window[1] / window[0]), np.log10(window[3] / window[2])
    if np.ptp(lx) < 0.03 * span_x and np.ptp(ly) < 0.03 * span_y:
        centre = (10 ** np.median(lx), 10 ** np.median(ly))
        ax.scatter(*centre, s=160, facecolors="none", edgecolors=check.colour, linewidths=1.5, zorder=9)
        ax.collections[-1].set_gid(f"ring:{check.name}")


def _panel_title(ax: Any, text: str) -> None:
    """A small panel's title at a fixed place (matplotlib's automatic placement costs a tick pass)."""
    ax.set_title(text, fontsize="small", y=1.0, pad=3.0)


def _markers(ax: Any, check: Check, nodes_x: FloatArray, nodes_y: FloatArray) -> Any:
    """A rare check's flagged nodes as large markers (the rarest uppermost); its legend handle."""
    marker = MARKERS[check.k % len(MARKERS)]
    ax.scatter(
        nodes_x[check.visible[:, 0]],
        nodes_y[check.visible[:, 1]],
        s=30,
        marker=marker,
        color=check.colour,
        edgecolors="black",
        linewidths=0.6,
        zorder=10 + DENSE_FINDING - len(check.visible),
        clip_on=False,  # a marker on the grid's edge is shown whole
        gid=f"finding:{check.name}",
        label=check.label,
    )
    return Line2D([], [], ls="", marker=marker, color=check.colour, mec="black", ms=6, label=check.label)


_SUPERSCRIPTS = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
_DECADE = re.compile(r"\$\\mathdefault\{10\^\{(-?[0-9]+)\}\}\$")


class PlainDecades(LogFormatterSciNotation):
    """matplotlib's log labels with the powers of ten in Unicode superscripts (10⁻⁶) instead of
    mathtext ($10^{-6}$): the same labels, without a mathtext parse of each (a tenth of a second on
    nine panels); labels that are not a power of ten stay as matplotlib writes them."""

    def __call__(self, x: float, pos: int | None = None) -> str:
        label = super().__call__(x, pos)
        found = _DECADE.fullmatch(label)
        return "10" + found.group(1).translate(_SUPERSCRIPTS) if found else label


class InViewLogLocator(LogLocator):
    """matplotlib's log ticks without those beyond the axis' limits: the same ticks drawn, without
    making the tick artists that are never shown (two an axis, on nine panels)."""

    def __call__(self) -> Any:
        locs = np.asarray(super().__call__())
        lo, hi = sorted(self.axis.get_view_interval())  # type: ignore[union-attr]
        return locs[(locs >= lo * (1 - 1e-9)) & (locs <= hi * (1 + 1e-9))]


def _plain_decades(axes: Sequence[Any]) -> None:
    """Plain-text decade labels on the log ``axes`` when the font in use has the superscripts, and
    only the ticks in view (the colour bar's first axis keeps its own locator)."""
    plain = not rcParams["text.usetex"] and _font_has_superscripts()
    for n, axis in enumerate(axes):
        if axis.get_scale() != "log":
            continue
        if n:
            axis.set_major_locator(InViewLogLocator())
        if plain:
            axis.set_major_formatter(PlainDecades())


def _font_has_superscripts() -> bool:
    from matplotlib import font_manager
    from matplotlib.ft2font import FT2Font

    font = FT2Font(font_manager.findfont(font_manager.FontProperties()))
    return all(font.get_char_index(ord(c)) for c in "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
