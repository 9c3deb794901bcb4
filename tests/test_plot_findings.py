"""plot findings: the draw-time cell images, the small-multiples rule and analytic materials."""

from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgba

from eostool.model import SesameTable
from eostool.plot import figures as plot
from eostool.plot import findings, raster


def grid_table(n: int = 40) -> SesameTable:
    rho, T = np.geomspace(1e-3, 1e4, n), np.geomspace(10.0, 1e6, n)
    R, TT = np.meshgrid(rho, T, indexing="ij")
    return SesameTable(
        rho, T, u=1e3 * TT + R, P=R * TT, c=np.sqrt(TT), s=np.log1p(TT), version_date=20220714, material="g"
    )


def report_of(blocks: dict[str, np.ndarray]) -> SimpleNamespace:
    found = [
        SimpleNamespace(check=name, severity="warning", indices=np.argwhere(mask), message=name)
        for name, mask in blocks.items()
    ]
    return SimpleNamespace(status="warning", findings=found)


def block(i0: int, i1: int, j0: int, j1: int, n: int = 40) -> np.ndarray:
    mask = np.zeros((n, n), bool)
    mask[i0:i1, j0:j1] = True
    return mask


def test_pixels_take_the_cell_under_their_centre_and_a_thin_flagged_cell_still_shows():
    edges = np.log10([1.0, 10.0, 100.0])  # two cells, one decade each
    # four pixels across 0..2 (log10): centres 0.25, 0.75, 1.25, 1.75
    np.testing.assert_array_equal(raster.centre_cells(edges, 0.0, 2.0, 4), [0, 0, 1, 1])
    np.testing.assert_array_equal(raster.centre_cells(edges, -1.0, 3.0, 4), [-1, 0, 1, -1])  # off the grid
    thin = np.log10([1.0, 10.0, 10.5, 100.0])  # the middle cell is 0.02 decades: under a pixel
    mask = np.array([[False], [True], [False]])
    pixels = raster.mask_pixels(mask, "red", thin, np.log10([1.0, 10.0]), (0.0, 2.0, 0.0, 1.0), (4, 1))
    np.testing.assert_array_equal(pixels[0, :, 3] > 0, [False, False, True, False])  # the pixel 1..1.5


def overlapping(count: int) -> dict[str, np.ndarray]:
    """``count`` dense checks (20 x 20 nodes each), each overlapping the next, and a rare one."""
    checks = {f"c{k}": block(4 * k, 4 * k + 20, 10, 30) for k in range(count)}
    checks["rare"] = block(5, 7, 5, 6)  # two nodes
    return checks


@pytest.mark.parametrize(("count", "panels"), [(3, 1), (4, 5), (5, 6)])
def test_more_than_three_overlapping_dense_checks_get_a_panel_each(count, panels):
    fig = plot.findings_figure(grid_table(), report_of(overlapping(count)))
    axes = fig.eostool_panels
    assert len(axes) == panels
    assert len([a for a in fig.axes if a not in axes]) == 1  # and one colour bar
    rare = [a for a in axes if any(c.get_gid() == "finding:rare" for c in a.collections)]
    assert rare == [axes[0]]  # the rare check is markers on the first panel only
    if panels == 1:
        return
    for k, ax in enumerate(axes[1:]):  # panel k + 1: the grey map and check k's cells only
        gids = sorted(a.get_gid() for a in ax.artists)
        assert gids == sorted(["values", f"finding:c{k}"])
        shaded = next(a for a in ax.artists if a.get_gid() == f"finding:c{k}")
        np.testing.assert_array_equal(shaded.cells, block(4 * k, 4 * k + 20, 10, 30))
        assert ax.get_title().startswith(f"c{k} (warning): 400 points")
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "rare (warning): 2 points" in texts


def test_dense_checks_apart_from_each_other_share_one_panel():
    apart = {f"c{k}": block(10 * k, 10 * k + 8, 0, 10) for k in range(4)}  # four, no node in two
    fig = plot.findings_figure(grid_table(), report_of(apart))
    assert len(fig.eostool_panels) == 1


def test_a_flagged_node_is_drawn_in_its_checks_colour_where_it_lies():
    table = grid_table()
    low = {f"c{k}": block(4 * k, 4 * k + 20, 2, 14) for k in range(4)}  # low T only: not symmetric
    fig = plot.findings_figure(table, report_of(low))
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    image = np.asarray(canvas.buffer_rgba())
    height = image.shape[0]
    ax = fig.eostool_panels[2]  # check c1: nodes 4..23 in rho, 2..13 in T
    colour = np.round(np.asarray(to_rgba(findings.FINDING_COLOURS[1])) * 255)
    for (i, j), inside in (((12, 8), True), ((4, 2), True), ((30, 8), False), ((12, 31), False)):
        x, y = ax.transData.transform((table.rho[i], table.T[j]))
        pixel = image[int(height - y), int(x)].astype(float)
        assert np.allclose(pixel, colour, atol=2) == inside, (i, j, pixel)


def test_an_analytic_material_is_tabulated_and_validated():
    from eostool.plot.analytic import GRID_NODES

    fig = plot.findings_figure("Til_iron")
    ax = fig.eostool_panels[0]
    title = fig._suptitle.get_text() if fig._suptitle else ax.get_title()
    assert f"tabulated on {GRID_NODES[0] + 1} x {GRID_NODES[1] + 1}" in title.replace("\n", " ")
    cells = next(a for a in ax.artists if a.get_gid() == "values").cells
    assert cells.shape == GRID_NODES  # the positive nodes: SWIFT's rho = 0 and T = 0 off the log axes
    coverage = plot.coverage_figure("Til_granite")
    assert "tabulated" in coverage._suptitle.get_text()


@pytest.mark.parametrize("kind", ["findings", "coverage"])
def test_the_cli_draws_an_analytic_material(tmp_path, kind):
    from click.testing import CliRunner

    from eostool.cli.main import cli

    out = tmp_path / f"{kind}.svg"
    result = CliRunner().invoke(cli, ["plot", kind, "Til_basalt", "-o", str(out)])
    assert result.exit_code == 0, result.output
    text = out.read_text()
    assert text.startswith("<?xml")
    assert "tabulated" in text


def test_an_ideal_gas_is_refused_in_one_line(tmp_path):
    from click.testing import CliRunner

    from eostool.cli.main import cli

    result = CliRunner().invoke(cli, ["plot", "coverage", "idg_def", "-o", str(tmp_path / "c.png")])
    assert result.exit_code == 1
    assert "no grid to show" in result.output
    assert "Traceback" not in result.output


def test_unique_nodes_are_the_distinct_rows_in_row_order():
    from eostool.plot import regions

    rng = np.random.default_rng(3)
    indices = rng.integers(0, 7, size=(200, 2))
    np.testing.assert_array_equal(regions.unique_nodes(indices, (7, 9)), np.unique(indices, axis=0))


def test_whole_grid_lines_are_file_wide_even_when_listed_twice():
    from eostool.plot import regions

    column = np.array([[i, 3] for i in range(40)] * 2)  # every rho at T index 3, twice over
    assert regions.is_file_wide(column, (40, 40))
    assert not regions.is_file_wide(column[:39], (40, 40))  # one node short of the whole line


def test_small_multiples_share_the_grey_pixels_and_label_decades_in_plain_text():
    fig = plot.findings_figure(grid_table(), report_of(overlapping(4)))
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    greys = [next(a for a in ax.artists if a.get_gid() == "values") for ax in fig.eostool_panels]
    assert len({id(g.cache) for g in greys}) == 1  # one cache for all the panels
    assert len(greys[0].cache) == 1  # made once
    for grey in greys[1:]:
        np.testing.assert_array_equal(grey.get_array(), greys[0].get_array())
        assert grey.get_array() is not greys[0].get_array()
    labels = [t.get_text() for t in fig.eostool_panels[0].get_yticklabels() if t.get_text()]
    expected = [f"10{str(e).translate(findings._SUPERSCRIPTS)}" for e in range(1, 7)]  # T 10..1e6 K
    assert set(expected) <= set(labels), labels
    assert not any("$" in label for label in labels)


def test_small_multiples_make_tick_artists_only_for_ticks_in_view():
    fig = plot.findings_figure(grid_table(), report_of(overlapping(4)))
    FigureCanvasAgg(fig).draw()
    for ax in fig.eostool_panels:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            locs = axis.get_majorticklocs()
            assert ((locs >= lo * (1 - 1e-9)) & (locs <= hi * (1 + 1e-9))).all()
            assert len(axis.majorTicks) == max(len(locs), 1)  # no tick made beyond the limits
            assert len(locs) >= 3  # the decades in view are all there
