"""The imagery stage's front door: any source (provider, URL template, local file) to :class:`Imagery`."""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from lmpath.errors import ConfigError
from lmpath.imagery.local import read_geotiff_window
from lmpath.imagery.local_tiles import open_local_tiles
from lmpath.imagery.mercator import pad_bounds_lonlat
from lmpath.imagery.model import Imagery
from lmpath.imagery.providers import PROVIDERS, provider_for
from lmpath.imagery.tiles import (
    MosaicSummary,
    TileSet,
    local_tiles,
    to_geotiff,
    to_imagery,
    web_tiles,
)

if TYPE_CHECKING:
    import httpx

    from lmpath.params import ImageryParams
    from lmpath.progress import ProgressFactory

log = logging.getLogger("lmpath")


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
    if path.is_file() and path.suffix.lower() != ".mbtiles":
        # A GeoTIFF, or anything else rasterio opens with a CRS (JPEG2000, VRT, ...).
        return read_geotiff_window(path, padded)
    with _open_tiles(source, padded, params, client=client, token=token, progress=progress) as src:
        return to_imagery(src, progress)


def write_mosaic(
    source: str,
    bounds_lonlat: tuple[float, float, float, float],
    params: ImageryParams,
    out: str | Path,
    *,
    client: httpx.Client | None = None,
    token: str | None = None,
    progress: ProgressFactory | None = None,
) -> MosaicSummary:
    """Write the tile mosaic of ``bounds_lonlat`` (plus ``params.margin_m``) to the GeoTIFF ``out``.

    Like :func:`load_imagery` for tile sources, but the image goes to disk window by window, so a
    mosaic larger than memory is fine. The file is EPSG:3857, RGB uint8 with an internal nodata
    mask and the attribution in its ``TIFFTAG_COPYRIGHT`` and ``ATTRIBUTION`` tags.
    """
    padded = pad_bounds_lonlat(bounds_lonlat, params.margin_m)
    with _open_tiles(source, padded, params, client=client, token=token, progress=progress) as src:
        return to_geotiff(src, out, progress)


@contextlib.contextmanager
def _open_tiles(
    source: str,
    padded: tuple[float, float, float, float],
    params: ImageryParams,
    *,
    client: httpx.Client | None,
    token: str | None,
    progress: ProgressFactory | None,
) -> Iterator[TileSet]:
    path = Path(source).expanduser()
    if path.is_dir() or (path.is_file() and path.suffix.lower() == ".mbtiles"):
        with local_tiles(open_local_tiles(path), padded, params) as src:
            yield src
        return
    if path.is_file():  # was "neither an existing file or folder, ..." about an existing file
        raise ConfigError(
            f"{source}: a raster file is not a tile source (an .mbtiles file, a z/x/y folder, a "
            "provider or a URL template); a GeoTIFF is used as it is: lmpath plan --imagery "
            f"{source}"
        )
    if "{" not in source and source not in PROVIDERS and ("/" in source or "." in source):
        raise ConfigError(
            f"imagery source {source!r} is neither an existing file or folder, nor a tile "
            f"provider ({', '.join(PROVIDERS.names())}), nor a URL template with {{z}}/{{x}}/{{y}}"
        )
    provider = provider_for(source, params.tile_size)
    with web_tiles(provider, padded, params, client=client, token=token, progress=progress) as src:
        yield src
