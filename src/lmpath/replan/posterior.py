"""The search posterior after photos that did not find the target (pure).

With prior density q(x) and photos whose footprints cover x k(x) times, each photo detecting a
target in view with probability P, the probability of no detection given the target at x is
(1 - P)^k(x), so by Bayes' rule the posterior is q(x) (1 - P)^k(x) / sum_x' q(x') (1 - P)^k(x').
A footprint is the rectangle ``footprint_m = (across, along)`` centred under the photo with its
along side at ``line_angle_rad`` (the camera's fixed yaw along the survey lines, as the simulator).

Examples
--------
>>> from affine import Affine
>>> heat = GeoRaster(np.full((4, 4), 1 / 16, np.float32), Affine(1, 0, 0, 0, -1, 4), "EPSG:32633")
>>> post = posterior(heat, np.array([[1.0, 3.0]]), (2.0, 2.0), 0.0, p_detect=1.0)
>>> float(post.data[:2, :2].sum()), round(float(post.data.sum()), 6)
(0.0, 1.0)
"""

from __future__ import annotations

import numpy as np

from lmpath.errors import ConfigError
from lmpath.planning.detection import check_p_detect
from lmpath.types import GeoRaster


def look_counts(
    heat: GeoRaster, photos_xy: np.ndarray, footprint_m: tuple[float, float], line_angle_rad: float
) -> np.ndarray:
    """(rows, cols) number of photos whose footprint covers each pixel centre."""
    rows, cols = heat.data.shape[:2]
    tr = heat.transform
    c, s = np.cos(line_angle_rad), np.sin(line_angle_rad)
    half_along, half_across = footprint_m[1] / 2.0, footprint_m[0] / 2.0
    reach = float(np.hypot(half_along, half_across))
    counts = np.zeros((rows, cols), np.int32)
    for x, y in np.asarray(photos_xy, dtype=float).reshape(-1, 2):
        # north-up grid (GeoRaster checks b = d = 0): col = (x - c) / a, row = (y - f) / e
        cx = sorted(((x - reach - tr.c) / tr.a, (x + reach - tr.c) / tr.a))
        ry = sorted(((y - reach - tr.f) / tr.e, (y + reach - tr.f) / tr.e))
        c0, c1 = max(int(np.floor(cx[0])), 0), min(int(np.ceil(cx[1])) + 1, cols)
        r0, r1 = max(int(np.floor(ry[0])), 0), min(int(np.ceil(ry[1])) + 1, rows)
        if c0 >= c1 or r0 >= r1:
            continue
        cc, rr = np.meshgrid(np.arange(c0, c1) + 0.5, np.arange(r0, r1) + 0.5)
        px = tr.a * cc + tr.b * rr + tr.c
        py = tr.d * cc + tr.e * rr + tr.f
        u = (px - x) * c + (py - y) * s
        v = -(px - x) * s + (py - y) * c
        inside = (np.abs(u) <= half_along) & (np.abs(v) <= half_across)
        counts[r0:r1, c0:c1] += inside
    return counts


def posterior(
    heat: GeoRaster,
    photos_xy: np.ndarray,
    footprint_m: tuple[float, float],
    line_angle_rad: float,
    *,
    p_detect: float,
) -> GeoRaster:
    """The prior ``heat`` (same CRS as ``photos_xy``) after those photos missed the target.

    Raises
    ------
    ConfigError
        ``p_detect`` outside (0, 1], or photos that leave no probability anywhere (P = 1 and
        every pixel photographed).
    """
    pd = check_p_detect(p_detect)
    data = np.nan_to_num(np.asarray(heat.data, dtype=np.float64), nan=0.0)
    k = look_counts(heat, photos_xy, footprint_m, line_angle_rad)
    post = data * (1.0 - pd) ** k
    total = float(post.sum())
    if not total > 0:
        raise ConfigError(
            "the flown photos cover all of the prior's probability with p_detect = 1: "
            "nothing is left to search (give --p-detect below 1)"
        )
    return heat.with_data((post / total).astype(np.float32))
