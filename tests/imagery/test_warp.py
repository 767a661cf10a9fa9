from __future__ import annotations

import math

import numpy as np
import pytest
from affine import Affine

from lmpath.errors import ConfigError
from lmpath.geo.frame import LocalFrame
from lmpath.imagery import reproject_raster
from lmpath.imagery.mercator import PixelGrid, ground_resolution, lonlat_to_mercator
from lmpath.types import GeoRaster


def _mercator_rgb(lon: float, lat: float, z: int, size: int = 200) -> GeoRaster:
    """A 3857 RGB image around (lon, lat) at zoom z with one white pixel on (lon, lat)."""
    d = 0.001
    grid = PixelGrid.for_bounds((lon - d, lat - d, lon + d, lat + d), z)
    data = np.full((grid.height, grid.width, 3), 40, np.uint8)
    x, y = lonlat_to_mercator(lon, lat)
    col, row = ~grid.transform @ (x, y)
    data[int(row), int(col)] = 255
    return GeoRaster(data, grid.transform, "EPSG:3857")


@pytest.mark.parametrize("lat", [0.5, 45.0, 60.0])
def test_mercator_to_utm_has_ground_metres_per_pixel(lat: float) -> None:
    src = _mercator_rgb(10.3, lat, 18)
    frame = LocalFrame.for_lonlat(10.3, lat)
    out = reproject_raster(src, frame.crs)
    expected = ground_resolution(lat, 18)
    sx, sy = out.pixel_size
    assert sx == pytest.approx(expected, rel=0.02) and sy == pytest.approx(expected, rel=0.02)
    # ... and the 3857 pixel is 1/cos(lat) bigger than that.
    assert src.pixel_size[0] == pytest.approx(expected / math.cos(math.radians(lat)), rel=1e-9)


def test_known_point_lands_on_its_pixel() -> None:
    lon, lat = 10.3, 52.1
    src = _mercator_rgb(lon, lat, 19)
    frame = LocalFrame.for_lonlat(lon, lat)
    out = reproject_raster(src, frame.crs, resolution_m=0.25)
    bright = np.unravel_index(np.argmax(out.data[:, :, 0]), out.data.shape[:2])
    rows, cols = out.xy_to_rowcol(frame.to_local([[lon, lat]]))
    assert abs(int(bright[0]) - int(rows[0])) <= 1 and abs(int(bright[1]) - int(cols[0])) <= 1


def test_class_raster_uses_nearest_and_keeps_dtype() -> None:
    classes = np.random.default_rng(1).choice(np.array([1, 4, 6], np.uint8), (60, 60))
    src = GeoRaster(classes, Affine(1, 0, 500000, 0, -1, 5_000_060), "EPSG:32633")
    out = reproject_raster(src, "EPSG:32632")
    assert out.data.dtype == np.uint8
    values = set(np.unique(out.data[out.valid] if out.valid is not None else out.data).tolist())
    assert values <= {1, 4, 6}


def test_bilinear_forced_on_classes_blends() -> None:
    classes = np.zeros((40, 40), np.uint8)
    classes[:, 20:] = 100
    src = GeoRaster(classes, Affine(1, 0, 500000, 0, -1, 5_000_040), "EPSG:32633")
    out = reproject_raster(src, "EPSG:32633", resolution_m=0.7, resampling="bilinear")
    assert ((out.data > 0) & (out.data < 100)).any()


def test_valid_mask_travels_and_outside_is_invalid() -> None:
    data = np.full((50, 50, 3), 200, np.uint8)
    valid = np.ones((50, 50), bool)
    valid[:, :10] = False
    src = GeoRaster(data, Affine(2, 0, 500000, 0, -2, 5_000_100), "EPSG:32633", valid)
    out = reproject_raster(
        src, "EPSG:32633", resolution_m=2.0, bounds=(499_900, 5_000_000, 500_100, 5_000_100)
    )
    assert out.valid is not None and out.data.shape == (50, 100, 3)
    assert not out.valid[:, :50].any()  # left of the source
    assert not out.valid[:, 50:60].any()  # invalid in the source
    assert out.valid[:, 61:].all()
    assert (out.data[out.valid] == 200).all()


def test_bool_and_float_rasters() -> None:
    t = Affine(1, 0, 500000, 0, -1, 5_000_010)
    b = reproject_raster(GeoRaster(np.eye(10, dtype=bool), t, "EPSG:32633"), "EPSG:32633")
    assert b.data.dtype == np.bool_ and b.data.sum() == 10
    f = reproject_raster(
        GeoRaster(np.full((10, 10), 0.5, np.float32), t, "EPSG:32633"), "EPSG:3857"
    )
    assert f.data.dtype == np.float32
    assert np.allclose(f.data[f.valid] if f.valid is not None else f.data, 0.5)


def test_bad_arguments_name_the_value() -> None:
    src = GeoRaster(np.zeros((4, 4), np.uint8), Affine(1, 0, 0, 0, -1, 4), "EPSG:32633")
    with pytest.raises(ConfigError, match="'blurry'"):
        reproject_raster(src, "EPSG:32633", resampling="blurry")
    with pytest.raises(ConfigError, match="EPSG:99999"):
        reproject_raster(src, "EPSG:99999")
    with pytest.raises(ConfigError, match="resolution_m"):
        reproject_raster(src, "EPSG:32633", resolution_m=-1.0)
    with pytest.raises(ConfigError, match="bounds"):
        reproject_raster(src, "EPSG:32633", bounds=(1, 1, 0, 0))


def test_default_resolution_matches_gdal() -> None:
    import warnings

    from rasterio.crs import CRS
    from rasterio.warp import calculate_default_transform

    from lmpath.imagery.warp import default_resolution, raster_bounds

    src = _mercator_rgb(-84.48, 33.64, 18)
    with warnings.catch_warnings():  # rasterio 1.4 multiplies affines with `*` (affine 3 warns)
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        tr, _, _ = calculate_default_transform(
            src.crs, "EPSG:32616", src.width, src.height, *raster_bounds(src)
        )
    ours = default_resolution(src, CRS.from_epsg(32616))
    assert ours == pytest.approx(abs(tr.a), rel=1e-3)
