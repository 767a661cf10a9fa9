"""Trivial priors from single pixel features: the obvious baselines a learned prior must beat.

Each returns a float32 (H, W) map in [0, 1] from an RGB uint8 image, with no window, no shape and
no learning: ``grey`` (unsaturated, neither dark nor glaring: paved surfaces), ``not_vegetation``
(excess green below 0.05) and ``threshold`` (one feature above or below one value).

Examples
--------
>>> img = np.array([[[128, 128, 130], [40, 160, 40]]], np.uint8)
>>> grey_mask(img).tolist(), not_vegetation(img).tolist()
([[1.0, 0.0]], [[1.0, 0.0]])
>>> threshold_prior(img, "exg", 0.1, above=True).tolist()
[[0.0, 1.0]]
"""

from __future__ import annotations

import numpy as np

from lmpath.errors import SegmentationError

#: The pixel features a single hand threshold may use.
PIXEL_FEATURES = ("saturation", "value", "luma", "exg", "warm", "blue")


def pixel_feature(image: np.ndarray, name: str) -> np.ndarray:
    """One per-pixel feature of an (H, W, 3) uint8 image, float32 (H, W).

    ``saturation``, ``value`` (HSV), ``luma`` (Rec. 601) in [0, 1]; ``exg`` (excess green on
    chromatic coordinates), ``warm`` (r - b) and ``blue`` (b - r) in [-1, 2].
    """
    if image.ndim != 3 or image.shape[2] != 3:
        raise SegmentationError(f"need an (H, W, 3) RGB image, got shape {image.shape}")
    rgb = image.astype(np.float32) / np.float32(255.0)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    if name in ("saturation", "value"):
        vmax = rgb.max(axis=2)
        if name == "value":
            return vmax
        return ((vmax - rgb.min(axis=2)) / (vmax + 1e-6)).astype(np.float32)
    if name == "luma":
        return (0.299 * r + 0.587 * g + 0.114 * b).astype(np.float32)
    total = r + g + b + 1e-6
    cr, cg, cb = r / total, g / total, b / total
    if name == "exg":
        return (2 * cg - cr - cb).astype(np.float32)
    if name == "warm":
        return (cr - cb).astype(np.float32)
    if name == "blue":
        return (cb - cr).astype(np.float32)
    raise SegmentationError(f"unknown pixel feature {name!r}; choose one of {PIXEL_FEATURES}")


def threshold_prior(image: np.ndarray, feature: str, value: float, *, above: bool) -> np.ndarray:
    """1 where ``feature`` is above (or below) ``value``, else 0 (float32)."""
    f = pixel_feature(image, feature)
    return (f > value if above else f < value).astype(np.float32)


def grey_mask(image: np.ndarray) -> np.ndarray:
    """Unsaturated (< 0.2), neither dark (value > 0.15) nor glaring (< 0.95): paved ground."""
    sat = pixel_feature(image, "saturation")
    val = pixel_feature(image, "value")
    return ((sat < 0.2) & (val > 0.15) & (val < 0.95)).astype(np.float32)


def not_vegetation(image: np.ndarray) -> np.ndarray:
    """Every pixel whose excess green is below 0.05 (vegetation lies above)."""
    return (pixel_feature(image, "exg") < 0.05).astype(np.float32)
