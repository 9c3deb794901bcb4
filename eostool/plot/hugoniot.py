"""Figures of Hugoniots and release isentropes beside shock data: P-rho, U_s-u_p and T-P panels.

:func:`hugoniot_figure` draws :class:`~eostool.shock.ShockCurve` objects (``eostool.hugoniot`` and
``eostool.isentrope``) and :class:`ShockData` read by :func:`read_shock_data`; :func:`hugoniot_plot`
computes the curves of several materials and draws them, as ``eostool plot hugoniot`` does. The
figure is a :class:`matplotlib.figure.Figure` (no pyplot, no global state); save it with
:func:`eostool.plot.figures.save_figure`. Inputs are SI (rho kg/m^3, P Pa, u_p and U_s m/s, T K); the
velocity axes are labelled in km/s, the unit shock data are published in.
"""

from __future__ import annotations

import csv
import io
import logging
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from eostool.errors import FormatError, InputError
from eostool.files import read_text
from eostool.model import FloatArray
from eostool.shock import ShockCurve, hugoniot, isentrope
from eostool.shock.stability import ShockFlag

logger = logging.getLogger("eostool")

#: The column pairs a shock-data file may hold, each with optional error columns ``<name>_err``.
DATA_PAIRS = (("up", "Us"), ("rho", "P"))
#: Where release isentropes end unless told otherwise: one bar, Pa.
RELEASE_P_MIN = 1e5
KM = 1e-3  # m/s -> km/s on the velocity axes


@dataclass(frozen=True)
class ShockData:
    """Measured shock states from a CSV file: ``x``, ``y`` (SI) with errors (NaN where not given).

    ``kind`` is ``"up-Us"`` (particle and shock velocity, m/s) or ``"rho-P"`` (kg/m^3, Pa).
    """

    label: str
    kind: str
    x: FloatArray
    y: FloatArray
    x_err: FloatArray
    y_err: FloatArray


def read_shock_data(path: str | Path, label: str | None = None) -> ShockData:
    """Read a CSV of shock data with a header naming ``up,Us`` (m/s) or ``rho,P`` (kg/m^3, Pa), and
    optionally ``up_err,Us_err`` or ``rho_err,P_err`` (one standard error, same units). Other columns
    are ignored. Errors name the file and line."""
    path = Path(path)
    text = read_text(path, "shock data")  # a regular file, bounded, UTF-8; errors name it
    rows = [row for row in csv.reader(io.StringIO(text, newline="")) if any(cell.strip() for cell in row)]
    header = [cell.strip() for cell in rows[0]] if rows else []
    pair = next((p for p in DATA_PAIRS if all(name in header for name in p)), None)
    if pair is None:
        msg = f"header must name columns up,Us or rho,P (SI units); found {', '.join(header) or 'none'}"
        raise FormatError(msg, path, 1)
    if len(rows) < 2:
        raise FormatError("no data rows after the header", path, 2)
    names = [*pair, *(f"{name}_err" for name in pair)]
    values = {name: np.full(len(rows) - 1, np.nan) for name in names}
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            msg = f"expected {len(header)} columns as in the header, found {len(row)}"
            raise FormatError(msg, path, line)
        for name in names:
            if name not in header:
                continue
            cell = row[header.index(name)].strip()
            if not cell and name.endswith("_err"):
                continue  # no error given for this point
            try:
                values[name][line - 2] = float(cell)
            except ValueError:
                msg = f"column {name}: {cell!r} is not a number"
                raise FormatError(msg, path, line) from None
    x, y, x_err, y_err = (values[name] for name in names)
    kind = "up-Us" if pair[0] == "up" else "rho-P"
    return ShockData(label or path.stem, kind, x, y, x_err, y_err)


@dataclass(frozen=True)
class PublishedHugoniot:
    """A model Hugoniot as published (Stewart's ANEOS ``...HUG.TXT`` files), in SI: rho kg/m^3,
    P Pa, T K, u_p and U_s m/s (NaN for a column the file does not hold)."""

    label: str
    rho: FloatArray
    P: FloatArray
    T: FloatArray
    u_p: FloatArray
    U_s: FloatArray


#: Column names of a Stewart Hugoniot file (lower case, start of the name) -> our quantity.
_STEWART_COLUMNS = {
    "temperature": "T",
    "density": "rho",
    "pressure": "P",
    "part": "u_p",
    "shock": "U_s",
    "int": "u",
    "sp": "s",
}
#: Units those files use -> factor to SI.
_STEWART_UNITS = {
    "k": 1.0,
    "g/cm3": 1e3,
    "g/cc": 1e3,
    "kg/m3": 1.0,
    "gpa": 1e9,
    "pa": 1.0,
    "mj/kg": 1e6,
    "j/kg": 1.0,
    "mj/k/kg": 1e6,
    "j/k/kg": 1.0,
    "km/s": 1e3,
    "m/s": 1.0,
}


def is_stewart_hugoniot(text: str) -> bool:
    """Whether ``text`` is a Stewart-format Hugoniot: a first line ``Hugoniot``, then a line of
    column names and a line of their units."""
    lines = text.lstrip("\ufeff").splitlines()
    return bool(lines) and lines[0].strip().lower().startswith("hugoniot")


def read_stewart_hugoniot(path: str | Path, label: str | None = None) -> PublishedHugoniot:
    """Read a Stewart-format ANEOS Hugoniot (``NEW-SESAME-HUG.TXT``: a ``Hugoniot`` line, the column
    names, their units (K, g/cm3, GPa, MJ/kg, MJ/K/kg, km/s), then comma-separated rows), in SI.
    Errors name the file and line."""
    path = Path(path)
    lines = read_text(path, "published Hugoniot").splitlines()  # the input gate: regular, bounded
    if len(lines) < 4 or not is_stewart_hugoniot(lines[0]):
        raise FormatError("expected 'Hugoniot', a line of column names, a line of units, then rows", path, 1)
    names = [cell.strip().lower() for cell in lines[1].split(",")]
    units = [cell.strip().lower() for cell in lines[2].split(",")]
    if len(units) != len(names):
        msg = f"{len(units)} units for {len(names)} columns"
        raise FormatError(msg, path, 3)
    columns: dict[str, tuple[int, float]] = {}
    for index, (name, unit) in enumerate(zip(names, units, strict=True)):
        quantity = next((q for key, q in _STEWART_COLUMNS.items() if name.startswith(key)), None)
        if quantity is None:
            continue
        if unit not in _STEWART_UNITS:
            msg = f"column {name!r}: unknown unit {unit!r} (expected one of {', '.join(_STEWART_UNITS)})"
            raise FormatError(msg, path, 3)
        columns[quantity] = (index, _STEWART_UNITS[unit])
    if not {"rho", "P"} <= columns.keys():
        raise FormatError("the columns must include Density and Pressure", path, 2)
    rows = []
    for line, text in enumerate(lines[3:], start=4):
        if not text.strip():
            continue
        cells = text.split(",")
        if len(cells) != len(names):
            msg = f"expected {len(names)} values as in the header, found {len(cells)}"
            raise FormatError(msg, path, line)
        try:
            rows.append([float(cell) for cell in cells])
        except ValueError:
            msg = f"expected {len(names)} numbers separated by commas, found {text.strip()[:60]!r}"
            raise FormatError(msg, path, line) from None
    if not rows:
        raise FormatError("no rows after the units line", path, 4)
    table = np.array(rows)

    def column(quantity: str) -> FloatArray:
        if quantity not in columns:
            return np.full(len(rows), np.nan)
        index, factor = columns[quantity]
        return table[:, index] * factor

    return PublishedHugoniot(
        label or path.name, column("rho"), column("P"), column("T"), column("u_p"), column("U_s")
    )


def read_data_file(path: str | Path) -> ShockData | PublishedHugoniot:
    """Shock data (CSV, see :func:`read_shock_data`) or a published model Hugoniot (Stewart's
    format, see :func:`read_stewart_hugoniot`), told apart by the file's first line."""
    text = read_text(path, "shock data")  # the input gate: a regular file, bounded, UTF-8
    return read_stewart_hugoniot(path) if is_stewart_hugoniot(text) else read_shock_data(path)


def _draw_published(axes: Any, curve: PublishedHugoniot, style: str) -> None:
    """A published model Hugoniot: thin grey line in every panel it has the columns for."""
    ax_P, ax_U, ax_T = axes
    kwargs = {"color": "0.35", "lw": 1.0, "ls": style, "label": f"published: {curve.label}"}
    ax_P.plot(curve.rho, curve.P, **kwargs)
    if np.isfinite(curve.u_p).any() and np.isfinite(curve.U_s).any():
        ax_U.plot(curve.u_p * KM, curve.U_s * KM, **(kwargs | {"label": None}))
    if np.isfinite(curve.T).any():
        with np.errstate(invalid="ignore"):
            ax_T.plot(np.where(curve.P > 0, curve.P, np.nan), curve.T, **(kwargs | {"label": None}))


# --- drawing ----------------------------------------------------------------------------------------
def _colours(count: int) -> list[Any]:
    return list(colormaps["tab10"](np.arange(max(count, 1)) % 10))[:count]


def _split(curve: ShockCurve, values: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The values on unflagged rows, and on flagged rows with a neighbour each, so that a solid and a
    dotted line meet."""
    flagged = curve.flagged
    near = flagged | np.concatenate(([False], flagged[:-1])) | np.concatenate((flagged[1:], [False]))
    return np.where(flagged, np.nan, values), np.where(near, values, np.nan)


def _line(ax: Any, curve: ShockCurve, x: FloatArray, y: FloatArray, colour: Any, **style: Any) -> None:
    clean_y, flagged_y = _split(curve, y)
    ax.plot(x, clean_y, color=colour, **style)
    ax.plot(x, flagged_y, color=colour, lw=1, ls=":", alpha=0.8)


def _initial(curve: ShockCurve) -> dict[str, float]:
    return curve.initial


def _draw_hugoniot(axes: Any, curve: ShockCurve, colour: Any, c0: float | None) -> None:
    ax_P, ax_U, ax_T = axes
    start = _initial(curve)
    with np.errstate(invalid="ignore"):
        P = np.where(curve.P > 0, curve.P, np.nan)
    _line(ax_P, curve, curve.rho, curve.P, colour, lw=1.8)
    ax_P.plot([start["rho"]], [start["P"]], marker="o", mfc="white", mec=colour, ms=7, ls="none")
    _line(ax_U, curve, curve.u_p * KM, curve.U_s * KM, colour, lw=1.8)
    if c0 is not None and np.isfinite(c0):
        ax_U.plot([0.0], [c0 * KM], marker="o", mfc="white", mec=colour, ms=7, ls="none", clip_on=False)
    if curve.T is not None:
        _line(ax_T, curve, P, curve.T, colour, lw=1.8)
        ax_T.plot([start["P"]], [start["T"]], marker="o", mfc="white", mec=colour, ms=7, ls="none")


def _draw_isentrope(axes: Any, curve: ShockCurve, colour: Any) -> None:
    ax_P, _, ax_T = axes
    start = _initial(curve)
    ax_P.plot([start["rho"], curve.rho[0]], [start["P"], curve.P[0]], color=colour, lw=1.2, ls="--")
    _line(ax_P, curve, curve.rho, curve.P, colour, lw=1.2, ls="--")
    ax_P.plot([start["rho"]], [start["P"]], marker="o", color=colour, ms=4, ls="none")
    if curve.T is not None:
        with np.errstate(invalid="ignore"):
            P = np.where(curve.P > 0, curve.P, np.nan)
        ax_T.plot([start["P"], P[0]], [start["T"], curve.T[0]], color=colour, lw=1.2, ls="--")
        _line(ax_T, curve, P, curve.T, colour, lw=1.2, ls="--")
        ax_T.plot([start["P"]], [start["T"]], marker="o", color=colour, ms=4, ls="none")


def _draw_data(axes: Any, data: ShockData, marker: str) -> None:
    ax_P, ax_U, _ = axes
    ax, scale = (ax_U, KM) if data.kind == "up-Us" else (ax_P, 1.0)
    x_scale = KM if data.kind == "up-Us" else 1.0

    def err(values: FloatArray, factor: float) -> FloatArray | None:
        return None if np.isnan(values).all() else np.nan_to_num(values) * factor

    ax.errorbar(
        data.x * x_scale,
        data.y * scale,
        xerr=err(data.x_err, x_scale),
        yerr=err(data.y_err, scale),
        ls="none",
        marker=marker,
        ms=4,
        color="0.2",
        mfc="none",
        elinewidth=0.8,
        capsize=1.5,
        label=data.label,
    )


def hugoniot_figure(
    curves: Sequence[ShockCurve],
    *,
    data: Sequence[ShockData | PublishedHugoniot] = (),
    isentropes: Sequence[ShockCurve] = (),
    sound_speeds: Sequence[float | None] | None = None,
    title: str | None = None,
    figsize: Sequence[float] | None = None,
    units: dict[str, str] | None = None,
) -> Figure:
    """P-rho, U_s-u_p and T-P panels of Hugoniots (solid; dotted where rows are flagged), their
    initial states (open circles; in U_s-u_p the bulk sound speed c0 at u_p = 0 where
    ``sound_speeds`` gives it), release isentropes (dashed, in the colour of the Hugoniot of the same
    material, from a dot), shock data (grey, with error bars) and published model Hugoniots (thin
    grey lines). ``figsize`` is (width, height) in inches; ``units`` the axes' units (default P in
    GPa, rho in kg/m^3; see :func:`eostool.plot.units.convert_units`)."""
    from eostool.plot import draw
    from eostool.plot.units import convert_units

    if not curves:
        raise InputError("hugoniot_figure needs at least one Hugoniot")
    fig = draw.new_figure(figsize, default=(13.5, 4.6))
    axes = fig.subplots(1, 3)
    colours = dict(zip(dict.fromkeys(c.material for c in curves), _colours(len(curves)), strict=False))
    speeds = list(sound_speeds) if sound_speeds is not None else [None] * len(curves)
    for curve, c0 in zip(curves, speeds, strict=True):
        _draw_hugoniot(axes, curve, colours[curve.material], c0)
    for curve in isentropes:
        _draw_isentrope(axes, curve, colours.get(curve.material, "0.3"))
    measured = [item for item in data if isinstance(item, ShockData)]
    published = [item for item in data if isinstance(item, PublishedHugoniot)]
    for i, item in enumerate(measured):
        _draw_data(axes, item, "osD^v"[i % 5])
    for i, item in enumerate(published):
        _draw_published(axes, item, ("-.", (0, (5, 2, 1, 2, 1, 2)), (0, (1, 1)))[i % 3])
    _finish_axes(axes, curves, isentropes)
    handles = [Line2D([], [], color=colours[m], lw=1.8, label=m) for m in colours]
    handles.append(Line2D([], [], color="0.3", marker="o", mfc="white", ls="none", label="initial state"))
    if isentropes:
        handles.append(Line2D([], [], color="0.3", lw=1.2, ls="--", label="release isentrope"))
    handles += _flag_entries([*curves, *isentropes])
    handles += axes[0].get_legend_handles_labels()[0] + axes[1].get_legend_handles_labels()[0]
    fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 4), frameon=False)
    names = ", ".join(colours)
    fig.suptitle(title or f"principal Hugoniot of {names}", fontsize="medium")
    convert_units(fig, **({"P": "GPa"} | (units or {})))
    return fig


#: What the legend says of rows that no single steady shock reaches (see eostool.shock.stability).
NOT_SINGLE_SHOCK_NAME = ShockFlag.NOT_SINGLE_SHOCK.name.lower()  # type: ignore[union-attr]
NOT_SINGLE_SHOCK_TEXT = "not a single shock (U$_s$ below c$_0$ or an earlier U$_s$: the wave splits)"


def _flag_entries(curves: Sequence[ShockCurve]) -> list[Line2D]:
    """The legend entry of the dotted rows, saying what their flags mean."""
    names: dict[str, int] = {}
    for curve in curves:
        for name, count in curve.flag_counts().items():
            names[name] = names.get(name, 0) + count
    reasons = [NOT_SINGLE_SHOCK_TEXT] if names.pop(NOT_SINGLE_SHOCK_NAME, 0) else []
    if names:
        reasons.append(f"{', '.join(sorted(names))} (see the flags)")
    if not reasons:
        return []
    return [Line2D([], [], color="0.3", lw=1, ls=":", label="dotted: " + "; ".join(reasons))]


def _finish_axes(axes: Any, curves: Sequence[ShockCurve], isentropes: Sequence[ShockCurve]) -> None:
    ax_P, ax_U, ax_T = axes
    ax_P.set_xlabel(r"density $\rho$ (kg m$^{-3}$)")
    ax_P.set_ylabel(r"pressure $P$ (Pa)")
    ax_P.set_ylim(bottom=0)
    ax_P.xaxis.set_major_locator(MaxNLocator(5))  # five-digit densities: more labels run together
    ax_P.set_title("P–ρ", fontsize="medium")
    ax_U.set_xlabel(r"particle velocity $u_p$ (km s$^{-1}$)")
    ax_U.set_ylabel(r"shock velocity $U_s$ (km s$^{-1}$)")
    ax_U.set_xlim(left=0)
    ax_U.set_title(r"$U_s$–$u_p$", fontsize="medium")
    ax_T.set_xscale("log")
    ax_T.set_yscale("log")
    ax_T.set_xlabel(r"pressure $P$ (Pa)")
    ax_T.set_ylabel(r"temperature $T$ (K)")
    ax_T.set_title("T–P", fontsize="medium")
    positive = [c.P[(c.P > 0) & ~c.flagged] for c in [*curves, *isentropes]]
    positive = [p for p in positive if p.size]
    if positive:
        top = max(float(p.max()) for p in positive)
        bottom = max(min(float(p.min()) for p in positive), top * 1e-8)
        ax_T.set_xlim(bottom / 2, top * 2)
    temperatures = [c.T[(c.T > 0) & ~c.flagged] for c in curves if c.T is not None]
    temperatures = [t for t in temperatures if t.size]
    if temperatures:  # cold-curve states (T -> 0) would otherwise take most of the log axis
        hottest = max(float(t.max()) for t in temperatures)
        coldest = max(min(float(t.min()) for t in temperatures), hottest * 1e-4)
        ax_T.set_ylim(coldest / 2, hottest * 2)
    if all(c.T is None for c in curves):
        ax_T.text(
            0.5,
            0.5,
            "no temperatures:\nthe model has none",
            ha="center",
            va="center",
            transform=ax_T.transAxes,
            color="0.4",
        )
    for ax in axes:
        ax.grid(True, which="major", color="0.9", lw=0.6)


# --- the whole job -------------------------------------------------------------------------------------
@dataclass
class Material:
    """One material of :func:`hugoniot_plot`: its EoS and initial state (rho0 kg/m^3, T0 K or u0 J/kg)."""

    eos: Any
    rho0: float
    T0: float | None = None
    u0: float | None = None
    options: dict[str, Any] = field(default_factory=dict)


def hugoniot_plot(
    materials: Sequence[Material],
    *,
    rho_max: float | None = None,
    P_max: float | None = None,
    n: int = 200,
    data: Sequence[str | Path] = (),
    release: Sequence[float] = (),
    release_P_min: float = RELEASE_P_MIN,
    title: str | None = None,
    figsize: Sequence[float] | None = None,
    units: dict[str, str] | None = None,
) -> Figure:
    """Hugoniots of ``materials`` (each from its own initial state) to ``rho_max`` or ``P_max``, shock
    data or published Hugoniot files ``data`` (see :func:`read_data_file`), and release isentropes
    from the Hugoniot states at the pressures ``release`` (Pa) down to ``release_P_min`` (Pa; where
    a release does not get there, to a quarter of its starting density)."""
    curves, speeds, releases = [], [], []
    for item in materials:
        curve = hugoniot(item.eos, rho0=item.rho0, T0=item.T0, u0=item.u0, rho_max=rho_max, P_max=P_max, n=n)
        curves.append(curve)
        speeds.append(_sound_speed(item.eos, curve))
        for P in release:
            releases.append(_release(item, P, release_P_min))
    found = [read_data_file(path) for path in data]
    return hugoniot_figure(
        curves,
        data=found,
        isentropes=releases,
        sound_speeds=speeds,
        title=title,
        figsize=figsize,
        units=units,
    )


def _sound_speed(eos: Any, curve: ShockCurve) -> float | None:
    c0 = curve.initial.get("c", float("nan"))  # the start's sound speed, as the hugoniot found it
    return float(c0) if np.isfinite(c0) else None  # a model without c: the marker is left out


def _release(item: Material, P: float, P_min: float) -> ShockCurve:
    shocked = hugoniot(item.eos, rho0=item.rho0, T0=item.T0, u0=item.u0, P_max=P, n=1)
    rho = float(shocked.rho[-1])
    start = {"T": float(shocked.T[-1])} if shocked.y == "T" else {"u": float(shocked.u[-1])}
    try:
        return isentrope(item.eos, rho=rho, P_min=P_min, n=100, **start)
    except InputError as err:
        logger.warning(
            "%s: release from %g Pa drawn to rho = %g kg/m^3 (%s)", shocked.material, P, rho / 4, err
        )
        return isentrope(item.eos, rho=rho, rho_min=rho / 4, n=100, **start)
