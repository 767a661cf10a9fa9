from __future__ import annotations

import numpy as np
import pytest
from affine import Affine

from lmpath.errors import ImageryError
from lmpath.prior import as_rgb8
from lmpath.types import GeoRaster


def _raster(data: np.ndarray) -> GeoRaster:
    return GeoRaster(data, Affine(0.5, 0, 0, 0, -0.5, 0), "EPSG:32616")


def test_pan_uint16_is_stretched_and_spread_to_three_equal_bands() -> None:
    rng = np.random.default_rng(1)
    pan = rng.integers(1, 2048, size=(20, 30), dtype=np.uint16)
    rgb = as_rgb8(_raster(pan)).data
    assert rgb.shape == (20, 30, 3) and rgb.dtype == np.uint8
    assert (rgb[..., 0] == rgb[..., 2]).all()
    assert rgb.min() == 0 and rgb.max() == 255
    order = np.argsort(pan.ravel(), kind="stable")
    assert (np.diff(rgb[..., 0].ravel()[order].astype(int)) >= 0).all()  # monotone stretch


def test_rgb8_kept_and_alpha_dropped() -> None:
    rgba = np.zeros((4, 4, 4), np.uint8)
    rgba[..., 1] = 7
    out = as_rgb8(_raster(rgba)).data
    assert out.shape == (4, 4, 3) and int(out[0, 0, 1]) == 7


def test_bad_band_counts() -> None:
    with pytest.raises(ImageryError, match="5 bands"):
        as_rgb8(_raster(np.zeros((4, 4, 5), np.uint8)))
