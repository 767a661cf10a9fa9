"""Imagery stage: web map tiles (fetched, cached, stitched) or local rasters, as one RGB image.

The pipeline calls :func:`load_imagery` and then :func:`reproject_raster` to bring the image into
its local metric frame.
"""

from lmpath.imagery.load import load_imagery, write_mosaic
from lmpath.imagery.model import Imagery
from lmpath.imagery.providers import PROVIDERS, TileProvider, provider_for
from lmpath.imagery.tiles import MosaicSummary
from lmpath.imagery.warp import reproject_raster

__all__ = [
    "PROVIDERS",
    "Imagery",
    "MosaicSummary",
    "TileProvider",
    "load_imagery",
    "provider_for",
    "reproject_raster",
    "write_mosaic",
]
