"""Burn geometry into a raster grid (which pixels a polygon covers)."""

from __future__ import annotations

import numpy as np
from rasterio.features import geometry_mask
from shapely.geometry.base import BaseGeometry

from lmpath.types import GeoRaster


def area_mask(raster: GeoRaster, geometry: BaseGeometry) -> np.ndarray:
    """(H, W) bool, True for pixels whose centre lies in ``geometry`` (given in ``raster.crs``)."""
    if geometry.is_empty:
        return np.zeros((raster.height, raster.width), dtype=bool)
    return geometry_mask(
        [geometry], out_shape=(raster.height, raster.width), transform=raster.transform, invert=True
    )
