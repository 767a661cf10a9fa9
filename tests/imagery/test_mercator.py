from __future__ import annotations

import math

import mercantile
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyproj import Geod

from lmpath.errors import ConfigError, GeometryError
from lmpath.imagery.mercator import (
    PixelGrid,
    Tile,
    ground_resolution,
    lonlat_to_mercator,
    lonlat_to_tile,
    mercator_to_lonlat,
    pad_bounds_lonlat,
    quadkey,
    tile_bounds,
    tms_y,
    zoom_for_gsd,
)

lons = st.floats(-179.999, 179.999)
lats = st.floats(-85.0, 85.0)
zooms = st.integers(0, 24)


@settings(max_examples=150, deadline=None)
@given(lon=lons, lat=lats, z=zooms)
def test_tile_agrees_with_mercantile(lon: float, lat: float, z: int) -> None:
    ours = lonlat_to_tile(lon, lat, z)
    theirs = mercantile.tile(lon, lat, z)
    # Points within a hair of a tile edge may fall either side in floating point.
    if ours != (theirs.z, theirs.x, theirs.y):
        b = mercantile.xy_bounds(theirs)
        x, y = lonlat_to_mercator(lon, lat)
        edge = min(abs(x - b.left), abs(x - b.right), abs(y - b.top), abs(y - b.bottom))
        assert edge < 1e-6 * max(1.0, abs(x), abs(y))


@settings(max_examples=100, deadline=None)
@given(z=zooms, data=st.data())
def test_bounds_and_quadkey_agree_with_mercantile(z: int, data: st.DataObject) -> None:
    x = data.draw(st.integers(0, (1 << z) - 1))
    y = data.draw(st.integers(0, (1 << z) - 1))
    b = mercantile.xy_bounds(x, y, z)
    assert tile_bounds(Tile(z, x, y)) == pytest.approx((b.left, b.bottom, b.right, b.top), abs=1e-6)
    assert quadkey(Tile(z, x, y)) == mercantile.quadkey(x, y, z)
    assert tms_y(Tile(z, x, y)) == (1 << z) - 1 - y


@settings(max_examples=100, deadline=None)
@given(z=zooms, data=st.data())
def test_tile_bounds_roundtrip(z: int, data: st.DataObject) -> None:
    x = data.draw(st.integers(0, (1 << z) - 1))
    y = data.draw(st.integers(0, (1 << z) - 1))
    minx, miny, maxx, maxy = tile_bounds(Tile(z, x, y))
    lon, lat = mercator_to_lonlat((minx + maxx) / 2, (miny + maxy) / 2)
    assert lonlat_to_tile(lon, lat, z) == Tile(z, x, y)


@settings(max_examples=100, deadline=None)
@given(lon=lons, lat=lats)
def test_mercator_roundtrip_and_mercantile(lon: float, lat: float) -> None:
    x, y = lonlat_to_mercator(lon, lat)
    assert (x, y) == pytest.approx(mercantile.xy(lon, lat), abs=1e-6)
    back = mercator_to_lonlat(x, y)
    assert back == pytest.approx((lon, lat), abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(gsd=st.floats(0.05, 500.0), lat=st.floats(-80, 80), size=st.sampled_from([256, 512]))
def test_zoom_for_gsd_is_the_coarsest_fine_enough(gsd: float, lat: float, size: int) -> None:
    z = zoom_for_gsd(gsd, lat, size)
    if z < 24:
        assert ground_resolution(lat, z, size) <= gsd * (1 + 1e-9)
    if z > 0:
        assert ground_resolution(lat, z - 1, size) > gsd


def test_ground_resolution_latitude_factor() -> None:
    assert ground_resolution(0.0, 18) == pytest.approx(156543.03392 / 2**18)
    assert ground_resolution(60.0, 18) == pytest.approx(156543.03392 * 0.5 / 2**18)
    assert ground_resolution(60.0, 18, 512) == pytest.approx(ground_resolution(60.0, 19))
    with pytest.raises(ConfigError, match="positive"):
        zoom_for_gsd(0.0, 10.0)


@pytest.mark.parametrize("lat", [0.0, 45.0, 70.0, -60.0])
def test_padding_is_at_least_the_margin(lat: float) -> None:
    geod = Geod(ellps="WGS84")
    b = (10.0, lat, 10.002, lat + 0.002)
    p = pad_bounds_lonlat(b, 50.0)
    for lat_at in (b[1], b[3]):
        _, _, west = geod.inv(p[0], lat_at, b[0], lat_at)
        _, _, east = geod.inv(b[2], lat_at, p[2], lat_at)
        assert west >= 49.9 and east >= 49.9
    _, _, south = geod.inv(10.001, p[1], 10.001, b[1])
    _, _, north = geod.inv(10.001, b[3], 10.001, p[3])
    assert 49.5 <= south <= 52 and 49.5 <= north <= 52


def test_bad_bounds() -> None:
    with pytest.raises(GeometryError, match="out of order"):
        pad_bounds_lonlat((10.0, 50.0, 9.0, 51.0), 0)
    with pytest.raises(GeometryError, match="finite"):
        pad_bounds_lonlat((10.0, math.nan, 11.0, 51.0), 0)
    with pytest.raises(GeometryError, match="Web Mercator"):
        PixelGrid.for_bounds((10.0, 86.0, 11.0, 87.0), 3)
    with pytest.raises(ConfigError, match="margin_m"):
        pad_bounds_lonlat((10.0, 50.0, 11.0, 51.0), -1)


@settings(max_examples=100, deadline=None)
@given(
    lon=st.floats(-170, 170), lat=st.floats(-80, 80), d=st.floats(1e-4, 0.05), z=st.integers(8, 20)
)
def test_pixel_grid_covers_bounds(lon: float, lat: float, d: float, z: int) -> None:
    b = (lon, lat, lon + d, min(lat + d, 85.0))
    g = PixelGrid.for_bounds(b, z)
    minx, miny = lonlat_to_mercator(b[0], b[1])
    maxx, maxy = lonlat_to_mercator(b[2], b[3])
    t = g.transform
    assert t.c <= minx + 1e-6 and t.f >= maxy - 1e-6
    assert t.c + g.width * t.a >= maxx - 1e-6 and t.f + g.height * t.e <= miny + 1e-6
    assert g.width * t.a < maxx - minx + 2 * t.a + 1e-6  # tight: at most one pixel each side
    tiles = g.tiles()
    assert len(tiles) == g.n_tiles
    e = d * 1e-6  # corners nudged inside: a corner on a tile edge belongs to no extra pixel
    corners = {lonlat_to_tile(b[0] + e, b[3] - e, z), lonlat_to_tile(b[2] - e, b[1] + e, z)}
    assert set(tiles) >= corners
