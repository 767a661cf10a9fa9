"""Target evidence: the target itself found as compact objects of its size, in ground metres.

For imagery taken just before the flight the target may be in the picture. :func:`object_evidence`
marks blobs that stand out from their surroundings at the target's scale: the colour of a box as
wide as the target differs from that of a box four target lengths wide, and the connected part
of such pixels covers about one target's area (a quarter to three times the box ``length x
width``) and is no longer than twice the target. Long edges (kerbs, roof lines) fail the size
test; what is left is grown by half a target length and blurred, so the map is soft.

:func:`fuse_evidence` mixes it with the context heatmap: ``(1 - w) * context + w * evidence *
(floor + (1 - floor) * context / peak)``, both normalised, so evidence weighs most where the context
also holds the target ("on the right context").

Examples
--------
>>> img = np.full((80, 80, 3), 120, np.uint8)
>>> img[38:42, 30:39] = (200, 30, 30)  # a red car, 4.5 x 2 m at 0.5 m/px
>>> ev, n = object_evidence(img, 0.5, (4.5, 1.9))
>>> n, bool(ev[40, 34] > 0.5), float(ev[5, 5])
(1, True, 0.0)
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi

from lmpath.errors import SegmentationError

#: Minimum colour distance (RGB / 255, Euclidean) from the surroundings to count as an object.
MIN_CONTRAST = 0.08


def _box(x: np.ndarray, metres: float, gsd_m: float) -> np.ndarray:
    size = max(1, round(metres / gsd_m))
    return np.asarray(ndi.uniform_filter(x, size=(size, size, 1)[: x.ndim], mode="reflect"))


def object_evidence(
    image: np.ndarray, gsd_m: float, size_m: tuple[float, float]
) -> tuple[np.ndarray, int]:
    """(float32 (H, W) evidence in [0, 1], number of objects) for targets ``size_m`` = (length, width)."""
    if image.ndim != 3 or image.shape[2] != 3:
        raise SegmentationError(f"target evidence needs an (H, W, 3) image, got {image.shape}")
    length, width = max(size_m), min(size_m)
    if not (gsd_m > 0 and width > 0):
        raise SegmentationError(f"bad GSD {gsd_m} or target size {size_m}")
    rgb = image.astype(np.float32) / np.float32(255.0)
    inner = _box(rgb, max(width, gsd_m), gsd_m)
    outer = _box(rgb, 4.0 * length, gsd_m)
    contrast = np.sqrt(((inner - outer) ** 2).sum(axis=2))
    hot = contrast > max(MIN_CONTRAST, float(np.quantile(contrast, 0.9)))
    labels, n = ndi.label(hot)
    if n == 0:
        return np.zeros(hot.shape, np.float32), 0
    idx = np.arange(1, n + 1)
    area_m2 = np.asarray(ndi.sum(hot, labels, idx), dtype=np.float64) * gsd_m**2
    objs = ndi.find_objects(labels)
    extent_m = np.array(
        [np.hypot(s[0].stop - s[0].start, s[1].stop - s[1].start) * gsd_m for s in objs]
    )
    box = length * width
    keep = (area_m2 >= 0.25 * box) & (area_m2 <= 3.0 * box) & (extent_m <= 2.0 * length)
    found = np.concatenate([[False], keep])[labels]
    grown = ndi.distance_transform_edt(~found) * gsd_m <= 0.5 * length if found.any() else found
    soft = ndi.gaussian_filter(grown.astype(np.float32), sigma=max(1.0, 0.5 * width / gsd_m))
    peak = float(soft.max())
    ev = soft / peak if peak > 0 else soft
    return np.clip(ev, 0.0, 1.0).astype(np.float32), int(keep.sum())


def fuse_evidence(
    context: np.ndarray, evidence: np.ndarray, mask: np.ndarray, weight: float, floor: float = 0.25
) -> np.ndarray:
    """Mix a context heatmap (sums to 1 over ``mask``) with target evidence; the result sums to 1.

    >>> ctx = np.full((2, 2), 0.25, np.float32); ev = np.array([[1, 0], [0, 0]], np.float32)
    >>> fuse_evidence(ctx, ev, np.ones((2, 2), bool), 0.5).round(3).tolist()
    [[0.625, 0.125], [0.125, 0.125]]
    """
    if not 0 <= weight <= 1:
        raise SegmentationError(f"target evidence weight must be in [0, 1], got {weight}")
    ctx = np.where(mask, context, 0.0).astype(np.float64)
    peak = float(np.quantile(ctx[mask], 0.99)) if mask.any() else 0.0
    on_context = floor + (1 - floor) * np.clip(ctx / peak, 0.0, 1.0) if peak > 0 else 1.0
    ev = np.where(mask, evidence * on_context, 0.0)
    total_ev, total_ctx = float(ev.sum()), float(ctx.sum())
    if total_ev <= 0 or weight == 0:
        return (ctx / total_ctx).astype(np.float32) if total_ctx > 0 else context
    base = ctx / total_ctx if total_ctx > 0 else mask / mask.sum()
    out = (1 - weight) * base + weight * ev / total_ev
    return out.astype(np.float32)
