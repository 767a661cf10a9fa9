"""The default segmenter's morphology and per-component statistics as plain ``scipy.ndimage`` calls.

:data:`SCIPY` is what the segmenter ran before its speed work; :mod:`lmpath.prior.regions` has the
fast implementation with the same results, and the tests compare the two call by call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage as ndi


def _scipy_opening(mask: np.ndarray, radius_px: float) -> np.ndarray:
    if not mask.any():
        return mask
    eroded = ndi.distance_transform_edt(mask) > radius_px
    if not eroded.any():
        return eroded
    return np.asarray(ndi.distance_transform_edt(~eroded) <= radius_px)


def _scipy_closing(mask: np.ndarray, iterations: int) -> np.ndarray:
    padded = np.pad(mask, iterations, mode="edge")
    closed = ndi.binary_closing(padded, structure=np.ones((3, 3), bool), iterations=iterations)
    return np.asarray(closed[iterations:-iterations, iterations:-iterations])


def _scipy_small_holes(mask: np.ndarray, max_area: float) -> np.ndarray:
    holes, nh = ndi.label(ndi.binary_fill_holes(mask) & ~mask)
    if not nh:
        return np.zeros(mask.shape, bool)
    small = np.asarray(ndi.sum(holes > 0, holes, np.arange(1, nh + 1))) < max_area
    return np.asarray(np.concatenate([[False], small])[holes], dtype=bool)


def _idx(n: int) -> np.ndarray:
    return np.arange(1, n + 1)


def _scipy_comp_max(values: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
    return np.asarray(ndi.maximum(values, labels, _idx(n)))


def _scipy_comp_any(mask: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
    return np.asarray(ndi.maximum(mask, labels, _idx(n))) > 0


def _scipy_comp_count(mask: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
    return np.asarray(ndi.sum(mask, labels, _idx(n)), dtype=np.float64)


def _scipy_comp_mean(values: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
    with np.errstate(invalid="ignore"):  # 0 / 0 for a component with no pixel: nan -> 0
        return np.nan_to_num(np.asarray(ndi.mean(values, labels, _idx(n))))


def _scipy_comp_median(
    values: np.ndarray, labels: np.ndarray, n: int, wanted: np.ndarray
) -> np.ndarray:
    return np.asarray(ndi.median(values, labels, _idx(n)))


def _scipy_ring_share(labels: np.ndarray, n: int, inside: np.ndarray, ring_px: int) -> np.ndarray:
    grown = ndi.grey_dilation(labels, size=2 * ring_px + 1)
    ring = (labels == 0) & (grown > 0)
    ring_n = np.asarray(ndi.sum(ring, grown, _idx(n)), dtype=np.float64)
    hit_n = np.asarray(ndi.sum(ring & inside, grown, _idx(n)), dtype=np.float64)
    return hit_n / np.maximum(ring_n, 1.0)


@dataclass(frozen=True)
class Components:
    """4-connected components of a mask: ``labels`` 1..n, and per component its box and area.

    ``top``/``left`` are the first row/column, ``bottom``/``right`` one past the last (as slices).
    """

    labels: np.ndarray
    n: int
    top: np.ndarray
    left: np.ndarray
    bottom: np.ndarray
    right: np.ndarray
    area: np.ndarray


class ScipyOps:
    """The segmenter's morphology and per-component statistics as plain ``scipy.ndimage`` calls.

    Components are numbered 1..n (``ndi.label``); every per-component result has length n.
    """

    name = "scipy"

    def edt(self, mask: np.ndarray) -> np.ndarray:
        """Euclidean distance of each True pixel to the nearest False one (float64)."""
        return np.asarray(ndi.distance_transform_edt(mask))

    def label(self, mask: np.ndarray) -> tuple[np.ndarray, int]:
        """4-connected components numbered 1..n (int32), and n."""
        labels, n = ndi.label(mask)
        return labels, int(n)

    def components(self, mask: np.ndarray) -> Components:
        """:meth:`label`, with each component's bounding box and pixel count."""
        labels, n = ndi.label(mask)
        objs = ndi.find_objects(labels)
        box = np.array(
            [(s[0].start, s[1].start, s[0].stop, s[1].stop) for s in objs], dtype=np.int64
        ).reshape(-1, 4)
        area = np.bincount(labels.ravel(), minlength=n + 1)[1:]
        return Components(labels, int(n), box[:, 0], box[:, 1], box[:, 2], box[:, 3], area)

    def erode(self, mask: np.ndarray, iterations: int) -> np.ndarray:
        """``iterations`` erosions by the 3 x 3 cross, False outside the array."""
        return np.asarray(ndi.binary_erosion(mask, iterations=iterations))

    def dilate(self, mask: np.ndarray, iterations: int) -> np.ndarray:
        """``iterations`` dilations by the 3 x 3 cross, False outside the array."""
        return np.asarray(ndi.binary_dilation(mask, iterations=iterations))

    def opening(self, mask: np.ndarray, radius_px: float) -> np.ndarray:
        """Binary opening by a disk, through two Euclidean distance transforms."""
        return _scipy_opening(mask, radius_px)

    def closing(self, mask: np.ndarray, iterations: int) -> np.ndarray:
        """Binary closing by a 3 x 3 square ``iterations`` times, the border extended."""
        return _scipy_closing(mask, iterations)

    def small_holes(self, mask: np.ndarray, max_area: float) -> np.ndarray:
        """The holes of ``mask`` (background not 4-connected to the edge) under ``max_area`` px."""
        return _scipy_small_holes(mask, max_area)

    def comp_max(self, values: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
        """Per-component maximum of non-negative ``values``."""
        return _scipy_comp_max(values, labels, n)

    def comp_any(self, mask: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
        """Per component: whether it holds a True pixel of ``mask``."""
        return _scipy_comp_any(mask, labels, n)

    def comp_count(self, mask: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
        """Per component: its number of True pixels of ``mask`` (float64)."""
        return _scipy_comp_count(mask, labels, n)

    def comp_mean(self, values: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
        """Per-component mean; 0 for a component with no pixel."""
        return _scipy_comp_mean(values, labels, n)

    def comp_median(
        self, values: np.ndarray, labels: np.ndarray, n: int, wanted: np.ndarray
    ) -> np.ndarray:
        """Per-component median; only the ``wanted`` (n,) ones are needed."""
        return _scipy_comp_median(values, labels, n, wanted)

    def ring_share(
        self, labels: np.ndarray, n: int, inside: np.ndarray, ring_px: int
    ) -> np.ndarray:
        """Per component: the share of a ``ring_px`` ring around it that is ``inside``."""
        return _scipy_ring_share(labels, n, inside, ring_px)


SCIPY = ScipyOps()
