"""How much a prior map knows about where targets are: lift and MapScore's rank score.

Both take the prior as a 2-D array over a grid and the targets as (row, col) pixel indices of
that grid; pixels outside ``mask`` (the searchable area) are not part of the map.

- **lift**: the mean prior value at (or near) the targets over the mean prior value over the
  area. 1 for a uniform prior, above 1 when the prior puts more probability where targets are.
- **rank score** (MapScore; Rossmo's rank with Koester's tie rule, as MapScore scores lost-person
  models): for each target r = (n + m / 2) / N, where n pixels of the area are more probable than
  the target's pixel, m are equally probable (the target's own pixel included) and N is the number
  of area pixels; R = (0.5 - r) / 0.5. A uniform map scores 0, a map whose single most probable
  pixel holds the target scores close to 1, and the worst map -1. The score of a set of targets is
  the mean over targets.

Examples
--------
>>> prior = np.array([[4.0, 3.0], [2.0, 1.0]])
>>> mask = np.ones((2, 2), bool)
>>> rank_scores(prior, mask, np.array([[0, 0], [1, 1]])).round(3).tolist()
[0.75, -0.75]
>>> round(float(rank_score(np.ones((3, 3)), np.ones((3, 3), bool), np.array([[1, 1]]))), 6)
0.0
>>> round(lift(prior, mask, np.array([[0, 0]])), 3)
1.6
"""

from __future__ import annotations

import numpy as np

from lmpath.errors import SimulationError


def _targets_in(mask: np.ndarray, targets_rc: np.ndarray) -> np.ndarray:
    rc = np.asarray(targets_rc, dtype=np.int64).reshape(-1, 2)
    h, w = mask.shape
    ok = (rc[:, 0] >= 0) & (rc[:, 0] < h) & (rc[:, 1] >= 0) & (rc[:, 1] < w)
    rc = rc[ok]
    rc = rc[mask[rc[:, 0], rc[:, 1]]]
    if len(rc) == 0:
        raise SimulationError("no target lies inside the scored area")
    return rc


def rank_scores(prior: np.ndarray, mask: np.ndarray, targets_rc: np.ndarray) -> np.ndarray:
    """MapScore rank score R of each target inside ``mask`` (targets outside it are left out).

    Parameters
    ----------
    prior
        (H, W) prior values (any scale: only their order matters).
    mask
        (H, W) bool, True for pixels of the scored area.
    targets_rc
        (n, 2) integer (row, col) of each target's pixel.
    """
    values = np.asarray(prior, dtype=np.float64)
    if values.shape != mask.shape:
        raise SimulationError(f"prior {values.shape} and mask {mask.shape} differ in shape")
    rc = _targets_in(mask, targets_rc)
    area = np.sort(np.nan_to_num(values[mask], nan=0.0))
    n_total = len(area)
    at = np.nan_to_num(values[rc[:, 0], rc[:, 1]], nan=0.0)
    above = n_total - np.searchsorted(area, at, side="right")
    equal = np.searchsorted(area, at, side="right") - np.searchsorted(area, at, side="left")
    r = (above + equal / 2.0) / n_total
    result: np.ndarray = (0.5 - r) / 0.5
    return result


def rank_score(prior: np.ndarray, mask: np.ndarray, targets_rc: np.ndarray) -> float:
    """Mean MapScore rank score over the targets (see :func:`rank_scores`)."""
    return float(rank_scores(prior, mask, targets_rc).mean())


def lift(
    prior: np.ndarray, mask: np.ndarray, targets_rc: np.ndarray, *, radius_px: float = 0.0
) -> float:
    """Mean prior within ``radius_px`` pixels of the targets over the mean prior over ``mask``.

    With ``radius_px`` 0 only each target's own pixel counts; otherwise the union of the discs
    around the targets (clipped to ``mask``) is averaged, each pixel once.
    """
    values = np.nan_to_num(np.asarray(prior, dtype=np.float64), nan=0.0)
    if values.shape != mask.shape:
        raise SimulationError(f"prior {values.shape} and mask {mask.shape} differ in shape")
    rc = _targets_in(mask, targets_rc)
    base = float(values[mask].mean())
    if base <= 0:
        raise SimulationError("the prior holds no probability inside the scored area")
    if radius_px <= 0:
        near = np.zeros(mask.shape, bool)
        near[rc[:, 0], rc[:, 1]] = True
    else:
        near = _discs(mask.shape, rc, radius_px)
    near &= mask
    return float(values[near].mean()) / base


def _discs(shape: tuple[int, ...], rc: np.ndarray, radius_px: float) -> np.ndarray:
    """Boolean (H, W) union of discs of ``radius_px`` around each (row, col)."""
    r = int(np.ceil(radius_px))
    dy, dx = np.mgrid[-r : r + 1, -r : r + 1]
    inside = dy**2 + dx**2 <= radius_px**2
    dy, dx = dy[inside], dx[inside]
    rows = (rc[:, :1] + dy[None, :]).ravel()
    cols = (rc[:, 1:] + dx[None, :]).ravel()
    h, w = shape[0], shape[1]
    ok = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
    out = np.zeros((h, w), bool)
    out[rows[ok], cols[ok]] = True
    return out
