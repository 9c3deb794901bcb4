"""Shared drawing for eostool's figures: figures with a size and style, colour meshes with their floor,
non-positive and non-finite patches, contours labelled on their lines, overlays, bands, legends, output.

Only :mod:`eostool.plot` imports matplotlib. Units are SI.
"""

from __future__ import annotations

import contextlib
import logging
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps, patheffects
from matplotlib.colors import ListedColormap, LogNorm, Normalize, SymLogNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from eostool.files import atomic_path, check_allocation
from eostool.model import SesameTable
from eostool.plot import data, regions
from eostool.plot.data import RHO_U, FloatArray, PlotError, Window

logger = logging.getLogger("eostool")

FIGURE_TYPES = ("png", "svg", "pdf")
DEFAULT_DPI = 200
PNG_COMPRESSION = 3  # zlib level of PNG outputs (see save_figure)
DEFAULT_SIZE = (6.4, 4.8)
MAX_LEVELS = 50  #: more contour lines than this are unreadable (and slow): refused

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
UNITS = {"T": "K", "u": r"J kg$^{-1}$", "P": "Pa", "c": r"m s$^{-1}$", "s": r"J K$^{-1}$ kg$^{-1}$"}

FLOOR_COLOUR = "0.80"  # light grey: the table's floor or placeholder
NONPOSITIVE_COLOUR = "0.55"  # darker grey: <= 0; neither grey is in the value colour maps
NONFINITE_COLOUR = "tab:red"
HATCHES = ("////", "\\\\\\\\", "xx", "++", "..", "||", "--", "oo")
HATCH_COLOURS = (
    "black",
    "tab:red",
    "tab:blue",
    "magenta",
    "tab:orange",
    "tab:purple",
    "tab:green",
    "tab:brown",
)
PHASE_COLOUR = "#ff7f0e"  # orange: apart from the white contours and the cyan cold curve
CURVE_COLOUR = "#00e5ff"


# --- numbers, figures, styles ----------------------------------------------------------------------
def num(value: float) -> str:
    """A number for a label: plain when short, else mantissa x 10^exponent (mathtext)."""
    if value == 0 or not np.isfinite(value):
        return f"{value:g}"
    if 1e-2 <= abs(value) < 1e4:
        return f"{value:.4g}"
    mantissa, exponent = f"{value:.2e}".split("e")
    mantissa = mantissa.rstrip("0").rstrip(".")
    power = rf"10^{{{int(exponent)}}}"
    return f"${power}$" if mantissa == "1" else rf"${mantissa}\times{power}$"


@contextlib.contextmanager
def styled(name: str | Path | None) -> Iterator[None]:
    """Draw (and save) under a matplotlib style name or style file; an unknown one is a PlotError.
    Matplotlib's own warnings become one eostool warning each (or nothing)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if name is None:
            yield
        else:
            from matplotlib import style  # reads matplotlib's style library: only when one is asked for

            from eostool.plot.style_file import style_of

            settings = style_of(name)  # a style file through eostool's input gate
            try:
                context = style.context(settings)
                context.__enter__()
            except (OSError, ValueError) as err:
                known = ", ".join(sorted(s for s in style.available if not s.startswith("_")))
                msg = f"unknown style {name!r}: give a matplotlib style ({known}) or a .mplstyle file"
                raise PlotError(msg) from err
            try:
                yield
            finally:
                context.__exit__(None, None, None)
    for message in {str(w.message) for w in caught if issubclass(w.category, UserWarning)}:
        logger.warning("matplotlib: %s", message.splitlines()[0])


def new_figure(size: Sequence[float] | None = None, default: Sequence[float] = DEFAULT_SIZE) -> Figure:
    """A headless Figure of ``size`` inches (width, height), laid out so nothing overlaps."""
    width, height = (float(v) for v in (size or default))
    if not (0.5 <= width <= 100 and 0.5 <= height <= 100):
        msg = f"figure size {width:g}x{height:g} inches must be between 0.5 and 100"
        raise PlotError(msg)
    return Figure(figsize=(width, height), layout="constrained")


def check_title(title: str | None) -> str | None:
    """A title matplotlib can typeset; bad mathtext is a PlotError naming it."""
    if title is None:
        return None
    from matplotlib.mathtext import MathTextParser

    if title.count("$") - title.count(r"\$") >= 2:
        try:
            MathTextParser("path").parse(title)
        except ValueError as err:
            first = str(err).strip().splitlines()[0] if str(err).strip() else "cannot parse it"
            msg = f"title {title!r} is not valid matplotlib mathtext ({first}); escape $ as \\$"
            raise PlotError(msg) from None
    return title


# --- colour meshes -----------------------------------------------------------------------------------
def log_norm(positive: FloatArray) -> tuple[LogNorm, str]:
    """The log colour scale of positive values (see :func:`eostool.plot.data.colour_range`), and
    which ends the colour bar extends past."""
    lo, hi, extend = data.colour_range(positive)
    return LogNorm(lo, hi), extend


def symlog_ticks(linthresh: float, top: float) -> list[float]:
    """Colour-bar ticks of a symmetric log scale: 0 and the decades above the linear band."""
    decades = 10.0 ** np.arange(np.floor(np.log10(linthresh)) + 1, np.floor(np.log10(top)) + 1)
    return [*(-decades[::-1]), 0.0, *decades]


def _patch_layer(ax: Any, ex: FloatArray, ey: FloatArray, mask: Any, colour: str, gid: str) -> None:
    layer = ax.pcolormesh(
        ex,
        ey,
        np.ma.masked_where(~mask, np.zeros(mask.shape)).T,
        cmap=ListedColormap([colour]),
        rasterized=True,
    )
    layer.set_gid(gid)


def draw_mesh(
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
    floor: float | None = None,
    nonfinite_label: str = "NaN or inf",
    nonfinite_colour: str = NONFINITE_COLOUR,
    extend: str = "neither",
) -> tuple[list[Any], Any]:
    """Draw ``values`` (shape (len(x), len(y))) as cells around the nodes, with a colour bar.

    With the default log colour scale, the floor or placeholder (``floor``, else the repeated smallest
    value), values <= 0 and non-finite ones are grey or red patches with legend entries, outside the
    colour range. Returns (legend handles, masked values shown). Gids: "values", "floor",
    "nonpositive", "nonfinite".
    """
    if norm is None:
        found = regions.special(values, floor)
        shown = found.physical
        norm, extend = log_norm(values[shown])
        layers = [
            (found.floor, FLOOR_COLOUR, "floor", _floor_text(var, found)),
            (found.nonpositive, NONPOSITIVE_COLOUR, "nonpositive", f"${var}$ ≤ 0"),
            (found.nonfinite, nonfinite_colour, "nonfinite", nonfinite_label),
        ]
    else:
        shown = np.isfinite(values)
        layers = [(~shown, nonfinite_colour, "nonfinite", nonfinite_label)]
    ex, ey = data.edges(x), data.edges(y)
    masked = np.ma.masked_where(~shown, values)
    mesh = ax.pcolormesh(ex, ey, masked.T, cmap=cmap, norm=norm, rasterized=True)
    mesh.set_gid("values")
    bar = fig.colorbar(mesh, ax=ax, label=label, extend=extend)
    if isinstance(norm, SymLogNorm):
        bar.set_ticks(symlog_ticks(norm.linthresh, norm.vmax))
    handles = []
    for mask, colour, gid, text in layers:
        if mask.any():
            _patch_layer(ax, ex, ey, mask, colour, gid)
            handles.append(
                Patch(facecolor=colour, edgecolor="0.3", lw=0.5, label=f"{text} ({int(mask.sum())} points)")
            )
    return handles, masked


def _floor_text(var: str, found: regions.Special) -> str:
    value = found.floor_value
    unit = UNITS.get(var, "")
    return f"${var}$ = {num(value) if value is not None else '?'} {unit}: floor or placeholder"


def draw_contours(ax: Any, x: FloatArray, y: FloatArray, masked: Any, norm: Normalize, levels: Any) -> None:
    """Contours with their values written on them (call after the axes' scales and limits are set,
    so the labels sit on the lines as drawn)."""
    chosen = data.contour_levels(norm.vmin, norm.vmax, levels, log=isinstance(norm, LogNorm))
    if chosen.size > MAX_LEVELS:
        msg = f"{chosen.size} contour levels are more than {MAX_LEVELS}; give fewer"
        raise PlotError(msg)
    halo = [patheffects.withStroke(linewidth=2.0, foreground="0.15")]
    contours = ax.contour(x, y, masked.T, levels=chosen, colors="white", linewidths=0.8)
    contours.set(path_effects=halo)
    contours.set_gid("contours")
    labels = ax.clabel(
        contours,
        fontsize=7,
        fmt=num,
        colors="white",
        inline=True,
        inline_spacing=4,
        manual=_label_places(contours),
    )
    for text in labels:
        text.set_path_effects([patheffects.withStroke(linewidth=1.8, foreground="0.15")])


def _label_places(contours: Any) -> list[tuple[float, float]]:
    """One label place per level: the middle of its longest line, so that no label sits at (and is
    cut by) the edge of the axes, where matplotlib's own placement often puts it."""
    places = []
    for segments in contours.allsegs:
        longest = max(segments, key=len, default=None)
        if longest is not None and len(longest) >= 2:
            x, y = longest[len(longest) // 2]
            places.append((float(x), float(y)))
    return places


# --- overlays ------------------------------------------------------------------------------------------
def draw_flags(ax: Any, X: FloatArray, Y: FloatArray, flags: Any) -> list[Any]:
    """Hatch each group of SWIFT's special rules (regions.FLAG_GROUPS) on the grid (X, Y) (1-D node
    axes or 2-D node coordinates); gids "flags:<label>". Returns the legend handles."""
    return draw_hatched(ax, X, Y, regions.flag_masks(flags))


def draw_hatched(
    ax: Any,
    X: FloatArray,
    Y: FloatArray,
    masks: list[tuple[str, Any]],
    gid: str = "flags",
    what: str = "points",
) -> list[Any]:
    """Hatch each ``(label, mask)`` on the grid (X, Y), a label of regions.FLAG_GROUPS keeping its
    hatch from figure to figure; gids "<gid>:<label>". Returns the legend handles."""
    handles = []
    groups = [label for label, _ in regions.FLAG_GROUPS]
    for label, mask in masks:
        k = groups.index(label)  # each rule keeps its hatch from figure to figure
        hatch, colour = HATCHES[k % len(HATCHES)], HATCH_COLOURS[k % len(HATCH_COLOURS)]
        with _hatch_colour(colour):
            filled = ax.contourf(
                *_grid(X, Y, mask.astype(float)), levels=[0.5, 1.5], colors="none", hatches=[hatch]
            )
        filled.set_edgecolor(colour)
        filled.set_linewidth(0)
        filled.set_gid(f"{gid}:{label}")
        count = int(mask.sum())
        handles.append(
            Patch(facecolor="none", edgecolor=colour, hatch=hatch, label=f"{label} ({count} {what})")
        )
    return handles


@contextlib.contextmanager
def _hatch_colour(colour: str) -> Iterator[None]:
    import matplotlib

    with matplotlib.rc_context({"hatch.color": colour, "hatch.linewidth": 0.6}):
        yield


def _grid(X: FloatArray, Y: FloatArray, Z: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Arguments for contour/contourf from node axes (1-D) or node coordinates (2-D), Z [i_x, i_y]."""
    if np.ndim(X) == 1 and np.ndim(Y) == 1:
        return X, Y, Z.T
    X2, Y2 = np.broadcast_to(X, Z.shape), np.broadcast_to(Y, Z.shape)
    return X2.T, Y2.T, Z.T


def draw_outline(ax: Any, X: FloatArray, Y: FloatArray, mask: Any, label: str, gid: str) -> list[Any]:
    """Outline the region ``mask`` of the grid (X, Y) with a white line on a dark edge."""
    if not np.any(mask):
        return []
    lines = ax.contour(
        *_grid(X, Y, np.asarray(mask, float)), levels=[0.5], colors=PHASE_COLOUR, linewidths=1.4
    )
    lines.set(path_effects=[patheffects.withStroke(linewidth=2.8, foreground="0.1")])
    lines.set_gid(gid)
    return [
        Line2D(
            [],
            [],
            color=PHASE_COLOUR,
            lw=1.4,
            label=label,
            path_effects=[patheffects.withStroke(linewidth=2.8, foreground="0.1")],
        )
    ]


def draw_dome(ax: Any, dome: Any, plane: str) -> list[Any]:
    """The liquid-vapour dome of a :class:`eostool.eos.phase.PhaseStructure` over a map: its
    coexistence curve (the vapour edge, the critical point, the condensed edge) as one orange line on
    a dark edge, the condensed edge below the table's floor dashed, the critical point a star, and
    the other transitions (flat-P runs: melting, solid-solid) as grey segments; (rho, T) or (rho, u)."""
    cp = dome.critical_point
    stroke = [patheffects.withStroke(linewidth=2.8, foreground="0.1")]
    y_of = {"T": (dome.T, dome.T, cp.T), "u": (dome.u_vapour, dome.u_liquid, cp.u)}
    yv, yl, y_c = y_of["T" if plane != RHO_U else "u"]
    x = np.concatenate([dome.rho_vapour, [cp.rho], dome.rho_liquid[::-1]])
    y = np.concatenate([yv, [y_c], yl[::-1]])
    ax.plot(x, y, color=PHASE_COLOUR, lw=1.4, path_effects=stroke, gid="phase-dome")
    handles = [Line2D([], [], color=PHASE_COLOUR, lw=1.4, path_effects=stroke, label="liquid-vapour dome")]
    if plane != RHO_U and np.size(dome.T_condensed):
        ax.plot(
            dome.rho_condensed, dome.T_condensed, color=PHASE_COLOUR, lw=1.2, ls="--", path_effects=stroke,
            gid="phase-condensed-edge",
        )  # fmt: skip
        handles.append(
            Line2D([], [], color=PHASE_COLOUR, lw=1.2, ls="--", label="condensed edge, P_sat below the floor")
        )
    ax.plot([cp.rho], [y_c], marker="*", ms=12, color="white", mec="0.1", ls="none", gid="critical-point")
    handles.append(
        Line2D(
            [], [], marker="*", ms=10, color="white", mec="0.1", ls="none",
            label=f"critical point: {num(cp.T)} K, {num(cp.P)} Pa, {num(cp.rho)} kg m$^{{-3}}$",
        )
    )  # fmt: skip
    if dome.transitions and plane != RHO_U:
        segments = [((t.rho_low, t.T), (t.rho_high, t.T)) for t in dome.transitions]
        from matplotlib.collections import LineCollection

        ax.add_collection(LineCollection(segments, colors="0.85", linewidths=1.0, gid="phase-transitions"))
        handles.append(
            Line2D([], [], color="0.85", lw=1.0, label="other transitions (flat P: melting, solid-solid)")
        )
    return handles


def draw_curve(ax: Any, rho: FloatArray, u: FloatArray, label: str, gid: str) -> list[Any]:
    """A line over the map (the cold curve): cyan, in none of the value colour maps, on a dark edge."""
    keep = (rho > 0) & (u > 0) & np.isfinite(u)
    halo = [patheffects.withStroke(linewidth=2.8, foreground="0.1")]
    ax.plot(rho[keep], u[keep], color=CURVE_COLOUR, lw=1.4, gid=gid, path_effects=halo)
    return [Line2D([], [], color=CURVE_COLOUR, lw=1.8, label=label)]


def draw_extent(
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


# --- axes and legends ----------------------------------------------------------------------------------
def log_axes(ax: Any, plane: str, win: Window | None = None) -> None:
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(LABELS["rho"])
    ax.set_ylabel(LABELS[data.y_name(plane)])
    if win is not None:
        ax.set_xlim(win[0], win[1])
        ax.set_ylim(win[2], win[3])


def _visible_length(label: str) -> int:
    """About how many characters ``label`` shows (mathtext markup and braces not counted)."""
    import re

    return len(re.sub(r"\\[a-zA-Z]+|[${}^_]", "", label))


def _wrapped(label: str, width: int) -> str:
    """``label`` broken at spaces outside mathtext into lines of about ``width`` characters."""
    words: list[str] = []
    for word in label.split(" "):  # a short parenthesis ("(8280 points)") stays on one line
        if words and words[-1].count("(") > words[-1].count(")") and len(words[-1]) < 16:
            words[-1] += " " + word
        else:
            words.append(word)
    lines, line = [], ""
    for word in words:
        candidate = f"{line} {word}" if line else word
        if line and candidate.count("$") % 2 == 0 and _visible_length(candidate) > width:
            lines.append(line)
            line = word
        else:
            line = candidate
    return "\n".join([*lines, line])


def legend_offset_points() -> float:
    """How far below the axes (points) the x tick labels and the x label reach, from the style in
    force: tick, pad, a tick label with a superscript, label pad, a label with one, and a gap."""
    from matplotlib import rcParams
    from matplotlib.font_manager import FontProperties

    tick = FontProperties(size=rcParams["xtick.labelsize"]).get_size_in_points()
    label = FontProperties(size=rcParams["axes.labelsize"]).get_size_in_points()
    ticks = rcParams["xtick.major.size"] + rcParams["xtick.major.pad"]
    return float(ticks + 1.4 * tick + rcParams["axes.labelpad"] + 1.4 * label + 2.0)


def legend_below(ax: Any, handles: list[Any], ncols: int = 2) -> None:
    """A legend under the axes, below the x label and outside the data: long entries are wrapped
    and the columns reduced so that it fits the figure's width."""
    if not handles:
        return
    from matplotlib.font_manager import FontProperties
    from matplotlib.transforms import offset_copy

    size = FontProperties(size="small").get_size_in_points()
    spec = ax.get_subplotspec()
    columns = spec.get_gridspec().ncols if spec is not None else 1
    # centred under its axes, which a colour bar beside it narrows to about 70 % of the figure
    share = 0.7 if len(ax.figure.axes) > columns else 0.95
    width = ax.figure.get_figwidth() * share / columns * 72.0 / (0.6 * size)  # characters across
    ncols = max(1, min(ncols, len(handles)))
    longest = max(_visible_length(h.get_label()) for h in handles)
    while ncols > 1 and width / ncols - 6 < min(longest, 30):
        ncols -= 1
    wrap = max(int(width / ncols) - 6, 20)
    for handle in handles:
        handle.set_label(_wrapped(handle.get_label(), wrap))
    anchor = offset_copy(ax.transAxes, fig=ax.figure, y=-legend_offset_points(), units="points")
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        bbox_transform=anchor,
        ncols=ncols,
        fontsize="small",
        frameon=False,
    )


def set_title(ax: Any, text: str, fontsize: str = "medium") -> None:
    """The axes' title, broken at spaces into lines that fit the axes' width (never clipped)."""
    from matplotlib.font_manager import FontProperties

    size = FontProperties(size=fontsize).get_size_in_points()
    spec = ax.get_subplotspec()
    columns = spec.get_gridspec().ncols if spec is not None else 1
    width = int(ax.figure.get_figwidth() / columns * 72.0 / (0.62 * size)) - 6  # characters across
    lines = [_wrapped(line, max(width, 20)) for line in text.split("\n")]
    ax.set_title("\n".join(lines), fontsize=fontsize)


def text_entry(text: str) -> Patch:
    """A legend line with no symbol, for notes."""
    return Patch(facecolor="none", edgecolor="none", label=text)


def colours(count: int) -> list[Any]:
    """Colours rising with the curve's T or u, blue (cold) to red (hot), neighbours told apart."""
    return list(colormaps["turbo"](np.linspace(0.08, 0.92, max(count, 1))))[:count]


# --- output --------------------------------------------------------------------------------------------
def figure_type(path: str | Path) -> str:
    """The figure type (png, svg or pdf) a file name asks for; another suffix is a PlotError."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FIGURE_TYPES:
        msg = f"{path}: cannot tell the figure type from the suffix; use .png, .svg or .pdf"
        raise PlotError(msg)
    return suffix


def save_figure(
    fig: Figure, path: str | Path, *, dpi: int = DEFAULT_DPI, force: bool = False, inputs: Sequence[Any] = ()
) -> Path:
    """Write ``fig`` to ``path`` (type from the suffix) at ``dpi`` (PNG, and the rasterised layers of
    SVG and PDF) via a temporary name renamed into place; an existing file is replaced only with
    ``force``. SVG and PDF carry no date, so that drawing the same figure again gives the same file."""
    kind = figure_type(path)
    if not 10 <= dpi <= 1200:
        msg = f"dpi {dpi} must be between 10 and 1200"
        raise PlotError(msg)
    width, height = fig.get_size_inches()
    pixels = int(width * dpi) * int(height * dpi)  # the canvas Agg renders into: 4 bytes (RGBA) each, twice
    check_allocation(pixels, 8, f"{path}: a {width:g}x{height:g} inch figure at {dpi} dpi", items="pixels")
    metadata = {"svg": {"Date": None}, "pdf": {"CreationDate": None}, "png": {"Software": None}}[kind]
    # PNG at zlib level 3, not 6: 40 % less time to write a 2000x2500 px figure, 15 % larger files
    options = {"pil_kwargs": {"compress_level": PNG_COMPRESSION}} if kind == "png" else {}
    with styled(getattr(fig, "eostool_style", None)), atomic_path(path, force=force, inputs=inputs) as tmp:
        fig.savefig(tmp, format=kind, dpi=dpi, metadata=metadata, **options)
    return Path(path)
