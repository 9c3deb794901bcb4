"""The cells of a table's grid drawn on log axes as one image made at draw time, one image pixel per
output pixel, instead of a mesh of one quadrilateral per cell (a 680k-cell mesh takes seconds to draw
and hundreds of MB). The axes are logarithmic, so their pixels are uniform in log10(rho) and
log10(T): each pixel column (row) is found in the cells' log10 edges by ``searchsorted``."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.backend_bases import RendererBase
from matplotlib.colors import to_rgba
from matplotlib.image import BboxImage

from eostool.plot.data import FloatArray


def pixel_cells(log_edges: FloatArray, lo: float, hi: float, count: int) -> tuple[Any, Any]:
    """For ``count`` pixels evenly across [lo, hi] (log10 units): the first and last cell (between
    ``log_edges``) that each pixel touches; last < first where it touches none."""
    bounds = np.linspace(lo, hi, count + 1)
    first = np.searchsorted(log_edges[1:], bounds[:-1], side="right")
    last = np.searchsorted(log_edges[:-1], bounds[1:], side="left") - 1
    return first, np.minimum(last, log_edges.size - 2)


def centre_cells(log_edges: FloatArray, lo: float, hi: float, count: int) -> Any:
    """The cell (between ``log_edges``) holding each pixel's centre, -1 where none does."""
    centres = lo + (np.arange(count) + 0.5) * (hi - lo) / count
    cell = np.searchsorted(log_edges, centres, side="right") - 1
    return np.where((cell >= 0) & (cell < log_edges.size - 1), cell, -1)


def colour_pixels(colours: Any, log_x: FloatArray, log_y: FloatArray, window: tuple, size: tuple) -> Any:
    """RGBA pixels (rows up, uint8) of cells coloured ``colours`` [i_x, i_y, 4]: each pixel the cell
    under its centre, transparent off the grid."""
    width, height = size
    ix = centre_cells(log_x, window[0], window[1], width)
    iy = centre_cells(log_y, window[2], window[3], height)
    out = colours[np.clip(ix, 0, None)[None, :], np.clip(iy, 0, None)[:, None]].copy()
    out[(iy[:, None] < 0) | (ix[None, :] < 0)] = 0
    return out


def mask_pixels(
    mask: Any, colour: Any, log_x: FloatArray, log_y: FloatArray, window: tuple, size: tuple
) -> Any:
    """RGBA pixels (rows up, uint8) in ``colour`` wherever the pixel touches a cell of ``mask``
    [i_x, i_y] (so that a flagged row of cells thinner than a pixel still shows), transparent elsewhere."""
    width, height = size
    x0, x1 = pixel_cells(log_x, window[0], window[1], width)
    y0, y1 = pixel_cells(log_y, window[2], window[3], height)
    kind = np.int32 if mask.size < 2**31 else np.int64  # half the memory traffic of int64
    area = np.zeros((mask.shape[0] + 1, mask.shape[1] + 1), kind)
    np.cumsum(mask, axis=0, dtype=kind, out=area[1:, 1:])  # summed-area table
    np.cumsum(area[1:, 1:], axis=1, out=area[1:, 1:])
    ok = (x0 <= x1)[None, :] & (y0 <= y1)[:, None]
    a0, a1 = np.clip(x0, 0, mask.shape[0])[None, :], np.clip(x1 + 1, 0, mask.shape[0])[None, :]
    b0, b1 = np.clip(y0, 0, mask.shape[1])[:, None], np.clip(y1 + 1, 0, mask.shape[1])[:, None]
    count = area[a1, b1] - area[a0, b1] - area[a1, b0] + area[a0, b0]
    out = np.zeros((height, width, 4), np.uint8)
    out[ok & (count > 0)] = np.round(np.asarray(to_rgba(colour)) * 255).astype(np.uint8)
    return out


class CellRaster(BboxImage):
    """Cells around a log grid's nodes, filling the axes' box, made at the resolution of the output.

    Give either ``colours`` ([i_x, i_y, 4] RGBA in 0..1 or uint8 0..255, a pixel takes the cell under
    its centre) or ``mask`` ([i_x, i_y] bool) and ``colour`` (a pixel touching a masked cell takes
    the colour).
    ``x_edges``/``y_edges`` are the cells' edges (data units, positive); ``cells`` keeps what was
    given (values or mask) for inspection. Rasters of the same cells on panels of the same size and
    limits (small multiples) may share a ``cache`` dict, so that the pixels are made once.
    """

    def __init__(
        self,
        ax: Any,
        x_edges: FloatArray,
        y_edges: FloatArray,
        *,
        colours: Any = None,
        mask: Any = None,
        colour: Any = None,
        cells: Any = None,
        cache: dict[Any, Any] | None = None,
        **kwargs: Any,
    ) -> None:
        super().__init__(ax.bbox, origin="lower", interpolation="nearest", **kwargs)
        self._ax = ax
        self.log_x, self.log_y = np.log10(x_edges), np.log10(y_edges)
        if colours is not None and np.asarray(colours).dtype != np.uint8:
            colours = np.round(np.asarray(colours) * 255).astype(np.uint8)
        self.colours = colours
        self.mask = None if mask is None else np.asarray(mask, bool)
        self.colour = colour
        self.cells = cells if cells is not None else self.mask
        self.cache = cache
        self.set_clip_box(ax.bbox)

    def pixels(self, width: int, height: int) -> Any:
        """The image for an axes box of ``width`` x ``height`` pixels at the axes' current limits."""
        x_lim, y_lim = np.log10(self._ax.get_xlim()), np.log10(self._ax.get_ylim())
        window = (x_lim[0], x_lim[1], y_lim[0], y_lim[1])
        key = (*window, width, height)
        if self.cache is not None and key in self.cache:
            return self.cache[key].copy()
        if self.colours is not None:
            pixels = colour_pixels(self.colours, self.log_x, self.log_y, window, (width, height))
        else:
            pixels = mask_pixels(self.mask, self.colour, self.log_x, self.log_y, window, (width, height))
        if self.cache is not None:
            self.cache[key] = pixels.copy()
        return pixels

    def draw(self, renderer: Any) -> None:
        disabled = getattr(renderer.draw_image, "__wrapped__", None) is RendererBase.draw_image
        if not self.get_visible() or disabled:
            return  # (matplotlib's layout pass swaps the renderer's draw methods for no-ops)
        scale = renderer.get_image_magnification() if renderer.option_scale_image() else 1.0
        box = self._ax.bbox
        width, height = max(round(box.width * scale), 1), max(round(box.height * scale), 1)
        pixels = self.pixels(width, height)
        alpha = self.get_alpha()
        if alpha is not None:
            pixels[..., 3] = np.round(pixels[..., 3] * alpha).astype(np.uint8)
        self.set_data(pixels)  # kept for inspection; drawn as is, one image pixel per output pixel
        gc = renderer.new_gc()
        self._set_gc_clip(gc)
        gc.set_gid(self.get_gid())
        renderer.draw_image(gc, box.x0, box.y0, pixels)  # rows up, as the renderers take them
        gc.restore()
        self.stale = False
