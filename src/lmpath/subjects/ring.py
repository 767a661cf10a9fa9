"""The distance-ring prior: probability density of the find location by distance from the IPP.

Two models turn a subject's published 25 / 50 / 75 / 95 % distances into an areal density
(probability per square metre, integrating to 1 over the plane):

``rings`` (default; MapScore's "Euclidean distance rings", the model scored 0.78 on 376 cases)
    Rings bounded by the four distances and twice the 95 % one hold 25, 25, 25, 20 and 5 % of the
    probability, spread evenly over each ring's area; nothing beyond twice the 95 % distance
    (``arc-models/distance_by_category.py`` of ``ctwardy/mapscore``).
``lognormal``
    The distance is log-normal with mu and sigma fitted by least squares to the four log
    distances against the normal quantiles (``ln q_p = mu + sigma z_p``); the areal density is the
    radial density over ``2 pi r`` (``r`` clamped to ``r_min_m``, a pixel's half width).

Examples
--------
>>> ring = DistanceRing((1.0, 2.0, 3.0, 4.0))
>>> d = ring_density(np.array([500.0, 1500.0, 9000.0]), ring, "rings")
>>> bool(d[0] > d[1] > 0 == d[2])
True
>>> r = np.linspace(0, 8000, 4001)
>>> mass = float((ring_density(r[1:], ring, "rings") * 2 * np.pi * r[1:]).sum() * 2.0)
>>> round(mass, 2)
1.0
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.special import ndtri

from lmpath.errors import ConfigError

#: The ring models, by CLI / TOML name.
RING_MODELS = ("rings", "lognormal")

#: Probability held by the rings 0-25 %, 25-50 %, 50-75 %, 75-95 % and 95 %-2x95 % (MapScore).
RING_SHARES = (0.25, 0.25, 0.25, 0.20, 0.05)
_QUANTILES = (0.25, 0.50, 0.75, 0.95)


@dataclass(frozen=True)
class DistanceRing:
    """A subject's distance from the IPP at 25 / 50 / 75 / 95 % of cases, in kilometres.

    Attributes
    ----------
    quartiles_km
        Four increasing positive distances (25, 50, 75, 95 %).
    source
        Which published row gave them, e.g. ``"hiker/dry/flat"``.
    """

    quartiles_km: tuple[float, float, float, float]
    source: str = ""

    def __post_init__(self) -> None:
        q = self.quartiles_km
        if len(q) != 4 or not all(math.isfinite(v) and v > 0 for v in q):
            raise ConfigError(f"a distance ring needs four positive distances, got {q!r}")
        if any(b <= a for a, b in itertools.pairwise(q)):
            raise ConfigError(f"a distance ring's distances must increase, got {q!r}")

    @property
    def edges_m(self) -> np.ndarray:
        """Ring edges in metres: 0, the four distances and twice the 95 % one."""
        q = np.asarray(self.quartiles_km, np.float64) * 1000.0
        return np.concatenate([[0.0], q, [2.0 * q[-1]]])

    def lognormal(self) -> tuple[float, float]:
        """(mu, sigma) of ln(distance in metres), least squares on the four quantiles."""
        z = ndtri(np.asarray(_QUANTILES))
        y = np.log(np.asarray(self.quartiles_km) * 1000.0)
        sigma, mu = np.polyfit(z, y, 1)
        return float(mu), float(sigma)


def ring_density(
    dist_m: np.ndarray, ring: DistanceRing, model: str = "rings", *, r_min_m: float = 0.5
) -> np.ndarray:
    """Areal probability density (per m^2) at distances ``dist_m`` from the IPP.

    Parameters
    ----------
    dist_m
        Distances in metres (any shape).
    ring
        The subject's distance quantiles.
    model
        ``rings`` or ``lognormal`` (see the module docstring).
    r_min_m
        Lognormal only: distances below this count as this (the density has a pole at 0).
    """
    d = np.asarray(dist_m, dtype=np.float64)
    if model == "rings":
        edges = ring.edges_m
        areas = np.pi * np.diff(edges**2)
        dens = np.asarray(RING_SHARES) / areas
        idx = np.searchsorted(edges, d, side="right") - 1
        out = np.zeros(d.shape, np.float64)
        inside = (idx >= 0) & (idx < len(dens))
        out[inside] = dens[idx[inside]]
        return out
    if model == "lognormal":
        mu, sigma = ring.lognormal()
        r = np.maximum(d, r_min_m)
        radial = np.exp(-((np.log(r) - mu) ** 2) / (2 * sigma**2)) / (
            r * sigma * math.sqrt(2 * math.pi)
        )
        result: np.ndarray = radial / (2 * np.pi * r)
        return result
    raise ConfigError(f"unknown ring model {model!r}; choose one of: {', '.join(RING_MODELS)}")


def ring_grid(shape: tuple[int, int], transform: object, ipp_xy: tuple[float, float]) -> np.ndarray:
    """Distance (m) of each pixel centre of a north-up grid from ``ipp_xy`` (same CRS, metres)."""
    t = transform
    h, w = shape
    xs = t.c + t.a * (np.arange(w) + 0.5)  # type: ignore[attr-defined]
    ys = t.f + t.e * (np.arange(h) + 0.5)  # type: ignore[attr-defined]
    result: np.ndarray = np.hypot(xs[None, :] - ipp_xy[0], ys[:, None] - ipp_xy[1])
    return result


def fuse_ring(
    ring: np.ndarray, context: np.ndarray | None, mask: np.ndarray, context_weight: float = 1.0
) -> np.ndarray:
    """``H = ring x ((1 - w) + w x context / mean(context))`` over ``mask``, rescaled to sum 1.

    ``context`` is any prior on the same grid (image labels, map context); ``None`` or ``w = 0``
    gives the ring alone. Where the product holds no mass inside ``mask`` (the fence lies beyond
    the ring's reach, or the context is 0 wherever the ring is not) the ring is used alone, and
    failing that a uniform map.

    Examples
    --------
    >>> m = np.ones((1, 3), bool)
    >>> fuse_ring(np.array([[2.0, 1.0, 1.0]]), np.array([[0.0, 1.0, 1.0]]), m).round(3).tolist()
    [[0.0, 0.5, 0.5]]
    >>> fuse_ring(np.array([[2.0, 1.0, 1.0]]), None, m).round(3).tolist()
    [[0.5, 0.25, 0.25]]
    """
    if not 0.0 <= context_weight <= 1.0:
        raise ConfigError(f"context weight must be in [0, 1], got {context_weight}")
    r = np.where(mask, np.nan_to_num(np.asarray(ring, np.float64), nan=0.0), 0.0)
    out = r
    if context is not None and context_weight > 0:
        c = np.where(mask, np.clip(np.nan_to_num(np.asarray(context, np.float64)), 0, None), 0.0)
        mean = float(c[mask].mean()) if mask.any() else 0.0
        if mean > 0:
            out = r * ((1.0 - context_weight) + context_weight * c / mean)
    for candidate in (out, r, mask.astype(np.float64)):
        total = float(candidate.sum())
        if total > 0:
            return (candidate / total).astype(np.float32)
    return np.zeros(mask.shape, np.float32)


def fence_mass(ring: np.ndarray, mask: np.ndarray, pixel_area_m2: float) -> float:
    """Share of the ring's probability (a density per m^2) that lies inside ``mask``."""
    return float(np.asarray(ring, np.float64)[mask].sum() * pixel_area_m2)
