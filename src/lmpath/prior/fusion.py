"""Fusing per-window masks into per-label mean masks M_l and the normalised heatmap H.

``M_l(x, y)`` is the mean of the window masks over the windows that contain (x, y). The fusion rule
combines the M_l into one score S, and ``H = S / sum(S over the mask)``, so H sums to 1 over the
searchable pixels and is 0 outside them:

``sum``
    S = sum_l M_l (the paper; every label weighs 1).
``weighted``
    S = sum_l w_l M_l with the label weights.
``max``
    S = max_l M_l.

All rasters are float32; only scalar totals are accumulated in float64.
"""

from __future__ import annotations

from collections.abc import Sequence
from enum import StrEnum

import numpy as np

from lmpath.errors import ConfigError, SegmentationError
from lmpath.prior.windows import WindowSpec


class Fusion(StrEnum):
    """The fusion rules, by CLI name."""

    SUM = "sum"
    MAX = "max"
    WEIGHTED = "weighted"

    @classmethod
    def parse(cls, name: str) -> Fusion:
        """The rule called ``name``; a :class:`ConfigError` lists the choices."""
        try:
            return cls(name)
        except ValueError:
            choices = ", ".join(m.value for m in cls)
            raise ConfigError(f"unknown fusion rule {name!r}; choose one of: {choices}") from None


class MaskAccumulator:
    """Float32 running sums of window masks per label and the count of windows per pixel."""

    def __init__(self, n_labels: int, shape: tuple[int, int]) -> None:
        self.sums = np.zeros((n_labels, *shape), dtype=np.float32)
        self.count = np.zeros(shape, dtype=np.float32)

    def add(self, spec: WindowSpec, masks: np.ndarray) -> None:
        """Add one window's (L, h, w) masks at its place in the image."""
        rs, cs = spec.slices
        self.sums[:, rs, cs] += masks
        self.count[rs, cs] += 1.0

    def means(self) -> np.ndarray:
        """M_l, shape (L, H, W): the sums divided by the counts, in place; 0 where no window fell."""
        covered = self.count > 0
        np.divide(self.sums, self.count, out=self.sums, where=covered)
        self.sums[:, ~covered] = 0.0
        return self.sums


def fuse(means: np.ndarray, weights: Sequence[float], rule: Fusion) -> np.ndarray:
    """The unnormalised score S (H, W) float32 from the per-label means (L, H, W).

    Examples
    --------
    >>> m = np.array([[[0.2, 0.0]], [[0.4, 0.5]]], np.float32)
    >>> fuse(m, [1.0, 0.5], Fusion.WEIGHTED).astype(float).round(3).tolist()
    [[0.4, 0.25]]
    >>> fuse(m, [1.0, 0.5], Fusion.MAX).astype(float).round(3).tolist()
    [[0.4, 0.5]]
    """
    if means.ndim != 3 or means.shape[0] != len(weights):
        raise SegmentationError(f"{means.shape[0]} label masks but {len(weights)} weights")
    out = np.zeros(means.shape[1:], dtype=np.float32)
    if rule is Fusion.MAX:
        for m in means:
            np.maximum(out, m, out=out)
        return out
    for m, w in zip(means, weights, strict=True):
        out += m if rule is Fusion.SUM else np.float32(w) * m
    return out


def normalise(score: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, bool]:
    """H = score / its total over ``mask``, 0 outside; uniform over ``mask`` when the total is 0.

    Returns the heatmap and whether the uniform fallback was used.

    Examples
    --------
    >>> h, empty = normalise(np.zeros((1, 4), np.float32), np.array([[True, True, False, True]]))
    >>> (h * 3).round(3).tolist(), empty
    ([[1.0, 1.0, 0.0, 1.0]], True)
    """
    n = int(mask.sum())
    if n == 0:
        raise SegmentationError("the search mask holds no pixel: nothing to put probability on")
    score = np.where(mask, score, np.float32(0.0)).astype(np.float32, copy=False)
    total = float(score.sum(dtype=np.float64))
    if not np.isfinite(total) or total <= 0.0:
        return np.where(mask, np.float32(1.0 / n), np.float32(0.0)).astype(np.float32), True
    score *= np.float32(1.0 / total)
    return score, False


def mix_uniform(heat: np.ndarray, mask: np.ndarray, share: float) -> np.ndarray:
    """``(1 - share) * heat + share * uniform`` over ``mask``: a prior hedged against its errors.

    ``heat`` sums to 1 over ``mask``; so does the result, and no searchable pixel is left at 0.

    Examples
    --------
    >>> h = np.array([[1.0, 0.0, 0.0, 0.0]], np.float32)
    >>> mix_uniform(h, np.array([[True, True, True, False]]), 0.3).astype(float).round(3).tolist()
    [[0.8, 0.1, 0.1, 0.0]]
    """
    if not 0 <= share < 1:
        raise ConfigError(f"uniform share must be in [0, 1), got {share}")
    n = int(mask.sum())
    if share == 0 or n == 0:
        return heat
    out = np.where(mask, (1 - share) * heat + np.float32(share / n), np.float32(0.0))
    return out.astype(np.float32)
