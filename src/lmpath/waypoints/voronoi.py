"""Waypoint probabilities from the heatmap over the waypoints' cells (the paper's formula).

The pipeline's cell is the lattice cell's piece of the searchable area (:func:`cell_masses`): a
photo point may move off its cell's centre (:mod:`lmpath.waypoints.placement`), so the nearest
photo point no longer says which cell a spot belongs to. :func:`cell_probabilities` keeps the
Voronoi form for given waypoints: each spot belongs to the cell of its nearest waypoint (a
tessellation clipped to the area, computed with a k-d tree rather than with polygons). Either way
the prior is integrated by area: pixels coarser than the cells are split into sub-pixels
(:func:`prior_samples`), so any prior resolution gives the same p_i. The paper defines

    p_i = (1 / A(v_i)) * integral over v_i of H(x, y) dA

i.e. the mean prior density over cell i. Those values do not sum to 1 (they are densities, and cells
clipped by the fence or by no-fly zones are smaller), so they are normalised to sum to 1 to serve as
the weights of the expected-time objective sum_i p_i t_i. With equal cells this equals the
probability mass of each cell. ``weighting="mass"`` uses the mass itself (the integral without the
1/A factor): the exact probability that the target lies in cell i, which weights small edge cells
less. The paper's form is the default, to reproduce the paper.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import shapely
from scipy.ndimage import distance_transform_edt
from scipy.spatial import cKDTree
from shapely.geometry.base import BaseGeometry

from lmpath.errors import GeometryError
from lmpath.types import GeoRaster, Waypoints
from lmpath.waypoints.lattice import LatticeCells

WEIGHTINGS = ("paper", "mass")
#: Samples per cell side at least: pixels coarser than cell side / SUBSAMPLE are supersampled.
SUBSAMPLE = 8


def pixel_size(heatmap: GeoRaster) -> tuple[float, float]:
    """(width, height) of one pixel in CRS units."""
    t = heatmap.transform
    return abs(float(t.a)), abs(float(t.e))


def prior_samples(
    heatmap: GeoRaster, mask: np.ndarray, *, step_m: float, chunk: int = 1_000_000
) -> Iterator[tuple[np.ndarray, np.ndarray, float]]:
    """Points, probability weights and the ground area of each, integrating the prior by area.

    Pixels no larger than ``step_m`` give their centre (where ``mask`` holds). Coarser pixels are
    split into sub-pixels at most ``step_m`` wide, each carrying its share of the pixel's value,
    so a coarse prior spreads over the cells it overlaps instead of landing on the cell that owns
    its centre. Yields ``(xy (k, 2), weight (k,), sample_area_m2)`` chunk by chunk.
    """
    px, py = pixel_size(heatmap)
    nx, ny = max(1, math.ceil(px / step_m - 1e-9)), max(1, math.ceil(py / step_m - 1e-9))
    t = heatmap.transform
    data = np.asarray(heatmap.data, dtype=np.float64)
    rows, cols = np.nonzero(mask)
    sub = np.stack(np.meshgrid((np.arange(nx) + 0.5) / nx, (np.arange(ny) + 0.5) / ny), -1)
    sub = sub.reshape(-1, 2)
    k = len(sub)
    step = max(1, chunk // k)
    for s in range(0, len(rows), step):
        r, c = rows[s : s + step], cols[s : s + step]
        rr = np.repeat(r, k) + np.tile(sub[:, 1], len(r))
        cc = np.repeat(c, k) + np.tile(sub[:, 0], len(c))
        xy = np.column_stack([t.a * cc + t.c, t.e * rr + t.f])
        yield xy, np.repeat(data[r, c], k) / k, heatmap.pixel_area / k


def _pixels_over(
    heatmap: GeoRaster, mask: np.ndarray, area: BaseGeometry
) -> tuple[np.ndarray, np.ndarray]:
    """Boxes and values of the pixels over ``area``'s bounds; a pixel outside ``mask`` (its centre
    off the area, so zeroed by the normalisation) lends the value of the nearest pixel in it."""
    t = heatmap.transform
    x0, y0, x1, y1 = area.bounds
    cs = [((x - t.c) / t.a, (y - t.f) / t.e) for x in (x0, x1) for y in (y0, y1)]
    c0 = max(0, math.floor(min(c for c, _ in cs)))
    c1 = min(heatmap.width, math.ceil(max(c for c, _ in cs)))
    r0 = max(0, math.floor(min(r for _, r in cs)))
    r1 = min(heatmap.height, math.ceil(max(r for _, r in cs)))
    rows, cols = (a.ravel() for a in np.mgrid[r0:r1, c0:c1])
    data = np.asarray(heatmap.data, dtype=np.float64)
    values = data[rows, cols]
    if mask.any() and not mask[rows, cols].all():
        near = distance_transform_edt(~mask, return_distances=False, return_indices=True)
        values = np.where(mask[rows, cols], values, data[near[0][rows, cols], near[1][rows, cols]])
    xa, xb = t.a * cols + t.c, t.a * (cols + 1) + t.c
    ya, yb = t.e * rows + t.f, t.e * (rows + 1) + t.f
    boxes = shapely.box(
        np.minimum(xa, xb), np.minimum(ya, yb), np.maximum(xa, xb), np.maximum(ya, yb)
    )
    return boxes, values


def coarse_prior_warning(heatmap: GeoRaster, cell_m: float) -> str | None:
    """A warning when the prior's pixels are coarser than the photo cells (``cell_m`` side)."""
    px, py = pixel_size(heatmap)
    if max(px, py) <= cell_m:
        return None
    return (
        f"the prior's pixels ({px:.1f} x {py:.1f} m) are coarser than the photo cells "
        f"({cell_m:.1f} m): each cell gets the prior's mean over its area, so neighbouring cells "
        "under one pixel cannot be told apart"
    )


def cell_masses(
    cells: LatticeCells,
    heatmap: GeoRaster,
    mask: np.ndarray,
    *,
    area: BaseGeometry,
    chunk: int = 1_000_000,
) -> tuple[np.ndarray, np.ndarray]:
    """Probability mass and sampled area of each lattice cell's piece of ``area``.

    The integral of the prior over each piece by area. Pixels finer than an eighth of a cell count
    at their centre (ground in a grid cell too small to keep, below ``MIN_CELL_SHARE``, counts for
    the nearest kept cell, whose piece holds it); coarser pixels are intersected with the pieces
    exactly.

    Examples
    --------
    >>> from affine import Affine
    >>> from shapely.geometry import box
    >>> from lmpath.waypoints.lattice import lattice_cells
    >>> one = GeoRaster(np.ones((1, 1), np.float32), Affine(800, 0, -400, 0, -800, 400), "EPSG:32632")
    >>> cells = lattice_cells(box(0, 0, 100, 50), along_m=25, across_m=25, angle=0.0)
    >>> mass, _ = cell_masses(cells, one, np.ones((1, 1), bool), area=box(0, 0, 100, 50))
    >>> (mass / mass.sum()).round(3).tolist()
    [0.125, 0.125, 0.125, 0.125, 0.125, 0.125, 0.125, 0.125]
    """
    n = len(cells)
    one = np.arange(n)
    mass, sampled, _, _ = part_masses(
        cells, one, cells.pieces, np.ones(n, bool), heatmap, mask, area=area, chunk=chunk
    )
    return mass, sampled


def part_masses(
    cells: LatticeCells,
    part_cell: np.ndarray,
    parts: np.ndarray,
    whole: np.ndarray,
    heatmap: GeoRaster,
    mask: np.ndarray,
    *,
    area: BaseGeometry,
    chunk: int = 1_000_000,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Masses and sampled areas of the cells and of disjoint ``parts`` of their pieces.

    ``part_cell`` (k,) names the cell of each part (polygons ``parts``); ``whole`` (n,) is True
    for a cell whose one part is its whole piece. Ground of a cell in none of its parts belongs to
    no part (its mass is in the cell's but in no part's). Fine pixels count at their centre, the
    samples of a split cell by the part holding them; coarse pixels are intersected exactly.

    Returns
    -------
    cell_mass, cell_sampled, part_mass, part_sampled
    """
    n, k = len(cells), len(part_cell)
    step = min(cells.along_m, cells.across_m) / SUBSAMPLE
    if max(pixel_size(heatmap)) > step:  # coarse: exact pixel-by-piece overlap areas
        boxes, values = _pixels_over(heatmap, mask, area)
        tree = shapely.STRtree(boxes)

        def overlap(geoms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            pi, pj = tree.query(geoms, predicate="intersects")
            inter = shapely.area(shapely.intersection(geoms[pi], boxes[pj]))
            m = len(geoms)
            w = np.bincount(pi, weights=values[pj] * inter / heatmap.pixel_area, minlength=m)
            return w, np.bincount(pi, weights=inter, minlength=m).astype(np.float64)

        mass, sampled = overlap(cells.pieces)
        # a whole cell's one part is its piece: its figures are the cell's (no second overlay)
        pmass, psampled = mass[part_cell].copy(), sampled[part_cell].copy()
        split = np.flatnonzero(~whole[part_cell])
        if len(split):
            pmass[split], psampled[split] = overlap(parts[split])
        return mass, sampled, pmass, psampled
    owner = _grid_owner(cells)
    first = np.full(n, -1, dtype=np.int64)  # the part of a whole cell
    wp = np.flatnonzero(whole[part_cell])
    first[part_cell[wp]] = wp
    split = np.flatnonzero(~whole[part_cell])
    tree = shapely.STRtree(parts[split]) if len(split) else None
    mass, sampled = np.zeros(n), np.zeros(n)
    pmass, psampled = np.zeros(k), np.zeros(k)
    for xy, w, a in prior_samples(heatmap, mask, step_m=step, chunk=chunk):
        g = cells.grid_cell(xy)
        ok = g >= 0
        xy, w, o = xy[ok], w[ok], owner[g[ok]]
        ok = o >= 0
        xy, w, o = xy[ok], w[ok], o[ok]
        mass += np.bincount(o, weights=w, minlength=n)
        sampled += np.bincount(o, minlength=n) * a
        part = first[o]
        if tree is not None:
            si, pi = tree.query(shapely.points(xy[part < 0]), predicate="intersects")
            idx = np.flatnonzero(part < 0)[si]
            good = part_cell[split[pi]] == o[idx]
            part[idx[good]] = split[pi[good]]  # a point on a shared edge: the last part wins
        hit = part >= 0
        pmass += np.bincount(part[hit], weights=w[hit], minlength=k)
        psampled += np.bincount(part[hit], minlength=k) * a
    return mass, sampled, pmass, psampled


def _grid_owner(cells: LatticeCells) -> np.ndarray:
    """The kept cell each grid cell's ground counts for (:attr:`LatticeCells.owner`)."""
    rows, cols = cells.shape
    if len(cells.owner) == rows * cols:
        return cells.owner
    n = len(cells)
    owner = np.full(rows * cols, -1, dtype=np.int64)
    if n:
        gi, gj = np.meshgrid(np.arange(cols), np.arange(rows))
        grid_uv = np.column_stack(
            [
                cells.origin_uv[0] + cells.along_m * (gi.ravel() + 0.5),
                cells.origin_uv[1] + cells.across_m * (gj.ravel() + 0.5),
            ]
        )
        owner = cKDTree(cells.to_uv(cells.centres)).query(grid_uv)[1].astype(np.int64)
        owner[cells.index[:, 1] * cols + cells.index[:, 0]] = np.arange(n)
    return owner


def cell_probabilities(
    waypoints_xy: np.ndarray,
    heatmap: GeoRaster,
    mask: np.ndarray,
    *,
    weighting: str = "paper",
    chunk: int = 1_000_000,
) -> Waypoints:
    """Waypoints with p_i from ``heatmap`` over their Voronoi cells clipped to ``mask``.

    Pixels coarser than an eighth of the mean cell's side are supersampled
    (:func:`prior_samples`), so p_i does not depend on the prior's resolution.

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
    check_weighting(weighting)
    xy = np.asarray(waypoints_xy, dtype=np.float64)
    if len(xy) == 0:
        raise GeometryError(
            "no waypoints: the searchable area is smaller than one camera footprint"
        )
    if mask.shape != (heatmap.height, heatmap.width):
        raise GeometryError("area mask and heatmap differ in shape")
    if not mask.any():
        raise GeometryError("the searchable area covers no pixel of the heatmap")
    tree = cKDTree(xy)
    n = len(xy)
    mass = np.zeros(n)
    area = np.zeros(n)
    step = math.sqrt(mask.sum() * heatmap.pixel_area / n) / SUBSAMPLE
    for px, w, a in prior_samples(heatmap, mask, step_m=step, chunk=chunk):
        owner = tree.query(px)[1]
        mass += np.bincount(owner, weights=w, minlength=n)
        area += np.bincount(owner, minlength=n) * a
    return Waypoints(xy=xy, p=weigh(mass, area, weighting), crs=heatmap.crs, cell_area_m2=area)


def check_weighting(weighting: str) -> None:
    """Raise :class:`GeometryError` for an unknown cell weighting."""
    if weighting not in WEIGHTINGS:
        raise GeometryError(
            f"unknown cell weighting {weighting!r}; choose one of: {', '.join(WEIGHTINGS)}"
        )


def weigh(mass: np.ndarray, area: np.ndarray, weighting: str) -> np.ndarray:
    """Cell probabilities summing to 1: the mass or the paper's mean density, normalised;
    by area where the prior holds no mass at all."""
    n = len(mass)
    raw = np.divide(mass, area, out=np.zeros(n), where=area > 0) if weighting == "paper" else mass
    total = raw.sum()
    if total > 0:
        return raw / total
    return np.where(area > 0, area / area.sum(), 0.0) if area.sum() > 0 else np.full(n, 1.0 / n)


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
