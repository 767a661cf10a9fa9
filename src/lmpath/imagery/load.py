"""The imagery stage's front door: any source (provider, URL template, local file) to :class:`Imagery`."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

from lmpath.errors import ConfigError
from lmpath.imagery.local import read_geotiff_window
from lmpath.imagery.mercator import pad_bounds_lonlat
from lmpath.imagery.model import Imagery

if TYPE_CHECKING:
    import httpx

    from lmpath.params import ImageryParams
    from lmpath.progress import ProgressFactory

log = logging.getLogger("lmpath")

GEOTIFF_SUFFIXES = (".tif", ".tiff", ".gtiff", ".geotiff")


def load_imagery(
    source: str,
    bounds_lonlat: tuple[float, float, float, float],
    params: ImageryParams,
    *,
    client: httpx.Client | None = None,
    token: str | None = None,
    progress: ProgressFactory | None = None,
) -> Imagery:
    """An RGB uint8 image of ``bounds_lonlat`` grown by ``params.margin_m``.

    Parameters
    ----------
    source
        A local path (GeoTIFF in any CRS, ``.mbtiles``, a ``z/x/y`` tile folder), a provider name
        (``esri``, ``mapbox``, ``google``) or a URL template with ``{z}``, ``{x}``, ``{y}``,
        ``{-y}`` or ``{q}``.
    bounds_lonlat
        (min lon, min lat, max lon, max lat) of the fence, WGS84.
    params
        Zoom or ground resolution, cache, tile limit, offline and missing-tile policy.
    client
        The ``httpx.Client`` for web tiles (tests pass one bound to a loopback server).
    token
        The provider's access token (Mapbox); it never reaches the cache, logs or the result.
    progress
        Progress callbacks for tile fetching.

    Raises
    ------
    ImageryError
        The source cannot be read or does not cover the bounds; TileFetchError for tiles.
    ConfigError
        The source is neither a path, a provider nor a template.
    """
    padded = pad_bounds_lonlat(bounds_lonlat, params.margin_m)
    path = Path(source).expanduser()
    if path.is_file() and path.suffix.lower() in GEOTIFF_SUFFIXES:
        return read_geotiff_window(path, padded)
    if path.is_file() and path.suffix.lower() != ".mbtiles":
        # Anything else rasterio can open with a CRS (JPEG2000, VRT, ...) is read the same way.
        return read_geotiff_window(path, padded)
    raise ConfigError(
        f"imagery source {source!r} is not an existing raster file; web tiles and tile folders "
        "are not wired up yet"
    )
