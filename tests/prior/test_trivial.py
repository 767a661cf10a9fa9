from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import SegmentationError
from lmpath.prior.trivial import (
    PIXEL_FEATURES,
    grey_mask,
    not_vegetation,
    pixel_feature,
    threshold_prior,
)

ASPHALT = (120, 120, 124)
GRASS = (60, 150, 50)
SHADOW = (20, 20, 22)
WATER = (40, 70, 140)


def _strip(*colours: tuple[int, int, int]) -> np.ndarray:
    return np.array([colours], np.uint8)


def test_grey_mask_keeps_lit_unsaturated_pixels_only() -> None:
    img = _strip(ASPHALT, GRASS, SHADOW, WATER, (250, 250, 250))
    assert grey_mask(img).tolist() == [[1.0, 0.0, 0.0, 0.0, 0.0]]


def test_not_vegetation_drops_green_only() -> None:
    img = _strip(ASPHALT, GRASS, SHADOW, WATER)
    assert not_vegetation(img).tolist() == [[1.0, 0.0, 1.0, 1.0]]


def test_threshold_prior_direction() -> None:
    img = _strip(ASPHALT, WATER)
    assert threshold_prior(img, "blue", 0.1, above=True).tolist() == [[0.0, 1.0]]
    assert threshold_prior(img, "blue", 0.1, above=False).tolist() == [[1.0, 0.0]]


@pytest.mark.parametrize("name", PIXEL_FEATURES)
def test_every_feature_is_finite_float32(name: str) -> None:
    img = np.random.default_rng(0).integers(0, 256, (7, 9, 3), dtype=np.uint8)
    img[0, 0] = 0  # black pixel: no division by zero
    f = pixel_feature(img, name)
    assert f.shape == (7, 9) and f.dtype == np.float32 and np.isfinite(f).all()


def test_bad_input_is_a_segmentation_error() -> None:
    with pytest.raises(SegmentationError, match="unknown pixel feature"):
        pixel_feature(_strip(ASPHALT), "ndvi")
    with pytest.raises(SegmentationError, match="RGB"):
        pixel_feature(np.zeros((3, 3), np.uint8), "luma")
