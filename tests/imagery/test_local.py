from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import rasterio
from affine import Affine

from lmpath.errors import ImageryError
from lmpath.geo.frame import LocalFrame
from lmpath.imagery import load_imagery, reproject_raster
from lmpath.imagery.local import read_geotiff_window, to_rgb8
from lmpath.imagery.warp import raster_bounds
from lmpath.params import ImageryParams
from lmpath.raster_io import write_geotiff
from lmpath.types import GeoRaster

FRAME = LocalFrame("EPSG:32633")
ORIGIN = (500_000.0, 5_800_000.0)  # UTM 33N, about 15 E 52.3 N


def _utm_rgb(tmp_path: Path, size: int = 200, res: float = 0.5, name: str = "utm.tif") -> Path:
    rng = np.random.default_rng(3)
    data = rng.integers(0, 255, (size, size, 3), dtype=np.uint8)
    t = Affine(res, 0, ORIGIN[0], 0, -res, ORIGIN[1])
    return write_geotiff(tmp_path / name, GeoRaster(data, t, "EPSG:32633"))


def _lonlat_box(x0: float, y0: float, x1: float, y1: float) -> tuple[float, float, float, float]:
    ll = FRAME.to_wgs84([[x0, y0], [x1, y1], [x0, y1], [x1, y0]])
    return ll[:, 0].min(), ll[:, 1].min(), ll[:, 0].max(), ll[:, 1].max()


def test_window_inside_matches_source_pixels(tmp_path: Path) -> None:
    path = _utm_rgb(tmp_path)
    x0, y1 = ORIGIN
    box = _lonlat_box(x0 + 20, y1 - 60, x0 + 50, y1 - 30)
    img = load_imagery(str(path), box, ImageryParams(margin_m=5.0))
    assert img.raster.crs == "EPSG:32633" and img.zoom is None and img.missing_fraction == 0.0
    with rasterio.open(path) as ds:
        full = np.moveaxis(ds.read(), 0, -1)
    col0 = round((img.raster.transform.c - x0) / 0.5)
    row0 = round((y1 - img.raster.transform.f) / 0.5)
    h, w = img.raster.data.shape[:2]
    np.testing.assert_array_equal(img.raster.data, full[row0 : row0 + h, col0 : col0 + w])
    # The margin is honoured: the box plus at least 5 m on every side.
    minx, miny, maxx, maxy = raster_bounds(img.raster)
    assert minx <= x0 + 15 and maxx >= x0 + 55 and miny <= y1 - 65 and maxy >= y1 - 25


def test_window_partly_outside_is_padded_invalid(tmp_path: Path) -> None:
    path = _utm_rgb(tmp_path)
    x0, y1 = ORIGIN
    img = load_imagery(
        str(path), _lonlat_box(x0 - 40, y1 - 40, x0 + 40, y1 - 10), ImageryParams(margin_m=0)
    )
    assert 0.3 < img.missing_fraction < 0.7
    valid = img.raster.valid
    assert valid is not None and not valid[:, 0].any() and valid[-1, -1]
    assert (img.raster.data[~valid] == 0).all()


def test_no_overlap_and_bad_files(tmp_path: Path) -> None:
    path = _utm_rgb(tmp_path)
    with pytest.raises(ImageryError, match="does not cover the fence") as info:
        load_imagery(str(path), (20.0, 10.0, 20.01, 10.01), ImageryParams(margin_m=0))
    # the raster's own bounds (near 15 E 52.3 N) and the fence's are told apart
    assert "the raster spans lon 15.0" in str(info.value)
    assert "the fence (with its margin) lon 20.00000..20.01000, lat 10.00000" in str(info.value)
    with pytest.raises(ImageryError, match="no such raster"):
        read_geotiff_window(tmp_path / "none.tif", (15.0, 52.0, 15.01, 52.01))
    bad = tmp_path / "bad.tif"
    bad.write_text("not a tiff")
    with pytest.raises(ImageryError, match=r"bad\.tif: not a readable raster"):
        load_imagery(str(bad), (15.0, 52.0, 15.01, 52.01), ImageryParams())
    plain = tmp_path / "plain.tif"
    with (
        pytest.warns(rasterio.errors.NotGeoreferencedWarning),
        rasterio.open(plain, "w", driver="GTiff", width=4, height=4, count=1, dtype="uint8") as ds,
    ):
        ds.write(np.zeros((1, 4, 4), np.uint8))
    with pytest.raises(ImageryError, match="no CRS"):
        load_imagery(str(plain), (15.0, 52.0, 15.01, 52.01), ImageryParams())


def test_uint16_grey_is_stretched_to_rgb8() -> None:
    ramp = np.tile(np.arange(100, 2100, 20, dtype=np.uint16), (10, 1))[None]
    rgb, alpha = to_rgb8(ramp)
    assert rgb.dtype == np.uint8 and rgb.shape == (10, 100, 3) and alpha.all()
    assert (rgb[..., 0] == rgb[..., 2]).all()
    assert rgb.min() == 0 and rgb.max() == 255 and (np.diff(rgb[0, :, 0].astype(int)) >= 0).all()


def test_rgba_alpha_becomes_invalid(tmp_path: Path) -> None:
    data = np.full((4, 30, 30), 90, np.uint8)
    data[3, :, :15] = 0
    p = tmp_path / "rgba.tif"
    t = Affine(1, 0, ORIGIN[0], 0, -1, ORIGIN[1])
    with rasterio.open(
        p,
        "w",
        driver="GTiff",
        width=30,
        height=30,
        count=4,
        dtype="uint8",
        crs="EPSG:32633",
        transform=t,
        photometric="RGB",
        alpha="YES",
    ) as ds:
        ds.write(data)
    img = read_geotiff_window(
        p, _lonlat_box(ORIGIN[0] + 2, ORIGIN[1] - 28, ORIGIN[0] + 28, ORIGIN[1] - 2)
    )
    assert img.raster.valid is not None
    assert not img.raster.valid[:, :10].any() and img.raster.valid[:, -5:].all()


def test_rotated_file_is_read_north_up(tmp_path: Path) -> None:
    p = tmp_path / "rot.tif"
    t = Affine.translation(*ORIGIN) @ Affine.rotation(10) @ Affine.scale(1, -1)
    with rasterio.open(
        p,
        "w",
        driver="GTiff",
        width=50,
        height=50,
        count=3,
        dtype="uint8",
        crs="EPSG:32633",
        transform=t,
    ) as ds:
        ds.write(np.full((3, 50, 50), 120, np.uint8))
    img = read_geotiff_window(
        p, _lonlat_box(ORIGIN[0] + 15, ORIGIN[1] - 30, ORIGIN[0] + 25, ORIGIN[1] - 20)
    )
    assert img.raster.transform.b == 0 and img.raster.transform.d == 0
    assert img.raster.valid is None or img.raster.valid.mean() > 0.9
    assert (img.raster.data[img.raster.data > 0] >= 110).all()


def test_spacenet_wgs84_pan_reprojects_to_utm(shared_dir: Path) -> None:
    path = shared_dir / "imagery" / "spacenet_via_solaris" / "road_mask_input.tif"
    box = (-115.2330, 36.1395, -115.2310, 36.1415)
    img = load_imagery(str(path), box, ImageryParams(margin_m=10.0))
    assert img.raster.crs == "EPSG:4326" and img.raster.data.dtype == np.uint8
    frame = LocalFrame.for_lonlat(-115.232, 36.14)
    utm = reproject_raster(img.raster, frame.crs)
    assert frame.crs == "EPSG:32611"
    assert utm.pixel_size[0] == pytest.approx(0.27, abs=0.04)
    # 200 m of fence plus 2 x 10 m margin across, at ~0.27 m per pixel.
    assert 180 / 0.27 < utm.width < 260 / 0.27
