"""Pure Web Mercator (EPSG:3857) tile maths: tiles, bounds, pixel grids, zoom from ground resolution.

No I/O here. Tiles are ``(z, x, y)`` in the XYZ ("slippy map") scheme: ``y`` counts down from the
north edge. Coordinates in metres are EPSG:3857.

Examples
--------
>>> lonlat_to_tile(0.0, 0.0, 1)
Tile(z=1, x=1, y=1)
>>> round(ground_resolution(0.0, 0, 256), 4)
156543.0339
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from affine import Affine

from lmpath.errors import ConfigError, GeometryError

#: Half the width of the Web Mercator square, in metres (pi * WGS84 semi-major axis).
ORIGIN_M = 20037508.342789244
#: Ground metres per pixel at the equator, zoom 0, 256 px tiles.
EQUATOR_RES_M = 2 * ORIGIN_M / 256
#: Latitude limit of Web Mercator.
MAX_LAT = 85.0511287798066
MAX_ZOOM = 24
_EARTH_R = 6378137.0


class Tile(NamedTuple):
    """One XYZ tile."""

    z: int
    x: int
    y: int


def lonlat_to_mercator(lon: float, lat: float) -> tuple[float, float]:
    """WGS84 (lon, lat) in degrees to EPSG:3857 metres; latitude is clamped to Web Mercator's limit."""
    lat = max(-MAX_LAT, min(MAX_LAT, lat))
    x = _EARTH_R * math.radians(lon)
    y = _EARTH_R * math.log(math.tan(math.pi / 4 + math.radians(lat) / 2))
    return x, y


def mercator_to_lonlat(x: float, y: float) -> tuple[float, float]:
    """EPSG:3857 metres to WGS84 (lon, lat) in degrees."""
    lon = math.degrees(x / _EARTH_R)
    lat = math.degrees(2 * math.atan(math.exp(y / _EARTH_R)) - math.pi / 2)
    return lon, lat


def tile_span_m(z: int) -> float:
    """Width of one tile at zoom ``z`` in EPSG:3857 metres."""
    return 2 * ORIGIN_M / (1 << z)


def tile_bounds(tile: Tile) -> tuple[float, float, float, float]:
    """(minx, miny, maxx, maxy) of ``tile`` in EPSG:3857 metres.

    >>> tile_bounds(Tile(0, 0, 0)) == (-ORIGIN_M, -ORIGIN_M, ORIGIN_M, ORIGIN_M)
    True
    """
    span = tile_span_m(tile.z)
    minx = -ORIGIN_M + tile.x * span
    maxy = ORIGIN_M - tile.y * span
    return minx, maxy - span, minx + span, maxy


def lonlat_to_tile(lon: float, lat: float, z: int) -> Tile:
    """The tile at zoom ``z`` holding (lon, lat)."""
    x, y = lonlat_to_mercator(lon, lat)
    n = 1 << z
    span = tile_span_m(z)
    tx = min(n - 1, max(0, math.floor((x + ORIGIN_M) / span)))
    ty = min(n - 1, max(0, math.floor((ORIGIN_M - y) / span)))
    return Tile(z, tx, ty)


def quadkey(tile: Tile) -> str:
    """Bing-style quadkey of ``tile`` (empty at zoom 0).

    >>> quadkey(Tile(3, 3, 5))
    '213'
    """
    digits = []
    for i in range(tile.z, 0, -1):
        mask = 1 << (i - 1)
        digits.append(str((1 if tile.x & mask else 0) + (2 if tile.y & mask else 0)))
    return "".join(digits)


def tms_y(tile: Tile) -> int:
    """The TMS row (counted from the south edge) of an XYZ tile."""
    return (1 << tile.z) - 1 - tile.y


def ground_resolution(lat: float, z: int, tile_size: int = 256) -> float:
    """Ground metres per pixel at latitude ``lat`` and zoom ``z``: 156543.03392 cos(lat) / 2^z."""
    return EQUATOR_RES_M * (256 / tile_size) * math.cos(math.radians(lat)) / (1 << z)


def zoom_for_gsd(
    gsd_m: float, lat: float, tile_size: int = 256, *, max_zoom: int = MAX_ZOOM
) -> int:
    """The coarsest zoom whose ground resolution at ``lat`` is at least as fine as ``gsd_m``.

    Capped at ``max_zoom`` (the provider's deepest level).

    >>> zoom_for_gsd(0.5, 0.0)
    19
    >>> zoom_for_gsd(0.5, 60.0)
    18
    """
    if not gsd_m > 0:
        raise ConfigError(f"ground resolution must be positive, got {gsd_m}")
    base = EQUATOR_RES_M * (256 / tile_size) * math.cos(math.radians(min(abs(lat), MAX_LAT)))
    z = math.ceil(math.log2(base / gsd_m) - 1e-9)
    return max(0, min(max_zoom, z))


def pad_bounds_lonlat(
    bounds: tuple[float, float, float, float], margin_m: float
) -> tuple[float, float, float, float]:
    """Grow (min lon, min lat, max lon, max lat) by at least ``margin_m`` ground metres on every side.

    >>> b = pad_bounds_lonlat((10.0, 50.0, 10.01, 50.01), 0.0)
    >>> b == (10.0, 50.0, 10.01, 50.01)
    True
    """
    lon0, lat0, lon1, lat1 = check_bounds_lonlat(bounds)
    east = 180.0 if lon1 <= 180 else 540.0  # bounds across the antimeridian run past 180
    if margin_m < 0:
        raise ConfigError(f"margin_m must be >= 0, got {margin_m}")
    dlat = math.degrees(margin_m / _EARTH_R)
    widest = min(89.0, max(abs(lat0), abs(lat1)) + dlat)  # longitude degrees shrink poleward
    dlon = dlat / math.cos(math.radians(widest))
    return (
        max(-180.0, lon0 - dlon),
        max(-MAX_LAT, lat0 - dlat),
        min(east, lon1 + dlon),
        min(MAX_LAT, lat1 + dlat),
    )


def check_bounds_lonlat(
    bounds: tuple[float, float, float, float],
) -> tuple[float, float, float, float]:
    """Validate (min lon, min lat, max lon, max lat); raise :class:`GeometryError` naming the value.

    Bounds across the antimeridian are unwrapped: max lon runs past 180 (179.9 .. 180.1 for a
    fence from 179.9 E to 179.9 W), less than 360 degrees east of min lon.

    >>> check_bounds_lonlat((179.9, -16.8, 180.1, -16.7))
    (179.9, -16.8, 180.1, -16.7)
    """
    if len(bounds) != 4 or not all(math.isfinite(v) for v in bounds):
        raise GeometryError(
            f"bounds must be 4 finite numbers (min lon, min lat, max lon, max lat): {bounds}"
        )
    lon0, lat0, lon1, lat1 = (float(v) for v in bounds)
    if not (-180 <= lon0 <= 180 and lon0 < lon1 <= lon0 + 360 and -90 <= lat0 < lat1 <= 90):
        raise GeometryError(
            f"bounds out of order or range (min lon, min lat, max lon, max lat): {bounds}"
        )
    if lat0 >= MAX_LAT or lat1 <= -MAX_LAT:
        raise GeometryError(
            f"bounds lie outside Web Mercator's latitude range (±{MAX_LAT:.4f}): {bounds}"
        )
    return lon0, lat0, lon1, lat1


@dataclass(frozen=True)
class PixelGrid:
    """A window of the global Web Mercator pixel grid at one zoom: what a mosaic covers.

    ``col0``/``row0`` are global pixel offsets (from the north-west corner of the world) of the
    window's top-left pixel; the window is ``width`` x ``height`` pixels.
    """

    z: int
    tile_size: int
    col0: int
    row0: int
    width: int
    height: int

    @classmethod
    def for_bounds(
        cls, bounds_lonlat: tuple[float, float, float, float], z: int, tile_size: int = 256
    ) -> PixelGrid:
        """The smallest pixel window at zoom ``z`` covering ``bounds_lonlat``."""
        lon0, lat0, lon1, lat1 = check_bounds_lonlat(bounds_lonlat)
        if not 0 <= z <= MAX_ZOOM:
            raise ConfigError(f"zoom must be in [0, {MAX_ZOOM}], got {z}")
        res = tile_span_m(z) / tile_size
        x0, y0 = lonlat_to_mercator(lon0, lat0)
        x1, y1 = lonlat_to_mercator(lon1, lat1)
        world = tile_size << z
        c0 = max(0, math.floor((x0 + ORIGIN_M) / res))
        c1 = min(2 * world, math.ceil((x1 + ORIGIN_M) / res))  # past 1 world: across 180
        r0 = max(0, math.floor((ORIGIN_M - y1) / res))
        r1 = min(world, math.ceil((ORIGIN_M - y0) / res))
        return cls(z, tile_size, c0, r0, max(1, c1 - c0), max(1, r1 - r0))

    @property
    def resolution(self) -> float:
        """Pixel size in EPSG:3857 metres."""
        return tile_span_m(self.z) / self.tile_size

    @property
    def transform(self) -> Affine:
        """Affine from window (col, row) to EPSG:3857, exact."""
        res = self.resolution
        return Affine(res, 0.0, -ORIGIN_M + self.col0 * res, 0.0, -res, ORIGIN_M - self.row0 * res)

    @property
    def tile_cols(self) -> range:
        """Tile columns the window touches."""
        return range(
            self.col0 // self.tile_size, (self.col0 + self.width - 1) // self.tile_size + 1
        )

    @property
    def tile_rows(self) -> range:
        """Tile rows the window touches."""
        return range(
            self.row0 // self.tile_size, (self.row0 + self.height - 1) // self.tile_size + 1
        )

    def tile(self, col: int, row: int) -> Tile:
        """The tile at grid tile column ``col`` (wrapped past the antimeridian) and ``row``.

        >>> PixelGrid(1, 256, 256, 0, 512, 256).tile(2, 0)
        Tile(z=1, x=0, y=0)
        """
        return Tile(self.z, col % (1 << self.z), row)

    def tiles(self) -> list[Tile]:
        """Every tile the window touches, row by row from the north."""
        return [self.tile(x, y) for y in self.tile_rows for x in self.tile_cols]

    @property
    def n_tiles(self) -> int:
        """How many tiles the window touches."""
        return len(self.tile_cols) * len(self.tile_rows)


#: Web Mercator centred on the antimeridian (x = 0 at 180 degrees): a mosaic that runs past the
#: east edge of EPSG:3857 is continuous in it.
MERCATOR_180 = (
    "+proj=merc +a=6378137 +b=6378137 +lat_ts=0 +lon_0=180 +x_0=0 +y_0=0 +k=1 +units=m "
    "+nadgrids=@null +no_defs"
)


def across_antimeridian(transform: Affine, width: int) -> Affine | None:
    """For an EPSG:3857 grid that runs past 180 E, the same grid in :data:`MERCATOR_180`; else None.

    Warping from EPSG:3857 maps every point west of 180 W back to the world's west edge, so the
    part of such a mosaic east of the antimeridian would be lost.

    >>> across_antimeridian(Affine(1, 0, ORIGIN_M - 10, 0, -1, 0), 30).c
    -10.0
    >>> across_antimeridian(Affine(1, 0, 0, 0, -1, 0), 30) is None
    True
    """
    if transform.c + transform.a * width <= ORIGIN_M:
        return None
    return Affine.translation(-ORIGIN_M, 0) @ transform
