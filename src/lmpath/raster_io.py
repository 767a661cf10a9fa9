"""GeoTIFF reading and (atomic) writing of :class:`~lmpath.types.GeoRaster` with rasterio."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import rasterio
from rasterio.errors import NotGeoreferencedWarning, RasterioError

from lmpath.atomic import atomic_path
from lmpath.errors import ImageryError
from lmpath.types import GeoRaster


def read_geotiff(path: str | Path) -> GeoRaster:
    """Read a GeoTIFF: one band as (H, W), several as (H, W, C); nodata/mask becomes ``valid``.

    Raises
    ------
    ImageryError
        The file is missing, not a raster, or has no CRS.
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
            data = ds.read()
            mask = ds.dataset_mask() > 0
            crs = ds.crs.to_string()
            transform = ds.transform
    except RasterioError as exc:
        raise ImageryError(f"not a readable raster: {exc}", path=p) from None
    arr = data[0] if data.shape[0] == 1 else np.moveaxis(data, 0, -1)
    valid = None if mask.all() else mask
    try:
        return GeoRaster(np.ascontiguousarray(arr), transform, crs, valid)
    except ValueError as exc:
        raise ImageryError(str(exc), path=p) from None


def write_geotiff(path: str | Path, raster: GeoRaster, *, nodata: float | None = None) -> Path:
    """Write ``raster`` as a tiled, deflate-compressed GeoTIFF, atomically.

    Invalid pixels (``raster.valid`` False) are written as ``nodata`` when given, and always as an
    internal mask.
    """
    data = raster.data if raster.data.ndim == 3 else raster.data[:, :, None]
    count = data.shape[2]
    profile = {
        "driver": "GTiff",
        "height": raster.height,
        "width": raster.width,
        "count": count,
        "dtype": data.dtype.name,
        "crs": raster.crs,
        "transform": raster.transform,
        "compress": "deflate",
        "tiled": raster.width >= 256 and raster.height >= 256,
    }
    if profile["tiled"]:
        profile.update(blockxsize=256, blockysize=256)
    if nodata is not None:
        profile["nodata"] = nodata
    if count == 3 and data.dtype == np.uint8:
        profile["photometric"] = "RGB"
    target = Path(path)
    with atomic_path(target) as tmp, rasterio.open(tmp, "w", **profile) as ds:
        out = data
        if nodata is not None and raster.valid is not None:
            out = np.where(raster.valid[:, :, None], data, np.asarray(nodata, dtype=data.dtype))
        ds.write(np.moveaxis(out, -1, 0))
        if raster.valid is not None:
            ds.write_mask(raster.valid.astype(np.uint8) * 255)
    return target
