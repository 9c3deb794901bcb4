"""eostool.plot: the figures' content (plotted arrays, scales, limits, labels), not their pixels."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.colors import LogNorm

from eostool.eos.base import EoS, vectorised
from eostool.errors import MaterialError, OutputExistsError, UnsupportedError
from eostool.model import HM80Table, SesameTable
from eostool.plot import figures as plot
from eostool.plot.data import PlotSource, edges

RHO = np.array([0.0, 10.0, 100.0, 1000.0, 1.0e4])
TEMPS = np.array([0.0, 100.0, 1000.0, 1.0e4, 1.0e5])


def has_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except ModuleNotFoundError:
        return False


class LinearGas(EoS):
    """A hand-made model with values easy to derive: P = (2/3) rho u, u = 1000 T (J/kg per K)."""

    quantities_rho_u = ("P", "c", "T")
    quantities_rho_T = ("P", "u")

    def __init__(self, table=None):
        self.table = table

    @vectorised
    def pressure(self, rho, u):
        return 2.0 / 3.0 * rho * u

    @vectorised
    def sound_speed(self, rho, u):
        return np.sqrt(10.0 / 9.0 * u)

    @vectorised
    def temperature(self, rho, u):
        return u / 1000.0

    @vectorised
    def pressure_from_temperature(self, rho, T):
        return 2.0 / 3.0 * rho * 1000.0 * T

    @vectorised
    def internal_energy_from_temperature(self, rho, T):
        return 1000.0 * T + 0.0 * rho


def sesame_table(scale: float = 1.0) -> SesameTable:
    """P = 100 rho T - 1e6 Pa: negative at low rho T, zero at (10, 1000), positive above."""
    R, TT = np.meshgrid(RHO, TEMPS, indexing="ij")
    P = scale * (100.0 * R * TT - 1.0e6)
    c = np.sqrt(1.0e3 + TT)
    c[2, 3] = np.nan
    return SesameTable(
        RHO.copy(),
        TEMPS.copy(),
        u=1000.0 * TT + R + 1.0,
        P=P,
        c=c,
        s=np.log1p(TT) + 1.0,
        version_date=20220714,
        material="custom_0",
    )


def hm80_table() -> HM80Table:
    log_rho = np.linspace(np.log(1.0), np.log(1.0e4), 6)
    log_u = np.linspace(np.log(1.0e4), np.log(1.0e8), 5)
    R, U = np.meshgrid(np.exp(log_rho), np.exp(log_u), indexing="ij")
    return HM80Table(
        log_rho[0],
        log_rho[-1],
        log_u[0],
        log_u[-1],
        P=2.0 / 3.0 * R * U,
        T=U / 1000.0,
        version_date=20230710,
        material="HM80_ice",
    )


def by_gid(artists, gid):
    found = [a for a in artists if a.get_gid() == gid]
    assert len(found) == 1, f"expected one artist with gid {gid!r}, found {len(found)}"
    return found[0]


def mesh_values(ax, gid="values"):
    """The QuadMesh's data back in table layout [i_rho, i_y]."""
    return by_gid(ax.collections, gid).get_array().T


# --- map ---------------------------------------------------------------------------------------
def test_map_of_a_sesame_table_shows_its_positive_values_at_its_nonzero_nodes():
    table = sesame_table()
    fig = plot.map_figure(table, "P")
    ax = fig.axes[0]
    shown = mesh_values(ax)
    expected = table.P[1:, 1:]
    assert shown.shape == expected.shape
    np.testing.assert_array_equal(shown.mask, expected <= 0)
    np.testing.assert_array_equal(shown.compressed(), expected.T[expected.T > 0].ravel())
    assert isinstance(by_gid(ax.collections, "values").norm, LogNorm)
    assert ax.get_xscale() == "log"
    assert ax.get_yscale() == "log"


def test_map_shows_nonpositive_values_in_their_own_layer_with_a_legend_entry():
    table = sesame_table()
    ax = plot.map_figure(table, "P").axes[0]
    nonpositive = mesh_values(ax, "nonpositive")
    # P <= 0 at (10, 100), (10, 1000) [exactly 0], (100, 100): three of the positive nodes
    np.testing.assert_array_equal(~nonpositive.mask, table.P[1:, 1:] <= 0)
    assert int((~nonpositive.mask).sum()) == 3
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["$P$ ≤ 0 (3 points)"]


def test_map_marks_nonfinite_values_apart():
    ax = plot.map_figure(sesame_table(), "c").axes[0]
    nonfinite = mesh_values(ax, "nonfinite")
    assert np.argwhere(~nonfinite.mask).tolist() == [[1, 2]]  # c[2, 3] of the table, zero nodes off
    assert "NaN or inf (1 points)" in [t.get_text() for t in ax.get_legend().get_texts()]


def test_map_axes_carry_si_units_and_limits_are_the_cell_edges():
    fig = plot.map_figure(sesame_table(), "s")
    ax = fig.axes[0]
    assert ax.get_xlabel() == r"density $\rho$ (kg m$^{-3}$)"
    assert ax.get_ylabel() == r"temperature $T$ (K)"
    assert fig.axes[1].get_ylabel() == r"specific entropy $s$ (J K$^{-1}$ kg$^{-1}$)"
    # nodes 10..1e4 in rho: cells end half a decade beyond the outer nodes
    np.testing.assert_allclose(ax.get_xlim(), (10 / np.sqrt(10), 1e4 * np.sqrt(10)))
    np.testing.assert_allclose(ax.get_ylim(), (100 / np.sqrt(10), 1e5 * np.sqrt(10)))


def test_map_ranges_select_nodes_and_set_the_limits():
    table = sesame_table()
    ax = plot.map_figure(table, "u", rho_range=(50, 5000), T_range=(50, 2e3)).axes[0]
    np.testing.assert_array_equal(mesh_values(ax), table.u[2:4, 1:3])
    assert ax.get_xlim() == pytest.approx((50, 5000))
    assert ax.get_ylim() == pytest.approx((50, 2e3))


def test_map_of_an_hm80_table_shows_its_nodes_in_rho_u():
    table = hm80_table()
    ax = plot.map_figure(table, "T").axes[0]
    np.testing.assert_allclose(mesh_values(ax), table.T, rtol=0)
    assert ax.get_ylabel() == r"specific internal energy $u$ (J kg$^{-1}$)"


def test_map_of_a_model_evaluates_it_on_a_log_grid_in_the_window():
    fig = plot.map_figure(LinearGas(), "P", rho_range=(1, 1e3), u_range=(1e4, 1e6), resolution=20)
    ax = fig.axes[0]
    rho, u = np.geomspace(1, 1e3, 20), np.geomspace(1e4, 1e6, 20)
    np.testing.assert_allclose(mesh_values(ax), 2 / 3 * rho[:, None] * u[None, :], rtol=1e-12)
    assert ax.get_xlim() == pytest.approx((1, 1e3))
    assert ax.get_ylim() == pytest.approx((1e4, 1e6))
    assert not [line for line in ax.lines if line.get_gid() == "extent"]  # no table, no extent


def test_evaluated_map_of_a_table_outlines_the_table_grid_in_rho_u():
    table = sesame_table()
    ax = plot.map_figure(LinearGas(table), "T", resolution=12).axes[0]
    outline = by_gid(ax.lines, "extent")
    rho = RHO[1:]
    np.testing.assert_array_equal(outline.get_xdata(), np.r_[rho, rho[::-1], rho[:1]])
    np.testing.assert_array_equal(
        outline.get_ydata(), np.r_[table.u[1:, 0], table.u[1:, -1][::-1], table.u[1, 0]]
    )
    assert "table grid extent" in [t.get_text() for t in ax.get_legend().get_texts()]
    # the default window is the table's positive extent in (rho, u)
    assert ax.get_xlim() == pytest.approx((10, 1e4))
    assert ax.get_ylim() == pytest.approx((table.u[1:].min(), table.u.max()))


def test_log_colour_scale_spans_the_values_but_not_a_few_far_stragglers():
    values = np.geomspace(1e2, 1e8, 200)
    norm, extend = plot.log_norm(values)
    assert (norm.vmin, norm.vmax, extend) == (pytest.approx(1e2), pytest.approx(1e8), "neither")
    stragglers = np.r_[values, 1e-300, 1e-200, 1e-150]  # extrapolated near-zero T, say
    norm, extend = plot.log_norm(stragglers)
    p5 = np.percentile(np.log10(stragglers), 5)
    assert norm.vmin == pytest.approx(10 ** (p5 - 1))
    assert norm.vmax == pytest.approx(1e8)
    assert extend == "min"


def test_map_contours_at_a_number_of_log_levels_or_at_given_values():
    table = sesame_table()
    ax = plot.map_figure(table, "u", levels=3).axes[0]
    # u runs from 1.00011e5 to 1.0001e8 J/kg: three decades inside
    np.testing.assert_allclose(by_gid(ax.collections, "contours").levels, [1e6, 1e7, 1e8])
    ax = plot.map_figure(table, "u", levels=4).axes[0]  # more levels than decades: log-even
    np.testing.assert_allclose(
        by_gid(ax.collections, "contours").levels, np.geomspace(100011.0, 100010001.0, 6)[1:-1]
    )
    ax = plot.map_figure(table, "u", levels=[1e5, 1e6]).axes[0]
    np.testing.assert_allclose(by_gid(ax.collections, "contours").levels, [1e5, 1e6])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"var": "X"}, "unknown variable 'X'"),
        ({"var": "P", "rho_range": (1e6, 1e7)}, r"rho range 1e\+06:1e\+07 is outside the table"),
        ({"var": "P", "T_range": (1e7, 1e8)}, "T range .* is outside the table"),
        ({"var": "P", "rho_range": (500, 600)}, "no table nodes in the rho range"),
        ({"var": "P", "rho_range": (100, 10)}, "min < max"),
        ({"var": "T", "plane": "rho-T"}, "T is an axis of the rho-T plane"),
        ({"var": "P", "plane": "rho-T", "u_range": (1, 2)}, "u range for"),
        ({"var": "P", "plane": "p-v"}, "unknown plane"),
    ],
)
def test_map_refuses_what_it_cannot_draw(kwargs, match):
    with pytest.raises(plot.PlotError, match=match):
        plot.map_figure(sesame_table(), **kwargs)


def test_map_of_a_quantity_the_model_lacks_is_an_unsupported_error():
    with pytest.raises(UnsupportedError, match="does not provide"):
        plot.map_figure(LinearGas(), "s", plane="rho-u")


def test_map_of_an_hm80_table_of_unknown_material_needs_it_only_for_evaluation():
    table = hm80_table()
    table.material = None
    plot.map_figure(table, "P")  # drawn from the nodes: no material needed
    with pytest.raises(MaterialError, match="material=HM80_ice") as caught:
        plot.map_figure(table, "c")
    assert "--material HM80_ice" in caught.value.render({"material": "--material"})


# --- isotherms -----------------------------------------------------------------------------------
def curve_lines(ax, prefix="curve:0:"):
    return [line for line in ax.lines if str(line.get_gid()).startswith(prefix)]


def test_isotherms_default_to_table_columns_with_nodes_marked():
    table = sesame_table()
    ax = plot.isotherms_figure(table, "P").axes[0]
    lines = curve_lines(ax)
    assert [line.get_gid() for line in lines] == [f"curve:0:T={float(t)!r}" for t in TEMPS[1:]]
    for j, line in enumerate(lines, start=1):
        np.testing.assert_array_equal(line.get_xdata(), RHO[1:])
        np.testing.assert_array_equal(line.get_ydata(), table.P[1:, j])
        assert line.get_marker() == "o"
    assert ax.get_xscale() == "log"
    assert ax.get_yscale() == "symlog"  # P goes negative
    assert ax.get_ylabel() == "pressure $P$ (Pa)"


def test_isotherms_of_positive_values_use_a_log_axis():
    ax = plot.isotherms_figure(sesame_table(), "u", T=[100, 1e4]).axes[0]
    assert ax.get_yscale() == "log"
    assert len(curve_lines(ax)) == 2


def test_isotherm_between_nodes_is_evaluated_at_the_table_rho_nodes_and_unmarked():
    table = sesame_table()
    source = PlotSource("t", table, _eos=LinearGas(table))
    ax = plot.isotherms_figure(source, "P", T=[500.0]).axes[0]
    (line,) = curve_lines(ax)
    np.testing.assert_allclose(line.get_ydata(), 2 / 3 * RHO[1:] * 1000 * 500.0)
    assert line.get_marker() in ("", "None")
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["$T$ = 500 K (interpolated)"]


def test_isotherm_outside_the_table_is_an_error():
    with pytest.raises(plot.PlotError, match=r"T = 1e\+07 K is outside the table"):
        plot.isotherms_figure(sesame_table(), T=[1e7])


def test_curves_at_constant_u_for_a_model_and_for_hm80_nodes():
    ax = plot.isotherms_figure(LinearGas(), "c", u=[1e6], rho_range=(1, 100), resolution=7).axes[0]
    (line,) = curve_lines(ax)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [r"$u$ = $10^{6}$ J kg$^{-1}$"]
    np.testing.assert_allclose(line.get_xdata(), np.geomspace(1, 100, 7))
    np.testing.assert_allclose(line.get_ydata(), np.sqrt(10 / 9 * 1e6))
    table = hm80_table()
    u_node = float(np.exp(table.log_u[2]))
    (line,) = curve_lines(plot.isotherms_figure(table, "P", u=[u_node]).axes[0])
    np.testing.assert_array_equal(line.get_ydata(), table.P[:, 2])
    assert line.get_marker() == "o"


# --- compare -------------------------------------------------------------------------------------
def test_relative_difference_of_two_tables_on_the_same_grid():
    a, b = sesame_table(), sesame_table(scale=1.1)
    fig = plot.compare_figure(a, b, "P", mode="difference")
    ax = fig.axes[0]
    diff = mesh_values(ax)
    P = a.P[1:, 1:]
    expected = np.where(P == 0, 0.0, 0.1 * np.sign(P))
    np.testing.assert_allclose(diff, expected, atol=1e-12)
    assert ax.get_xscale() == "log"
    assert ax.get_yscale() == "log"
    assert fig.axes[1].get_ylabel() == "relative difference of $P$: (B − A)/|A|"


def test_relative_difference_against_a_model_evaluates_it_at_the_table_nodes():
    table = sesame_table()
    fig = plot.compare_figure(table, LinearGas(), "P", mode="difference", plane="rho-T")
    R, TT = np.meshgrid(RHO[1:], TEMPS[1:], indexing="ij")
    model = 2 / 3 * R * 1000 * TT
    P = table.P[1:, 1:]
    with np.errstate(divide="ignore"):
        expected = np.where(P == 0, np.nan, (model - P) / np.abs(P))
    diff = mesh_values(fig.axes[0])
    np.testing.assert_allclose(diff.filled(np.nan), expected, rtol=1e-12)
    undefined = mesh_values(fig.axes[0], "nonfinite")
    # P = 0 at (10, 1000) and (100, 100): no ratio there
    assert np.argwhere(~undefined.mask).tolist() == [[0, 1], [1, 0]]


def test_difference_over_rho_u_outlines_the_grid_of_an_evaluated_table():
    table = sesame_table()
    same_model = PlotSource("t", table, _eos=LinearGas(table))
    ax = plot.compare_figure(LinearGas(), same_model, "P", mode="difference", resolution=10).axes[0]
    np.testing.assert_array_equal(mesh_values(ax), np.zeros((10, 10)))
    outline = by_gid(ax.lines, "extent")
    np.testing.assert_array_equal(outline.get_xdata()[:4], RHO[1:])
    assert outline.get_linestyle() == ":"
    assert "grid of B" in [t.get_text() for t in ax.get_legend().get_texts()]
    # the common grid is the model's default window cut to the table's extent
    assert ax.get_xlim() == pytest.approx((10, 1e4))
    assert ax.get_ylim() == pytest.approx((1e4, table.u.max()))


def test_compare_overlay_draws_both_at_the_same_temperatures():
    a, b = sesame_table(), sesame_table(scale=2.0)
    ax = plot.compare_figure(a, b, "P", T=[100.0, 1e4]).axes[0]
    first, second = curve_lines(ax, "curve:0:"), curve_lines(ax, "curve:1:")
    assert [line.get_gid()[8:] for line in first] == [line.get_gid()[8:] for line in second]
    np.testing.assert_array_equal(second[1].get_ydata(), b.P[1:, 3])
    assert first[0].get_linestyle() == "-"
    assert second[0].get_linestyle() == "--"


def test_compare_without_common_region_is_an_error():
    far = sesame_table()
    far.rho = far.rho * 1e6
    with pytest.raises(plot.PlotError, match="no grid nodes in common"):
        plot.compare_figure(sesame_table(), far, "P", mode="difference")


# --- findings ------------------------------------------------------------------------------------
def fake_report(table):
    flagged = np.argwhere(table.P <= 0)
    return SimpleNamespace(
        status="warning",
        findings=[
            SimpleNamespace(check="P-nonpositive", severity="warning", indices=flagged, message=""),
            SimpleNamespace(check="s-zero", severity="error", indices=np.empty((0, 2), int), message=""),
        ],
    )


def test_findings_marks_each_flagged_node_at_its_rho_and_T():
    table = sesame_table()
    ax = plot.findings_figure(table, fake_report(table)).axes[0]
    marks = by_gid(ax.collections, "finding:P-nonpositive").get_offsets()
    flagged = np.argwhere(table.P <= 0)
    visible = flagged[(flagged[:, 0] > 0) & (flagged[:, 1] > 0)]
    np.testing.assert_array_equal(np.asarray(marks), np.c_[RHO[visible[:, 0]], TEMPS[visible[:, 1]]])
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    off = len(flagged) - len(visible)
    assert f"P-nonpositive (warning): {len(flagged)} points" in texts
    assert "without grid points: s-zero (error)" in texts
    assert f"{off} flagged points at ρ = 0 or T = 0 (off the axes)" in texts
    np.testing.assert_array_equal(mesh_values(ax).compressed(), table.P[1:, 1:].T[table.P[1:, 1:].T > 0])


def test_findings_without_report_needs_a_file():
    with pytest.raises(plot.PlotError, match="needs a table file"):
        plot.findings_figure(sesame_table())


def validate_ready() -> bool:
    try:
        from eostool.validate import validate_file  # noqa: F401
    except ImportError:
        return False
    return has_module("eostool.formats.swift")


@pytest.mark.skipif(not validate_ready(), reason="validate_file or the swift writer is not in place")
def test_findings_of_a_written_table_marks_what_validate_finds(tmp_path):
    from eostool import write_table
    from eostool.validate import validate_file

    table = sesame_table()
    table.c[2, 3] = 10.0
    path = write_table(table, tmp_path / "custom.txt", "swift")
    report = validate_file(path)
    ax = plot.findings_figure(path).axes[0]
    found = [f for f in report.findings if f.check == "P-nonpositive" and len(f.indices)]
    assert found
    marks = by_gid(ax.collections, "finding:P-nonpositive").get_offsets()
    indices = np.concatenate([f.indices for f in found])
    indices = indices[(indices[:, 0] > 0) & (indices[:, 1] > 0)]
    assert {tuple(p) for p in np.asarray(marks)} == {(RHO[i], TEMPS[j]) for i, j in indices}


# --- coverage ------------------------------------------------------------------------------------
def test_coverage_shows_the_grid_and_where_it_maps_to():
    table = sesame_table()
    fig = plot.coverage_figure(table)
    left, right = fig.axes
    grid = np.asarray(by_gid(left.collections, "nodes:0:rho-T").get_offsets())
    R, TT = np.meshgrid(RHO[1:], TEMPS[1:], indexing="ij")
    assert {tuple(p) for p in grid} == set(zip(R.ravel(), TT.ravel(), strict=True))
    mapped = np.asarray(by_gid(right.collections, "nodes:0:rho-u").get_offsets())
    assert {tuple(p) for p in mapped} == {(RHO[i], table.u[i, j]) for i in range(1, 5) for j in range(5)}
    assert [ax.get_yscale() for ax in fig.axes] == ["log", "log"]
    assert "custom_0: 16 of 25 nodes" in [t.get_text() for t in left.get_legend().get_texts()]


def test_coverage_of_an_hm80_table_and_of_two_tables_at_once():
    table = hm80_table()
    fig = plot.coverage_figure(table, sesame_table())
    right = fig.axes[1]
    grid = np.asarray(by_gid(right.collections, "nodes:0:rho-u").get_offsets())
    assert len(grid) == 30
    np.testing.assert_allclose(np.unique(grid[:, 1]), np.exp(table.log_u))
    assert by_gid(right.collections, "nodes:1:rho-u") is not None


def test_coverage_of_a_model_is_unsupported():
    with pytest.raises(UnsupportedError, match="no grid"):
        plot.coverage_figure(LinearGas())


# --- output --------------------------------------------------------------------------------------
MAGIC = {"png": b"\x89PNG", "svg": b"<?xml", "pdf": b"%PDF"}


def every_kind():
    table = sesame_table()
    return {
        "map": lambda: plot.map_figure(table, "P", levels=3),
        "isotherms": lambda: plot.isotherms_figure(table),
        "compare": lambda: plot.compare_figure(table, sesame_table(1.1), mode="difference"),
        "findings": lambda: plot.findings_figure(table, fake_report(table)),
        "coverage": lambda: plot.coverage_figure(table),
    }


@pytest.mark.parametrize("kind", ["map", "isotherms", "compare", "findings", "coverage"])
def test_every_kind_writes_a_file_of_every_type(tmp_path, kind):
    fig = every_kind()[kind]()
    for suffix, magic in MAGIC.items():
        path = plot.save_figure(fig, tmp_path / f"{kind}.{suffix}")
        assert path.stat().st_size > 1000
        data = path.read_bytes()
        assert data.startswith(magic)
        assert b"<dc:date>" not in data  # no date: the same figure gives the same file
        assert b"/CreationDate" not in data
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"{kind}.{s}" for s in ("pdf", "png", "svg")]


def test_png_size_follows_dpi(tmp_path):
    path = plot.save_figure(plot.map_figure(sesame_table()), tmp_path / "m.png", dpi=50)
    header = path.read_bytes()[16:24]
    assert (int.from_bytes(header[:4], "big"), int.from_bytes(header[4:], "big")) == (320, 240)


def test_save_never_overwrites_without_force_and_needs_a_known_suffix(tmp_path):
    fig = plot.coverage_figure(sesame_table())
    target = tmp_path / "c.png"
    target.write_bytes(b"keep")
    with pytest.raises(OutputExistsError):
        plot.save_figure(fig, target)
    assert target.read_bytes() == b"keep"
    plot.save_figure(fig, target, force=True)
    assert target.read_bytes().startswith(MAGIC["png"])
    with pytest.raises(plot.PlotError, match=r"use \.png, \.svg or \.pdf"):
        plot.save_figure(fig, tmp_path / "c.jpg")


def test_cell_edges_are_geometric_midpoints():
    np.testing.assert_allclose(edges(np.array([1.0, 100.0, 1e4])), [0.1, 10.0, 1e3, 1e5])


# --- real tables ---------------------------------------------------------------------------------
needs_swift = pytest.mark.skipif(
    not has_module("eostool.formats.swift"), reason="the SWIFT text reader is not in place yet"
)


@needs_swift
def test_map_of_sesame_iron_shows_the_file_values(real_table):
    path = real_table("swift/SESAME_iron_2140.txt")
    ax = plot.map_figure(path, "P").axes[0]
    shown = mesh_values(ax)
    assert shown.shape == (100, 22)  # 101 x 23 nodes less the rho = 0 row and T = 0 column
    # the file lists (u, P, c, s) rows with rho fastest, after 16 lines of header and grids
    i_rho, i_T = 50, 10
    line = path.read_text().splitlines()[16 + i_T * 101 + i_rho]
    assert shown[i_rho - 1, i_T - 1] == float(line.split()[1])


@needs_swift  # detection by content loads every format
def test_map_of_hm80_ice_shows_the_file_values(real_table):
    path = real_table("swift/HM80_ice.txt")
    ax = plot.map_figure(path, "P").axes[0]
    shown = mesh_values(ax)
    assert shown.shape == (100, 100)
    first_row = path.read_text().splitlines()[13].split()  # P[0, :] after the header and grid line
    np.testing.assert_array_equal(shown[0, :5], [float(v) for v in first_row[:5]])
    assert ax.get_xlim()[0] < 1.0 < ax.get_xlim()[1]  # ln rho_min = 0


@needs_swift
@pytest.mark.skipif(not has_module("eostool.eos.sesame"), reason="the SESAME core is not in place")
def test_sesame_iron_against_itself_resampled_is_small_at_nodes(real_table):
    path = real_table("swift/SESAME_iron_2140.txt")
    fig = plot.compare_figure(path, path, "P", mode="difference")
    diff = mesh_values(fig.axes[0])
    assert np.nanmax(np.abs(diff)) == 0.0


def test_figures_are_drawn_headless_without_pyplot(tmp_path):
    code = (
        "import sys, numpy as np\n"
        "from eostool.plot import figures as plot\n"
        "from eostool.model import HM80Table\n"
        "t = HM80Table(0.0, 1.0, 0.0, 1.0, np.ones((2, 2)), np.ones((2, 2)), 1)\n"
        "plot.save_figure(plot.map_figure(t), sys.argv[1])\n"
        "print('matplotlib.pyplot' in sys.modules)\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MPLBACKEND")}
    out = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "m.png")],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip() == "False"
    assert (tmp_path / "m.png").read_bytes().startswith(MAGIC["png"])
