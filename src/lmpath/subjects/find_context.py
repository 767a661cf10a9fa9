"""Find-location shares as probability mass: each mapped feature holds its share of the finds.

ISRID's find-location table (:data:`lmpath.subjects.isrid.FIND_SHARES`) gives the *share of finds*
by feature (25 % on a trail or other linear feature, 13 % at a structure, 14 % in a field, ...),
not a density: a trail buffer covering 1 % of the area that holds 25 % of the finds is 25 times
denser than the average pixel, a field covering 40 % of it that holds 14 % is three times sparser.
Used as per-pixel label weights (the ``weights`` rule, how an image prior combines its labels),
the big area classes swamp the narrow features the finds concentrate on.

The find-share rules read the table as published: feature ``l`` holds its share ``phi_l`` of the
probability, spread over its mapped mask ``M_l`` (a trail's buffer and distance kernel, a field's
polygon: :mod:`lmpath.context.rules`) in proportion to ``M_l``; shares of features the map does
not show in the area go to those it shows (the conditional given what is there). Distance and
find feature are two separate published marginals (Koester, *Lost Person Behavior*, 2008), combined
as independent, as MapScore's combined models multiply a distance model and a feature model (Sava
et al., Transactions in GIS 2016):

``shares`` (default)
    the feature density over the whole searchable area, times the ring:
    ``H = ring x sum_l phi_l M_l / mean(M_l)``;
``ring-shares``
    the shares hold in each distance ring ``b`` (the bands of
    :class:`~lmpath.subjects.ring.DistanceRing`) on their own: each ring keeps its published mass
    and feature ``l`` of ring ``b`` gets exactly ``phi_l`` of it, the shares of features absent
    from a ring going to those present in it.

Both are returned as a context whose mean over each ring's (``shares``: the whole area's)
searchable pixels is 1, for ``ring x context`` (:func:`lmpath.subjects.ring.fuse_ring`). On the
wilderness scene's tuning seeds (3-5) ``shares`` gave the lower mean time-to-find (bench/RESULTS.md).

Examples
--------
>>> ring = DistanceRing((0.001, 0.002, 0.003, 0.004))
>>> dist = np.array([[0.5, 0.5, 0.5, 0.5]])  # every pixel in the first ring
>>> mask = np.ones((1, 4), bool)
>>> trail = np.array([[1.0, 0.0, 0.0, 0.0]])
>>> field = np.array([[0.0, 1.0, 1.0, 1.0]])
>>> ctx = find_share_context({"trail": trail, "field": field}, {"trail": 0.25, "field": 0.75},
...                          dist, ring, mask)
>>> ctx.astype(float).round(3).tolist()  # the trail pixel holds 25 %, each field pixel 25 %
[[1.0, 1.0, 1.0, 1.0]]
>>> ctx = find_share_context({"trail": trail, "field": field}, {"trail": 0.5, "field": 0.5},
...                          dist, ring, mask)
>>> ctx.astype(float).round(3).tolist()
[[2.0, 0.667, 0.667, 0.667]]
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lmpath.errors import ConfigError
from lmpath.subjects.ring import DistanceRing

#: How find-location shares become a context prior (``[subject] context_rule``).
CONTEXT_RULES = ("shares", "ring-shares", "weights")


def ring_bands(dist_m: np.ndarray, ring: DistanceRing) -> np.ndarray:
    """Index of the distance ring (0-4) of each distance; 5 beyond twice the 95 % distance.

    Examples
    --------
    >>> ring_bands(np.array([0.0, 999.0, 1000.0, 7999.0, 8000.0]),
    ...            DistanceRing((1.0, 2.0, 3.0, 4.0))).tolist()
    [0, 0, 1, 4, 5]
    """
    edges = ring.edges_m
    idx = np.searchsorted(edges, np.asarray(dist_m, np.float64), side="right") - 1
    result: np.ndarray = np.clip(idx, 0, len(edges) - 1).astype(np.int8)
    return result


def find_share_context(
    masks: Mapping[str, np.ndarray],
    shares: Mapping[str, float],
    dist_m: np.ndarray,
    ring: DistanceRing,
    mask: np.ndarray,
    *,
    per_ring: bool = True,
) -> np.ndarray:
    """The find-share context (module docstring): mean 1 over each ring's pixels in ``mask``.

    Parameters
    ----------
    masks
        Each feature's mask ``M_l`` (H, W), values >= 0 (a buffer of 1s, or a distance kernel).
    shares
        Each feature's share of finds (any positive scale; features without a share are skipped).
    dist_m
        (H, W) distance of each pixel from the IPP in metres.
    ring
        The subject's distance ring (its bands are where the shares hold).
    mask
        (H, W) bool, the searchable pixels.
    per_ring
        True: the shares hold in each ring (``ring-shares``); False: over the whole searchable
        area, then times the ring (``shares``).

    Returns
    -------
    numpy.ndarray
        float32 (H, W); 1 in a ring no feature reaches, 0 outside ``mask``.
    """
    search = np.asarray(mask, bool)
    bands = ring_bands(dist_m, ring)
    if not per_ring:
        bands = np.zeros_like(bands)
    if bands.shape != search.shape:
        raise ConfigError(f"distance grid {bands.shape} and search mask {search.shape} differ")
    use = {k: float(w) for k, w in shares.items() if k in masks and w > 0}
    if any(not np.isfinite(w) for w in use.values()):
        raise ConfigError(f"find-location shares must be finite, got {use}")
    out = np.where(search, 1.0, 0.0)
    for b in np.unique(bands[search]):
        pix = search & (bands == b)
        n = int(pix.sum())
        terms = []
        for label, w in use.items():
            m = np.clip(np.nan_to_num(np.asarray(masks[label], np.float64)[pix]), 0.0, None)
            total = float(m.sum())
            if total > 0:
                terms.append((w, m / total))
        if not terms:
            continue
        wsum = sum(w for w, _ in terms)
        out[pix] = n * sum(w / wsum * m for w, m in terms)
    return out.astype(np.float32)
