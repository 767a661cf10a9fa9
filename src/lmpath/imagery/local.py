"""Local rasters: a window of a GeoTIFF (any CRS) around the fence, turned into RGB uint8."""

from __future__ import annotations

import logging
import math
import warnings
from pathlib import Path

import numpy as np
import rasterio
from affine import Affine
from rasterio.enums import ColorInterp, Resampling
from rasterio.errors import NotGeoreferencedWarning, RasterioError
from rasterio.io import DatasetReader
from rasterio.vrt import WarpedVRT
from rasterio.warp import transform_bounds
from rasterio.windows import Window, from_bounds

from lmpath.errors import ImageryError
from lmpath.imagery.model import Imagery, missing_fraction
from lmpath.types import GeoRaster

log = logging.getLogger("lmpath")


def to_rgb8(
    bands: np.ndarray, interp: tuple[ColorInterp, ...] = ()
) -> tuple[np.ndarray, np.ndarray]:
    """Bands (C, H, W) of any dtype to an (H, W, 3) uint8 image and an alpha-derived (H, W) mask.

    One band is grey, two are grey + alpha, three or more are R, G, B (+ alpha), found by colour
    interpretation when the file says. Non-uint8 data is stretched linearly between its 2nd and
    98th percentiles, as GIS viewers do.

    >>> rgb, ok = to_rgb8(np.full((1, 2, 2), 7, np.uint8))
    >>> rgb.shape, int(rgb[0, 0, 2]), bool(ok.all())
    ((2, 2, 3), 7, True)
    """
    c = bands.shape[0]
    role = {ci: i for i, ci in enumerate(interp)}
    alpha_i = role.get(ColorInterp.alpha, 1 if c == 2 else (3 if c == 4 else None))
    if all(k in role for k in (ColorInterp.red, ColorInterp.green, ColorInterp.blue)):
        idx = [role[ColorInterp.red], role[ColorInterp.green], role[ColorInterp.blue]]
    elif c >= 3:
        idx = [0, 1, 2]
    else:
        idx = [0, 0, 0]
    alpha = np.ones(bands.shape[1:], bool) if alpha_i is None else bands[alpha_i] > 0
    colour = bands[sorted(set(idx))]
    if colour.dtype != np.uint8:
        colour = _stretch(colour, alpha)
    pos = {b: i for i, b in enumerate(sorted(set(idx)))}
    rgb = np.empty((*bands.shape[1:], 3), np.uint8)
    for k, b in enumerate(idx):
        rgb[:, :, k] = colour[pos[b]]
    return rgb, alpha


def _stretch(colour: np.ndarray, valid: np.ndarray) -> np.ndarray:
    step = max(1, int(math.sqrt(valid.size / 250_000)))  # percentiles from a subsample
    sample = colour[:, ::step, ::step][:, valid[::step, ::step]]
    if sample.size == 0:
        return np.zeros(colour.shape, np.uint8)
    lo, hi = np.percentile(sample.astype(np.float32), [2, 98])
    log.info("stretching %s imagery to 8 bits between %.4g and %.4g", colour.dtype, lo, hi)
    scale = 255.0 / (hi - lo) if hi > lo else 0.0
    out = np.empty(colour.shape, np.uint8)
    for i in range(colour.shape[0]):  # band by band keeps the float copy small
        out[i] = np.clip((colour[i].astype(np.float32) - lo) * scale, 0, 255).astype(np.uint8)
    return out


def read_geotiff_window(
    path: str | Path, bounds_lonlat: tuple[float, float, float, float]
) -> Imagery:
    """The part of a GeoTIFF covering ``bounds_lonlat`` (already padded), as RGB uint8 in its CRS.

    Pixels of the requested window outside the file, or masked in it, are invalid. A rotated file
    is read through a north-up warped view in its own CRS.

    Raises
    ------
    ImageryError
        No such file, not a raster, no CRS, or the file does not overlap the bounds.
    """
    p = Path(path)
    if not p.is_file():
        raise ImageryError("no such raster file", path=p)
    try:
        with warnings.catch_warnings():  # a file without georeference gets our error instead
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            ds = rasterio.open(p)
        with ds:
            if ds.crs is None:
                raise ImageryError("raster has no CRS (georeference it first)", path=p)
            attribution = _attribution(ds.tags())
            if ds.transform.b != 0 or ds.transform.d != 0:
                log.info("%s has a rotated geotransform; reading it warped north-up", p)
                with WarpedVRT(ds, resampling=Resampling.bilinear) as vrt:
                    raster = _read_window(vrt, p, bounds_lonlat)
            else:
                raster = _read_window(ds, p, bounds_lonlat)
    except RasterioError as exc:
        raise ImageryError(f"not a readable raster: {exc}", path=p) from None
    return Imagery(raster, attribution, str(p), None, missing_fraction(raster.valid))


def _fmt_bounds(b: tuple[float, ...]) -> str:
    """``(w, s, e, n)`` as ``lon 9.16..9.17, lat 49.75..49.76``."""
    return f"lon {b[0]:.5f}..{b[2]:.5f}, lat {b[1]:.5f}..{b[3]:.5f}"


def _read_window(
    ds: DatasetReader | WarpedVRT, p: Path, bounds_lonlat: tuple[float, float, float, float]
) -> GeoRaster:
    left, bottom, right, top = transform_bounds("EPSG:4326", ds.crs, *bounds_lonlat)
    win = from_bounds(left, bottom, right, top, ds.transform)
    col0, row0 = math.floor(win.col_off + 1e-6), math.floor(win.row_off + 1e-6)
    w = max(1, math.ceil(win.col_off + win.width - 1e-6) - col0)
    h = max(1, math.ceil(win.row_off + win.height - 1e-6) - row0)
    c0, r0 = max(col0, 0), max(row0, 0)
    c1, r1 = min(col0 + w, ds.width), min(row0 + h, ds.height)
    if c1 <= c0 or r1 <= r0:
        own = transform_bounds(ds.crs, "EPSG:4326", *ds.bounds)
        raise ImageryError(
            f"raster does not cover the fence: the raster spans {_fmt_bounds(own)}, "
            f"the fence (with its margin) {_fmt_bounds(bounds_lonlat)}",
            path=p,
        )
    inner = Window(c0, r0, c1 - c0, r1 - r0)
    bands = ds.read(window=inner)
    mask = ds.dataset_mask(window=inner) > 0
    interp = tuple(ds.colorinterp)
    if interp and interp[0] == ColorInterp.palette:
        bands = expand_palette(bands[0], ds.colormap(1))
        interp = (ColorInterp.red, ColorInterp.green, ColorInterp.blue, ColorInterp.alpha)
    rgb_in, alpha = to_rgb8(bands, interp)
    rgb = np.zeros((h, w, 3), np.uint8)
    valid = np.zeros((h, w), bool)
    sl = (slice(r0 - row0, r1 - row0), slice(c0 - col0, c1 - col0))
    rgb[sl] = rgb_in
    valid[sl] = mask & alpha
    transform = ds.transform @ Affine.translation(col0, row0)
    return GeoRaster(rgb, transform, ds.crs.to_string(), None if valid.all() else valid)


def expand_palette(index: np.ndarray, cmap: dict[int, tuple[int, ...]]) -> np.ndarray:
    """A paletted band (H, W) to RGBA bands (4, H, W) through its colour map."""
    lut = np.zeros((256, 4), np.uint8)
    for k, v in cmap.items():
        if 0 <= k < 256:
            lut[k, : len(v)] = v[:4]
    return np.moveaxis(lut[index.astype(np.uint8)], -1, 0)


def _attribution(tags: dict[str, str]) -> str | None:
    """The file's own copyright/attribution tag, if it has one."""
    for key in ("TIFFTAG_COPYRIGHT", "ATTRIBUTION", "attribution", "COPYRIGHT"):
        if tags.get(key):
            return str(tags[key])
    return None
