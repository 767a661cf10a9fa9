from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from affine import Affine

from lmpath.errors import ImageryError
from lmpath.raster_io import read_geotiff, write_geotiff
from lmpath.types import GeoRaster


def test_roundtrip_rgb_and_mask(tmp_path: Path) -> None:
    rgb = np.random.default_rng(0).integers(0, 255, (300, 280, 3), dtype=np.uint8)
    valid = np.ones((300, 280), bool)
    valid[:10] = False
    r = GeoRaster(rgb, Affine(0.5, 0, 500000, 0, -0.5, 4000000), "EPSG:32632", valid)
    out = write_geotiff(tmp_path / "a.tif", r)
    back = read_geotiff(out)
    assert back.crs == "EPSG:32632" and back.transform == r.transform
    np.testing.assert_array_equal(back.data, rgb)
    assert back.valid is not None and not back.valid[:10].any() and back.valid[10:].all()


def test_float_single_band(tmp_path: Path) -> None:
    h = np.full((20, 30), 1 / 600, np.float32)
    r = GeoRaster(h, Affine(2, 0, 400000, 0, -2, 5000000), "EPSG:32633")
    back = read_geotiff(write_geotiff(tmp_path / "h.tif", r))
    assert back.data.shape == (20, 30) and back.data.dtype == np.float32
    assert back.valid is None


def test_missing_and_garbage(tmp_path: Path) -> None:
    with pytest.raises(ImageryError, match="no such raster"):
        read_geotiff(tmp_path / "nope.tif")
    bad = tmp_path / "bad.tif"
    bad.write_text("not a tiff")
    with pytest.raises(ImageryError, match="not a readable raster"):
        read_geotiff(bad)


def test_a_plain_jpeg_is_our_error_without_a_library_warning(tmp_path: Path) -> None:
    from PIL import Image

    jpg = tmp_path / "photo.jpg"
    Image.fromarray(np.zeros((20, 20, 3), np.uint8)).save(jpg)
    # warnings are errors in the tests: rasterio's NotGeoreferencedWarning would fail this
    with pytest.raises(ImageryError, match=r"photo\.jpg: raster has no CRS"):
        read_geotiff(jpg)
