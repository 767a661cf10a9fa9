"""Stitch tiles into the cropped mosaic, one tile row at a time, into an array or a GeoTIFF.

Memory stays bounded by one tile row plus one output strip (both uint8): the GeoTIFF sink writes
whole 256-row block strips as they fill, with GDAL's block cache kept small.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import Protocol

import numpy as np
import rasterio

from lmpath.imagery.decode import BadTile, decode_tile
from lmpath.imagery.mercator import PixelGrid, Tile
from lmpath.progress import ProgressBar, ProgressFactory, get_progress
from lmpath.types import GeoRaster

log = logging.getLogger("lmpath")

BLOCK = 256  # output GeoTIFF block edge and strip height
TileGetter = Callable[[Tile], bytes | None]


class Sink(Protocol):
    """Receives the mosaic as full-width strips, top to bottom."""

    def write(self, row0: int, rgb: np.ndarray, valid: np.ndarray) -> None:
        """Rows ``row0 .. row0 + len(rgb)`` of the image: (h, W, 3) uint8 and (h, W) bool."""
        ...


class ArraySink:
    """Collects the mosaic in memory (uint8 + bool mask)."""

    def __init__(self, grid: PixelGrid) -> None:
        self.grid = grid
        self.rgb = np.zeros((grid.height, grid.width, 3), np.uint8)
        self.valid = np.zeros((grid.height, grid.width), bool)

    def write(self, row0: int, rgb: np.ndarray, valid: np.ndarray) -> None:
        """Copy a strip in."""
        self.rgb[row0 : row0 + len(rgb)] = rgb
        self.valid[row0 : row0 + len(rgb)] = valid

    def raster(self) -> GeoRaster:
        """The mosaic as an EPSG:3857 raster (``valid`` None when complete)."""
        valid = None if self.valid.all() else self.valid
        return GeoRaster(self.rgb, self.grid.transform, "EPSG:3857", valid)


class GeoTiffSink:
    """Writes the mosaic window by window into a tiled, deflate-compressed RGB GeoTIFF with an
    internal nodata mask; use as a context manager around :func:`compose`.
    """

    def __init__(
        self, path: str | Path, grid: PixelGrid, *, attribution: str | None = None
    ) -> None:
        self.path = Path(path)
        self.grid = grid
        self.attribution = attribution
        self._env = rasterio.Env(GDAL_CACHEMAX=64, GDAL_TIFF_INTERNAL_MASK=True)
        self._ds: rasterio.io.DatasetWriter | None = None
        self.invalid_pixels = 0

    def __enter__(self) -> GeoTiffSink:
        g = self.grid
        tiled = g.width >= BLOCK and g.height >= BLOCK
        profile: dict[str, object] = {
            "driver": "GTiff",
            "width": g.width,
            "height": g.height,
            "count": 3,
            "dtype": "uint8",
            "crs": "EPSG:3857",
            "transform": g.transform,
            "compress": "deflate",
            "photometric": "RGB",
            "tiled": tiled,
            "BIGTIFF": "IF_SAFER",
        }
        if tiled:
            profile.update(blockxsize=BLOCK, blockysize=BLOCK)
        self._env.__enter__()
        self._ds = rasterio.open(self.path, "w", **profile)
        if self.attribution:
            self._ds.update_tags(TIFFTAG_COPYRIGHT=self.attribution, ATTRIBUTION=self.attribution)
        return self

    def write(self, row0: int, rgb: np.ndarray, valid: np.ndarray) -> None:
        """Write one strip and its mask."""
        assert self._ds is not None, "use GeoTiffSink as a context manager"
        window = rasterio.windows.Window(0, row0, rgb.shape[1], rgb.shape[0])
        self._ds.write(np.moveaxis(rgb, -1, 0), window=window)
        self._ds.write_mask(valid.astype(np.uint8) * 255, window=window)
        self.invalid_pixels += valid.size - int(np.count_nonzero(valid))

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._ds is not None:
            self._ds.close()
        self._env.__exit__(exc_type, exc, tb)


def compose(
    grid: PixelGrid,
    get: TileGetter,
    sink: Sink,
    *,
    progress: ProgressFactory | None = None,
) -> dict[Tile, str]:
    """Decode the tiles of ``grid`` row by row and hand ``sink`` full-width strips of ``BLOCK`` rows.

    A tile ``get`` returns None for, or one that does not decode, is left as nodata; the returned
    dict names each with the reason.

    Examples
    --------
    >>> g = PixelGrid(1, 256, 100, 200, 50, 20)
    >>> sink = ArraySink(g)
    >>> compose(g, lambda t: None, sink)
    {Tile(z=1, x=0, y=0): 'no tile'}
    >>> bool(sink.valid.any())
    False
    """
    ts = grid.tile_size
    width = grid.width
    strip_rgb = np.zeros((min(BLOCK, grid.height), width, 3), np.uint8)
    strip_valid = np.zeros(strip_rgb.shape[:2], bool)
    filled, out_row = 0, 0  # rows in the strip; image row the strip starts at
    bad: dict[Tile, str] = {}
    bar = get_progress(progress)(grid.n_tiles, "mosaic")
    try:
        for ty in grid.tile_rows:
            row_rgb, row_valid = _tile_row(grid, ty, get, bad, bar)
            top = max(grid.row0 - ty * ts, 0)  # first tile-row pixel row inside the crop
            bottom = min(grid.row0 + grid.height - ty * ts, ts)
            src = top
            while src < bottom:
                n = min(bottom - src, len(strip_rgb) - filled)
                strip_rgb[filled : filled + n] = row_rgb[src : src + n]
                strip_valid[filled : filled + n] = row_valid[src : src + n]
                filled, src = filled + n, src + n
                if filled == len(strip_rgb) or out_row + filled == grid.height:
                    sink.write(out_row, strip_rgb[:filled], strip_valid[:filled])
                    out_row, filled = out_row + filled, 0
    finally:
        bar.close()
    return bad


def _tile_row(
    grid: PixelGrid, ty: int, get: TileGetter, bad: dict[Tile, str], bar: ProgressBar
) -> tuple[np.ndarray, np.ndarray]:
    """One tile row decoded and cropped in x to the grid: (ts, W, 3) and (ts, W)."""
    ts = grid.tile_size
    rgb = np.zeros((ts, grid.width, 3), np.uint8)
    valid = np.zeros((ts, grid.width), bool)
    for tx in grid.tile_cols:
        tile = grid.tile(tx, ty)
        x0 = tx * ts - grid.col0  # tile's left edge in crop columns (may be negative)
        a, b = max(x0, 0), min(x0 + ts, grid.width)
        data = get(tile)
        if data is None:
            bad[tile] = "no tile"
        else:
            try:
                t_rgb, t_valid = decode_tile(data, ts)
            except BadTile as exc:
                bad[tile] = str(exc)
            else:
                rgb[:, a:b] = t_rgb[:, a - x0 : b - x0]
                valid[:, a:b] = t_valid[:, a - x0 : b - x0]
        bar.update(1)
    return rgb, valid
