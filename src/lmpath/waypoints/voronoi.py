"""Waypoint probabilities from the heatmap over the waypoints' Voronoi cells (the paper's formula).

Each pixel of the searchable area belongs to the cell of its nearest waypoint (a Voronoi
tessellation clipped to the area, computed on the raster with a k-d tree rather than with polygons).
The paper defines

    p_i = (1 / A(v_i)) * integral over v_i of H(x, y) dA

i.e. the mean prior density over cell i. Those values do not sum to 1 (they are densities, and cells
clipped by the fence or by no-fly zones are smaller), so they are normalised to sum to 1 to serve as
the weights of the expected-time objective sum_i p_i t_i. With equal cells this equals the
probability mass of each cell. ``weighting="mass"`` uses the mass itself (the integral without the
1/A factor): the exact probability that the target lies in cell i, which weights small edge cells
less. The paper's form is the default, to reproduce the paper.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from lmpath.errors import GeometryError
from lmpath.types import GeoRaster, Waypoints

WEIGHTINGS = ("paper", "mass")


def cell_probabilities(
    waypoints_xy: np.ndarray,
    heatmap: GeoRaster,
    mask: np.ndarray,
    *,
    weighting: str = "paper",
    chunk: int = 1_000_000,
) -> Waypoints:
    """Waypoints with p_i from ``heatmap`` over their Voronoi cells clipped to ``mask``.

    Parameters
    ----------
    waypoints_xy
        (n, 2) waypoints in ``heatmap.crs``.
    heatmap
        Prior density (H, W); only pixels where ``mask`` is True count.
    mask
        (H, W) bool, True for pixels of the searchable area.
    weighting
        ``"paper"`` (mean density over the cell, normalised) or ``"mass"`` (cell mass).
    chunk
        Pixels queried per k-d tree call (bounds memory).

    Examples
    --------
    >>> from affine import Affine
    >>> h = GeoRaster(np.ones((4, 4), np.float32), Affine(1, 0, 0, 0, -1, 4), "EPSG:32632")
    >>> wp = cell_probabilities(np.array([[1.0, 2.0], [3.0, 2.0]]), h, np.ones((4, 4), bool))
    >>> wp.p.tolist(), wp.cell_area_m2.tolist()
    ([0.5, 0.5], [8.0, 8.0])
    """
    if weighting not in WEIGHTINGS:
        raise GeometryError(
            f"unknown cell weighting {weighting!r}; choose one of: {', '.join(WEIGHTINGS)}"
        )
    xy = np.asarray(waypoints_xy, dtype=np.float64)
    if len(xy) == 0:
        raise GeometryError(
            "no waypoints: the searchable area is smaller than one camera footprint"
        )
    if mask.shape != (heatmap.height, heatmap.width):
        raise GeometryError("area mask and heatmap differ in shape")
    rows, cols = np.nonzero(mask)
    if len(rows) == 0:
        raise GeometryError("the searchable area covers no pixel of the heatmap")
    t = heatmap.transform
    values = np.asarray(heatmap.data, dtype=np.float64)[rows, cols]
    tree = cKDTree(xy)
    owner = np.empty(len(rows), dtype=np.int64)
    for s in range(0, len(rows), chunk):
        r, c = rows[s : s + chunk] + 0.5, cols[s : s + chunk] + 0.5
        px = np.column_stack([t.a * c + t.b * r + t.c, t.d * c + t.e * r + t.f])
        owner[s : s + chunk] = tree.query(px)[1]
    n = len(xy)
    mass = np.bincount(owner, weights=values, minlength=n) * heatmap.pixel_area
    area = np.bincount(owner, minlength=n).astype(np.float64) * heatmap.pixel_area
    if weighting == "paper":
        raw = np.divide(mass, area, out=np.zeros(n), where=area > 0)
    else:
        raw = mass
    total = raw.sum()
    p = raw / total if total > 0 else np.where(area > 0, area / area.sum(), 0.0)
    return Waypoints(xy=xy, p=p, crs=heatmap.crs, cell_area_m2=area)


def effective_cells(p: np.ndarray) -> float:
    """How many equally likely cells the waypoint probabilities are worth: 1 / sum p_i^2.

    Equal to the number of cells for a flat prior and to 1 when one cell holds all the mass; a value
    near the cell count means a prior-guided order has little to gain over a coverage tour.

    Examples
    --------
    >>> effective_cells(np.array([0.25, 0.25, 0.25, 0.25])), effective_cells(np.array([2.0, 0.0]))
    (4.0, 1.0)
    """
    q = np.asarray(p, dtype=np.float64)
    total = float(q.sum())
    return float(total**2 / np.sum(q**2)) if total > 0 else 0.0
