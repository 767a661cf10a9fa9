"""Reprojection of a :class:`~lmpath.types.GeoRaster` to another CRS with ``rasterio.warp``."""

from __future__ import annotations

import math

import numpy as np
from affine import Affine
from rasterio.crs import CRS
from rasterio.enums import Resampling
from rasterio.errors import CRSError, RasterioError
from rasterio.warp import reproject, transform_bounds
from rasterio.warp import transform as warp_transform

from lmpath.errors import ConfigError, ImageryError
from lmpath.types import GeoRaster

RESAMPLING_CHOICES = tuple(r.name for r in Resampling)


def default_resampling(data: np.ndarray) -> str:
    """``nearest`` for 2-D integer/bool rasters (class maps), ``bilinear`` for float or multi-band.

    >>> default_resampling(np.zeros((2, 2), np.uint8))
    'nearest'
    >>> default_resampling(np.zeros((2, 2, 3), np.uint8))
    'bilinear'
    """
    if data.ndim == 2 and (np.issubdtype(data.dtype, np.integer) or data.dtype == np.bool_):
        return "nearest"
    return "bilinear"


def _resampling(name: str) -> Resampling:
    try:
        return Resampling[name]
    except KeyError:
        raise ConfigError(
            f"unknown resampling {name!r}; choose one of: {', '.join(RESAMPLING_CHOICES)}"
        ) from None


def _dst_crs(dst_crs: str) -> CRS:
    try:
        return CRS.from_user_input(dst_crs)
    except CRSError as exc:
        raise ConfigError(f"not a CRS rasterio understands: {dst_crs!r} ({exc})") from None


def raster_bounds(raster: GeoRaster) -> tuple[float, float, float, float]:
    """(minx, miny, maxx, maxy) of a north-up raster (``GeoRaster.bounds`` without affine's ``*``)."""
    t = raster.transform
    x0, x1 = sorted((t.c, t.c + t.a * raster.width))
    y0, y1 = sorted((t.f, t.f + t.e * raster.height))
    return x0, y0, x1, y1


def default_resolution(raster: GeoRaster, crs: CRS) -> float:
    """Square pixel size in ``crs`` that keeps the source's pixel count along its diagonal.

    This is GDAL's rule (``GDALSuggestedWarpOutput``), so a Web Mercator image comes out at its
    ground metres per pixel in UTM.
    """
    t = raster.transform
    xs = [t.c, t.c + t.a * raster.width]
    ys = [t.f, t.f + t.e * raster.height]
    dx, dy = warp_transform(raster.crs, crs, xs, ys)
    return math.hypot(dx[1] - dx[0], dy[1] - dy[0]) / math.hypot(raster.width, raster.height)


def _dst_grid(
    raster: GeoRaster,
    crs: CRS,
    resolution_m: float | None,
    bounds: tuple[float, float, float, float] | None,
) -> tuple[Affine, int, int]:
    """Destination transform, width and height (whole output pixels, square)."""
    if resolution_m is not None and not (math.isfinite(resolution_m) and resolution_m > 0):
        raise ConfigError(f"resolution_m must be positive, got {resolution_m}")
    if bounds is None:
        bounds = transform_bounds(raster.crs, crs, *raster_bounds(raster), densify_pts=21)
    minx, miny, maxx, maxy = (float(v) for v in bounds)
    if not (all(math.isfinite(v) for v in bounds) and minx < maxx and miny < maxy):
        raise ConfigError(
            f"bounds must be finite (minx, miny, maxx, maxy) with min < max: {bounds}"
        )
    res = default_resolution(raster, crs) if resolution_m is None else resolution_m
    w = max(1, math.ceil((maxx - minx) / res - 1e-9))
    h = max(1, math.ceil((maxy - miny) / res - 1e-9))
    return Affine(res, 0.0, minx, 0.0, -res, maxy), w, h


def reproject_raster(
    raster: GeoRaster,
    dst_crs: str,
    *,
    resolution_m: float | None = None,
    bounds: tuple[float, float, float, float] | None = None,
    resampling: str | None = None,
) -> GeoRaster:
    """Warp ``raster`` onto a north-up grid in ``dst_crs``.

    Parameters
    ----------
    raster
        The source; (H, W) or (H, W, C), any dtype rasterio handles (bool is carried as uint8).
    dst_crs
        Target CRS, e.g. ``"EPSG:32633"``.
    resolution_m
        Square pixel size in target CRS units; default: what ``rasterio`` computes, which keeps
        about the source's pixel count (so a Web Mercator image comes out at its ground metres).
    bounds
        (minx, miny, maxx, maxy) of the output in ``dst_crs``; default: the source's footprint.
    resampling
        A :class:`rasterio.enums.Resampling` name; default :func:`default_resampling`.

    Returns
    -------
    GeoRaster
        Same dtype and band count. ``valid`` is False where the output falls outside the source
        or draws on an invalid source pixel; it is None when every output pixel is valid.

    Examples
    --------
    >>> src = GeoRaster(np.ones((4, 4), np.uint8), Affine(1, 0, 500000, 0, -1, 5000004), "EPSG:32633")
    >>> out = reproject_raster(src, "EPSG:32633", resolution_m=2.0)
    >>> out.data.shape, out.pixel_size
    ((2, 2), (2.0, 2.0))
    """
    crs = _dst_crs(dst_crs)
    method = _resampling(resampling or default_resampling(raster.data))
    transform, width, height = _dst_grid(raster, crs, resolution_m, bounds)
    data = raster.data.astype(np.uint8) if raster.data.dtype == np.bool_ else raster.data
    bands = data[None] if data.ndim == 2 else np.moveaxis(data, -1, 0)
    out = np.zeros((bands.shape[0], height, width), dtype=data.dtype)
    src_valid = np.full(raster.data.shape[:2], 255, np.uint8)
    if raster.valid is not None:
        src_valid[~raster.valid] = 0
    dst_valid = np.zeros((height, width), np.uint8)
    common = {
        "src_transform": raster.transform,
        "src_crs": raster.crs,
        "dst_transform": transform,
        "dst_crs": crs,
    }
    try:
        reproject(np.ascontiguousarray(bands), out, resampling=method, **common)
        # The mask goes through the same kernel: 255 survives only where every source pixel the
        # kernel touched was valid (nearest: where the nearest one was).
        reproject(src_valid, dst_valid, resampling=method, dst_nodata=0, **common)
    except (RasterioError, ValueError) as exc:
        raise ImageryError(f"cannot reproject from {raster.crs} to {dst_crs}: {exc}") from None
    valid = dst_valid == 255
    res = out[0] if raster.data.ndim == 2 else np.moveaxis(out, 0, -1)
    if raster.data.dtype == np.bool_:
        res = res.astype(bool)
    return GeoRaster(
        np.ascontiguousarray(res), transform, crs.to_string(), None if valid.all() else valid
    )
