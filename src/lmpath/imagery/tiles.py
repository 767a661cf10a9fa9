"""A tile mosaic of the fence from a web provider (fetched through the cache) or a local tile set:
choose the zoom, check the tile budget, fetch, then stitch into an array or a GeoTIFF.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import httpx

from lmpath.atomic import atomic_path
from lmpath.errors import ConfigError, ImageryError, TileFetchError
from lmpath.imagery.cache import MemoryTileStore, SqliteTileCache, TileStore
from lmpath.imagery.decode import BadTile, decode_any
from lmpath.imagery.fetch_http import USER_AGENT, FetchReport, TileFetcher, fetch_tiles
from lmpath.imagery.local_tiles import LocalTiles
from lmpath.imagery.mercator import PixelGrid, Tile, zoom_for_gsd
from lmpath.imagery.model import Imagery, missing_fraction
from lmpath.imagery.mosaic import ArraySink, GeoTiffSink, TileGetter, compose
from lmpath.imagery.providers import TileProvider

if TYPE_CHECKING:
    from lmpath.params import ImageryParams
    from lmpath.progress import ProgressFactory

log = logging.getLogger("lmpath")


@dataclass(frozen=True)
class MosaicSummary:
    """What :func:`write_mosaic` wrote and how it got the tiles."""

    path: Path
    source: str
    attribution: str | None
    zoom: int
    tile_size: int
    width: int
    height: int
    n_tiles: int
    cached: int
    fetched: int
    bytes: int
    missing_tiles: int
    missing_fraction: float


@dataclass
class TileSet:
    """A resolved tile source, ready to stitch."""

    label: str
    attribution: str | None
    grid: PixelGrid
    get: TileGetter
    report: FetchReport = field(default_factory=lambda: FetchReport(total=0))


def choose_zoom(
    params: ImageryParams, lat: float, tile_size: int, zooms: tuple[int, ...], label: str
) -> int:
    """The zoom asked for, or the coarsest available one at least as fine as ``params.gsd_m``.

    ``zooms`` are the levels the source has (a web provider: 0 .. its max zoom).
    """
    if params.zoom is not None:
        if params.zoom not in zooms:
            raise ConfigError(
                f"zoom {params.zoom} is not available from {label} (it has {zooms[0]}..{zooms[-1]})"
            )
        return params.zoom
    if params.gsd_m is None:
        raise ConfigError("give a ground resolution (gsd_m / --gsd) or a zoom (--zoom)")
    want = zoom_for_gsd(params.gsd_m, lat, tile_size)
    finer = [z for z in zooms if z >= want]
    if not finer:
        log.warning(
            "%s goes no deeper than zoom %d, coarser than the %.3g m/px asked for",
            label,
            zooms[-1],
            params.gsd_m,
        )
        return zooms[-1]
    return finer[0]


def plan_grid(
    padded: tuple[float, float, float, float],
    z: int,
    tile_size: int,
    max_tiles: int,
    bytes_per_tile: int,
) -> PixelGrid:
    """The pixel window at zoom ``z``; over ``max_tiles`` raises a :class:`ConfigError` saying how
    many tiles it needs and how to go on.
    """
    grid = PixelGrid.for_bounds(padded, z, tile_size)
    n = grid.n_tiles
    log.info(
        "mosaic at zoom %d: %d x %d px, %d tiles of %d px (~%.1f MB to fetch at most)",
        z,
        grid.width,
        grid.height,
        n,
        tile_size,
        n * bytes_per_tile / 1e6,
    )
    if n > max_tiles:
        coarser = PixelGrid.for_bounds(padded, z - 1, tile_size).n_tiles if z > 0 else n
        size = f" (~{n * bytes_per_tile / 1e6:.0f} MB)" if bytes_per_tile else ""
        raise ConfigError(
            f"the mosaic needs {n} tiles at zoom {z}{size}, over the limit of {max_tiles}; "
            f"raise it with --max-tiles {n} (or max_tiles in [imagery]), "
            f"or ask for a coarser --gsd/--zoom (zoom {z - 1} needs {coarser})"
        )
    return grid


def _center_lat(padded: tuple[float, float, float, float]) -> float:
    return (padded[1] + padded[3]) / 2


@contextlib.contextmanager
def web_tiles(
    provider: TileProvider,
    padded: tuple[float, float, float, float],
    params: ImageryParams,
    *,
    client: httpx.Client | None,
    token: str | None,
    progress: ProgressFactory | None,
) -> Iterator[TileSet]:
    """Fetch (or, offline, look up) the tiles of the fence into the store and yield them."""
    if not params.offline:
        provider.check_token(token)
    deepest = provider.max_zoom
    if params.zoom is not None and params.zoom > deepest:
        log.warning(
            "zoom %d is deeper than %s usually serves (%d); expect placeholder or missing tiles",
            params.zoom,
            provider.label,
            deepest,
        )
        deepest = params.zoom
    zooms = tuple(range(deepest + 1))
    z = choose_zoom(params, _center_lat(padded), provider.tile_size, zooms, provider.label)
    grid = plan_grid(padded, z, provider.tile_size, params.max_tiles, provider.bytes_per_tile)
    store: TileStore = (
        MemoryTileStore() if params.cache_dir is None else SqliteTileCache(params.cache_dir)
    )
    own_client = client is None and not params.offline
    http = _default_client(params) if own_client else client
    try:
        fetcher: TileFetcher | None = None
        if not params.offline:
            assert http is not None
            fetcher = TileFetcher(
                provider,
                http,
                token=token,
                retries=params.retries,
                backoff_s=params.backoff_s,
                timeout_s=params.timeout_s,
            )
        report = fetch_tiles(
            grid.tiles(),
            store,
            provider,
            fetcher,
            concurrency=params.concurrency,
            progress=progress,
        )
        log.info(
            "tiles: %d cached, %d fetched (%.1f MB), %d missing",
            report.cached,
            report.fetched,
            report.bytes / 1e6,
            len(report.missing),
        )
        if report.missing and not params.allow_missing:
            raise _missing_error(report, provider.label, z, params)

        def get(t: Tile) -> bytes | None:
            return store.get(provider.id, t)

        yield TileSet(provider.label, provider.attribution, grid, get, report)
    finally:
        store.close()
        if own_client and http is not None:
            http.close()


def _default_client(params: ImageryParams) -> httpx.Client:
    n = params.concurrency
    return httpx.Client(
        headers={"User-Agent": USER_AGENT},
        timeout=params.timeout_s,
        follow_redirects=True,
        limits=httpx.Limits(max_connections=n, max_keepalive_connections=n),
    )


def _missing_error(
    report: FetchReport, label: str, z: int, params: ImageryParams
) -> TileFetchError:
    n, total = len(report.missing), report.total
    first, why = next(iter(report.missing.items()))
    where = f"{label}, zoom {z}"
    if params.offline:
        cache = params.cache_dir or "(no cache folder given)"
        return TileFetchError(
            f"offline: {n} of {total} tiles ({where}) are not in the cache {cache}; "
            "run once online to fill it, or pass --allow-missing to leave them blank"
        )
    return TileFetchError(
        f"{n} of {total} tiles ({where}) could not be fetched; first: "
        f"{first.z}/{first.x}/{first.y}: {why}. Run again to retry them (fetched tiles are "
        "cached when a cache folder is set), or pass --allow-missing to leave them blank"
    )


@contextlib.contextmanager
def local_tiles(
    tiles: LocalTiles, padded: tuple[float, float, float, float], params: ImageryParams
) -> Iterator[TileSet]:
    """The fence's tiles from a local tile set; absent ones stop the run unless allowed."""
    try:
        tile_size = params.tile_size or _probe_tile_size(tiles)
        z = choose_zoom(params, _center_lat(padded), tile_size, tiles.zooms(), tiles.label)
        grid = plan_grid(padded, z, tile_size, params.max_tiles, 0)
        absent = [t for t in grid.tiles() if not tiles.has(t)]
        report = FetchReport(total=grid.n_tiles, cached=grid.n_tiles - len(absent))
        report.missing.update(dict.fromkeys(absent, "not in the tile set"))
        if absent and not params.allow_missing:
            raise TileFetchError(
                f"{len(absent)} of {grid.n_tiles} tiles at zoom {z} are not in {tiles.label}; "
                "pass --allow-missing to leave them blank"
            )
        yield TileSet(tiles.label, tiles.attribution, grid, tiles.get, report)
    finally:
        tiles.close()


def _probe_tile_size(tiles: LocalTiles) -> int:
    """Tile edge from one tile of the deepest level (local sets do not record it)."""
    data = tiles.sample(tiles.zooms()[-1])
    if data is None:
        return 256
    try:
        rgb, _ = decode_any(data)
    except BadTile as exc:
        raise ImageryError(f"a tile does not decode: {exc}", path=tiles.label) from None
    return int(rgb.shape[0])


def to_imagery(src: TileSet, progress: ProgressFactory | None = None) -> Imagery:
    """Stitch the tiles into an in-memory :class:`Imagery`."""
    sink = ArraySink(src.grid)
    bad = compose(src.grid, src.get, sink, progress=progress)
    _log_bad(bad, src.report.missing)
    raster = sink.raster()
    return Imagery(raster, src.attribution, src.label, src.grid.z, missing_fraction(raster.valid))


def to_geotiff(
    src: TileSet, out: str | Path, progress: ProgressFactory | None = None
) -> MosaicSummary:
    """Stitch the tiles into a GeoTIFF at ``out``, window by window, atomically."""
    out = Path(out)
    with atomic_path(out) as tmp, GeoTiffSink(tmp, src.grid, attribution=src.attribution) as sink:
        bad = compose(src.grid, src.get, sink, progress=progress)
    _log_bad(bad, src.report.missing)
    g = src.grid
    frac = sink.invalid_pixels / (g.width * g.height)
    r = src.report
    return MosaicSummary(
        out, src.label, src.attribution, g.z, g.tile_size, g.width, g.height, g.n_tiles,
        r.cached, r.fetched, r.bytes, len(bad), frac,
    )  # fmt: skip


def _log_bad(bad: dict[Tile, str], known: dict[Tile, str]) -> None:
    if bad:
        t, why = next(iter(bad.items()))
        why = known.get(t, why)
        log.warning("%d tile(s) left blank (first: %d/%d/%d: %s)", len(bad), t.z, t.x, t.y, why)
