"""Target evidence: the target itself found as compact objects of its size, in ground metres.

For imagery taken just before the flight the target may be in the picture. :func:`object_evidence`
is a blob detector at the target's scale, the same in metres at any GSD:

1. the image is averaged down to a working grid with ``WORK_PX`` pixels across the target's width
   (never finer than the image), so every later size is a fixed number of working pixels;
2. each pixel's colour (luma and two opponent chroma axes) is compared with the *surface around
   it*: a median over ``BACKGROUND_LENGTHS`` target lengths, on a grid of half a target length, so
   a car differs from its road and a boat from its water, whatever their colour;
3. the contrast is averaged in a box of the target's ``length x width`` at ``ANGLES`` orientations
   (the best one kept) minus its mean in a box ``RING_LENGTHS`` target lengths wide: a compact
   blob of the target's size scores, a uniform surface or a long edge (kerb, roof line) does not;
4. ``larger`` times the same score at ``LARGER_SCALE`` times the target's size is subtracted,
   so objects much larger than the target (buildings, a car for a person) weigh less;
5. the score, over its peak, is raised to ``sharpness`` (how strongly the strongest blobs win),
   blurred by half a target width and brought back to the image grid.

The defaults (``sharpness`` 4, ``larger`` 0.5) and the fusion weight 0.95 with floor 0.25 are what
``bench/target_evidence.py`` picks on the real scenes, the same on every leave-one-scene-out fold.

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

#: Working-grid pixels across the target's width.
WORK_PX = 3.0
#: The surrounding surface: a median over a box this many target lengths wide.
BACKGROUND_LENGTHS = 5.0
#: The ring the blob is compared with: a box this many target lengths wide.
RING_LENGTHS = 2.0
#: Orientations of the target-sized box.
ANGLES = 4
#: Scale (times the target's size) of the "larger object" score ``larger`` subtracts.
LARGER_SCALE = 2.5
#: A blob counts as an object where its score reaches this share of the peak.
OBJECT_SHARE = 0.5


def _resize(x: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Bilinear resize of an (H, W) or (H, W, C) float array to ``shape`` (area-averaged down)."""
    fy, fx = shape[0] / x.shape[0], shape[1] / x.shape[1]
    if fy < 1 or fx < 1:
        k = (max(1, round(1 / fy)), max(1, round(1 / fx)))
        x = ndi.uniform_filter(x, size=k + (1,) * (x.ndim - 2), mode="reflect")
    zoom = (fy, fx) + (1.0,) * (x.ndim - 2)
    out = np.asarray(ndi.zoom(x, zoom, order=1, mode="nearest", grid_mode=True))
    return out[: shape[0], : shape[1]]


def _shape_at(shape: tuple[int, ...], gsd_m: float, cell_m: float) -> tuple[int, int]:
    f = gsd_m / cell_m
    return max(1, round(shape[0] * f)), max(1, round(shape[1] * f))


def _box_kernels(length_px: float, width_px: float, n_angles: int) -> list[np.ndarray]:
    """Normalised boxes of ``length_px x width_px`` at ``n_angles`` orientations."""
    r = int(np.ceil(0.5 * np.hypot(length_px, width_px))) + 1
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1].astype(np.float64)
    kernels = []
    for a in np.arange(n_angles) * np.pi / n_angles:
        u = xx * np.cos(a) + yy * np.sin(a)
        v = -xx * np.sin(a) + yy * np.cos(a)
        k = (np.abs(u) <= max(0.5, length_px / 2)) & (np.abs(v) <= max(0.5, width_px / 2))
        kernels.append(k / k.sum())
    return kernels


def _blob_score(d: np.ndarray, length_px: float, width_px: float) -> np.ndarray:
    """Best oriented target-box mean of ``d`` minus its mean over the surrounding ring box."""
    kernels = _box_kernels(length_px, width_px, ANGLES)
    inner = np.max([ndi.correlate(d, k, mode="reflect") for k in kernels], axis=0)
    ring = ndi.uniform_filter(d, size=max(3, round(RING_LENGTHS * length_px)), mode="reflect")
    return np.clip(inner - ring, 0.0, None)


def object_evidence(
    image: np.ndarray,
    gsd_m: float,
    size_m: tuple[float, float],
    *,
    sharpness: float = 4.0,
    larger: float = 0.5,
) -> tuple[np.ndarray, int]:
    """(float32 (H, W) evidence in [0, 1], number of objects) for targets ``size_m`` = (length, width).

    ``sharpness`` >= 1 is the power the blob score is raised to, ``larger`` >= 0 the weight of
    the score of objects ``LARGER_SCALE`` times the target's size subtracted from it.
    """
    if image.ndim != 3 or image.shape[2] != 3:
        raise SegmentationError(f"target evidence needs an (H, W, 3) image, got {image.shape}")
    length, width = max(size_m), min(size_m)
    if not (gsd_m > 0 and width > 0):
        raise SegmentationError(f"bad GSD {gsd_m} or target size {size_m}")
    if not (sharpness >= 1 and larger >= 0):
        raise SegmentationError(f"bad sharpness {sharpness} or larger {larger}")
    cell = max(gsd_m, width / WORK_PX)
    rgb = _resize(image.astype(np.float32) / np.float32(255.0), _shape_at(image.shape, gsd_m, cell))
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    feats = np.stack([0.299 * r + 0.587 * g + 0.114 * b, r - g, 0.5 * (r + g) - b], axis=2)
    bg_cell = max(cell, 0.5 * length)
    coarse = _resize(feats, _shape_at(feats.shape, cell, bg_cell))
    side = max(3, round(BACKGROUND_LENGTHS * length / bg_cell)) | 1
    med = np.stack([ndi.median_filter(coarse[..., c], size=side) for c in range(3)], axis=2)
    bg = _resize(med, feats.shape[:2]) if med.shape[:2] != feats.shape[:2] else med
    d = np.sqrt(((feats - bg) ** 2).sum(axis=2))
    lp, wp = length / cell, width / cell
    score = _blob_score(d, lp, wp)
    if larger > 0:
        big = _blob_score(d, LARGER_SCALE * lp, LARGER_SCALE * wp)
        score = np.clip(score - larger * big, 0.0, None)
    peak = float(score.max())
    if peak <= 1e-6:
        return np.zeros(image.shape[:2], np.float32), 0
    n = int(ndi.label(score >= OBJECT_SHARE * peak)[1])
    soft = ndi.gaussian_filter((score / peak) ** sharpness, sigma=max(0.5, 0.5 * wp))
    out = _resize(soft, image.shape[:2]) if soft.shape != image.shape[:2] else soft
    top = float(out.max())
    ev = out / top if top > 0 else out
    return np.clip(ev, 0.0, 1.0).astype(np.float32), n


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
