"""Imagery stage: web map tiles (fetched, cached, stitched) or local rasters, as one RGB image.

The pipeline calls :func:`load_imagery` and then :func:`reproject_raster` to bring the image into
its local metric frame.
"""

from lmpath.imagery.load import load_imagery
from lmpath.imagery.model import Imagery
from lmpath.imagery.warp import reproject_raster

__all__ = ["Imagery", "load_imagery", "reproject_raster"]
