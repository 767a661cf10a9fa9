"""Pixel features of an overhead RGB window for the offline segmenter (numpy + scipy.ndimage).

Every feature is a float32 (h, w) array. Scales are in ground metres and converted to pixels with the
window's ground sample distance, so the same settings work at 5 cm and at 0.5 m per pixel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage as ndi

_EPS = np.float32(1e-6)


@dataclass(frozen=True)
class Features:
    """Per-pixel features of one window (all float32, shape (h, w)).

    Attributes
    ----------
    value, saturation
        HSV value (max of R, G, B) and saturation, in [0, 1].
    luma
        Rec. 601 luma in [0, 1].
    exg
        Excess green on chromatic coordinates, ``2g - r - b``: > ~0.05 on vegetation.
    vari
        Visible atmospherically resistant index ``(G - R) / (G + R - B)``, clipped to [-1, 1].
    warm, blue
        Chromatic ``r - b`` (tan soil, tile roofs) and ``b - r`` (water, some roofs).
    hue
        HSV hue in degrees [0, 360): terracotta roofs sit near 15-25, tan soil near 30-40.
    texture
        Local standard deviation of luma over ~1.5 m.
    edges
        Local density of strong luma edges over ~6 m (stall lines, cars, lane markings).
    grey
        True when the window has no colour (a panchromatic image spread to three bands).
    """

    value: np.ndarray
    saturation: np.ndarray
    luma: np.ndarray
    exg: np.ndarray
    vari: np.ndarray
    warm: np.ndarray
    blue: np.ndarray
    hue: np.ndarray
    texture: np.ndarray
    edges: np.ndarray
    grey: bool


def px(metres: float, gsd_m: float) -> int:
    """A ground length as a whole number of pixels (at least 1).

    >>> px(3.0, 0.5)
    6
    """
    return max(1, round(metres / gsd_m))


def local_std(x: np.ndarray, size: int) -> np.ndarray:
    """Standard deviation of ``x`` over a ``size`` x ``size`` box (float32)."""
    m = ndi.uniform_filter(x, size=size, mode="reflect")
    m2 = ndi.uniform_filter(x * x, size=size, mode="reflect")
    return np.sqrt(np.maximum(m2 - m * m, 0.0)).astype(np.float32, copy=False)


def compute_features(window: np.ndarray, gsd_m: float) -> Features:
    """The features of an (h, w, 3) uint8 window whose pixels are ``gsd_m`` ground metres."""
    return window_features(colour_features(window), gsd_m)


@dataclass(frozen=True)
class ColourFeatures:
    """The pixel-wise part of :class:`Features` (each pixel's own colour only), float32 (h, w).

    Being pixel-wise, it can be computed once over a large block of the image and sliced per window
    (:meth:`crop`) with the same values as computing it per window.
    """

    value: np.ndarray
    saturation: np.ndarray
    luma: np.ndarray
    exg: np.ndarray
    vari: np.ndarray
    warm: np.ndarray
    blue: np.ndarray
    hue: np.ndarray
    chroma_dev: np.ndarray  # max over bands of |band - luma|: the window is grey when all are tiny

    def crop(self, rows: slice, cols: slice) -> ColourFeatures:
        """The features of the pixels ``[rows, cols]`` (views, no copy)."""
        return ColourFeatures(**{k: v[rows, cols] for k, v in vars(self).items()})


def colour_features(image: np.ndarray) -> ColourFeatures:
    """The pixel-wise colour features of an (h, w, 3) uint8 array (any size)."""
    scale = np.float32(1.0 / 255.0)
    r = image[..., 0].astype(np.float32) * scale
    g = image[..., 1].astype(np.float32) * scale
    b = image[..., 2].astype(np.float32) * scale
    vmax = np.maximum(np.maximum(r, g), b)
    vmin = np.minimum(np.minimum(r, g), b)
    total = r + g + b + _EPS
    cr, cg, cb = r / total, g / total, b / total
    luma = (0.299 * r + 0.587 * g + 0.114 * b).astype(np.float32, copy=False)
    den = g + r - b
    vari = np.where(np.abs(den) > 0.02, (g - r) / np.where(np.abs(den) > 0.02, den, 1.0), 0.0)
    dev = np.maximum(np.maximum(np.abs(r - luma), np.abs(g - luma)), np.abs(b - luma))
    return ColourFeatures(
        value=vmax,
        saturation=((vmax - vmin) / (vmax + _EPS)).astype(np.float32, copy=False),
        luma=luma,
        exg=(2 * cg - cr - cb).astype(np.float32, copy=False),
        vari=np.clip(vari, -1.0, 1.0).astype(np.float32, copy=False),
        warm=(cr - cb).astype(np.float32, copy=False),
        blue=(cb - cr).astype(np.float32, copy=False),
        hue=_hue(r, g, b, vmax, vmin),
        chroma_dev=dev,
    )


def window_features(c: ColourFeatures, gsd_m: float) -> Features:
    """:class:`Features` of one window from its colour features: the window's own filters.

    The filters reflect at the window's edge, so they are computed per window, as before.
    """
    luma = c.luma
    grey = bool(c.chroma_dev.max() < 2.5 / 255.0)
    grad = np.hypot(ndi.sobel(luma, axis=0), ndi.sobel(luma, axis=1)).astype(np.float32, copy=False)
    strong = (grad > 0.5).astype(np.float32)  # Sobel gain 4: a step of ~0.12 in luma
    return Features(
        value=c.value,
        saturation=c.saturation,
        luma=luma,
        exg=c.exg,
        vari=c.vari,
        warm=c.warm,
        blue=c.blue,
        hue=c.hue,
        texture=local_std(luma, px(1.5, gsd_m) | 1),
        edges=ndi.uniform_filter(strong, size=px(6.0, gsd_m), mode="reflect"),
        grey=grey,
    )


def hue_degrees(rgb: np.ndarray, vmax: np.ndarray, vmin: np.ndarray) -> np.ndarray:
    """HSV hue in degrees of a float (h, w, 3) RGB array (0 where the pixel is grey).

    >>> c = np.array([[[1.0, 0.5, 0.0]]], np.float32)
    >>> float(hue_degrees(c, c.max(axis=2), c.min(axis=2))[0, 0])
    30.0
    """
    return _hue(rgb[..., 0], rgb[..., 1], rgb[..., 2], vmax, vmin)


def _hue(
    r: np.ndarray, g: np.ndarray, b: np.ndarray, vmax: np.ndarray, vmin: np.ndarray
) -> np.ndarray:
    d = np.where(vmax - vmin > 1e-6, vmax - vmin, 1.0)
    h = np.where(
        vmax == r, ((g - b) / d) % 6.0, np.where(vmax == g, (b - r) / d + 2.0, (r - g) / d + 4.0)
    )
    return np.where(vmax - vmin > 1e-6, h * 60.0, 0.0).astype(np.float32, copy=False)


def sigmoid(x: np.ndarray, centre: float, width: float) -> np.ndarray:
    """Soft step from 0 to 1 around ``centre`` (``width`` > 0 rising, < 0 falling), float32.

    >>> sigmoid(np.array([0.0, 1.0, 2.0], np.float32), 1.0, 0.1).round(3).tolist()
    [0.0, 0.5, 1.0]
    """
    z = np.subtract(x, np.float32(centre))  # the same operations as 1 / (1 + exp(-z)), in place
    np.divide(z, np.float32(width), out=z)
    np.clip(z, -30.0, 30.0, out=z)
    np.negative(z, out=z)
    np.exp(z, out=z)
    z += 1.0
    np.divide(1.0, z, out=z)
    return z.astype(np.float32, copy=False)
