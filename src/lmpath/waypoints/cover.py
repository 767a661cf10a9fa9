"""Coverage by area: what reachable photos can see, and extra photo points until a cell is seen.

The camera looks straight down with its yaw along the lattice lines, so one photo from ``q`` sees
the rectangle ``q + R`` (``R`` the footprint, ``along`` by ``across``, turned by the lattice
angle). The ground *some* photo point of a region ``Q`` can see is the Minkowski sum ``Q + R``
(:func:`box_sum`). The *seeable* part of the searchable area (:func:`seeable_region`) is the area
within ``Q + R_s``, where ``Q`` is where photo points may sit (the reachable region,
``INSET_M`` inside it) and ``R_s`` the footprint shrunk on each side by a slack of
``SLACK_SHARE`` of its shorter side: ground a reachable photo sees with that much to spare.

Why the slack: along an edge of ``Q`` slanted to the lattice the footprints of finitely many
points leave a saw-tooth of thin triangles short of the envelope ``Q + R``, so no finite set of
photos covers ``Q + R`` exactly; with the slack a finite cover exists (teeth shallower than the
slack need points about twice the slack apart along a 45-degree edge). A simulated target counts
as *seeable* when it lies in :func:`seeable_region` and in the searchable area; the coverage
planners must find every one.

:func:`cover_cell` adds photo points to one cell until their footprints cover the cell's seeable
part (greedy: each new point, among candidates from which a footprint meets what is still
uncovered, sees the most of it), at most ``MAX_PHOTOS`` per cell.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from lmpath.waypoints.lattice import _rotate, polygonal

#: Ground a photo must see with this share of the footprint's shorter side to spare at its edge
#: to count as seeable (0.29 m at 15 m, 0.77 m at 40 m, 1.74 m at 90 m with the default camera).
SLACK_SHARE = 0.02
#: Numerical tolerance on shares of a cell's area (a share this close to 1 counts as 1).
COVER_TOL = 1e-6
#: Extra photo points stop when less than this share of the cell's piece, seeable, is uncovered.
LEFT_TOL = 0.0
#: At most this many photo points per cell (the first included).
MAX_PHOTOS = 24
#: Candidates per axis on the grid over the region a new photo point may take.
GRID = 7
#: Uncovered parts of a cell looked at for each new photo point (the largest).
MAX_PARTS = 8
#: Uncovered area below which a polygon counts as covered (square metres, overlay noise).
AREA_EPS_M2 = 1e-4
#: Precision of the overlays (metres): snapping makes GEOS robust (:func:`intersection`).
GRID_M = 1e-6


def footprints(xy: np.ndarray, angle: float, footprint_m: tuple[float, float]) -> np.ndarray:
    """(n,) camera footprint rectangles at ``xy``: ``footprint_m = (across, along)`` the lines."""
    across, along = footprint_m
    half = np.array([along / 2, across / 2])
    uv = _rotate(np.asarray(xy, dtype=float).reshape(-1, 2), -angle)
    corners = np.stack([uv + half * s for s in ((-1, -1), (1, -1), (1, 1), (-1, 1))], axis=1)
    return shapely.polygons(_rotate(corners.reshape(-1, 2), angle).reshape(-1, 4, 2))


def box_sum(geom: BaseGeometry, angle: float, half_u: float, half_v: float) -> BaseGeometry:
    """The Minkowski sum of polygonal ``geom`` and the rectangle ``[-half_u, half_u] x
    [-half_v, half_v]`` turned by ``angle``: every point some rectangle centred in ``geom`` covers.

    Exact: a point of the sum outside ``geom`` lies in the sum of the rectangle with one of
    ``geom``'s edges (the segment from it back to its centre crosses the boundary), and the sum of
    a segment and a rectangle is the convex hull of the rectangle at the segment's two ends.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> g = box_sum(box(0, 0, 10, 4), 0.0, 2.0, 1.0)
    >>> g.bounds, round(g.area, 6)
    ((-2.0, -1.0, 12.0, 5.0), 84.0)
    """
    if geom.is_empty or (half_u <= 0 and half_v <= 0):
        return geom
    rings = [
        np.asarray(r.coords)
        for p in shapely.get_parts(geom)
        if isinstance(p, Polygon)
        for r in (p.exterior, *p.interiors)
    ]
    if not rings:
        return geom
    seg_a = np.vstack([r[:-1] for r in rings])
    seg_b = np.vstack([r[1:] for r in rings])
    corners = _rotate(
        np.array([[-half_u, -half_v], [half_u, -half_v], [half_u, half_v], [-half_u, half_v]]),
        angle,
    )
    pts = np.concatenate([seg_a[:, None] + corners, seg_b[:, None] + corners], axis=1)  # (n, 8, 2)
    hulls = shapely.convex_hull(
        shapely.multipoints(pts.reshape(-1, 2), indices=np.repeat(np.arange(len(pts)), 8))
    )
    return shapely.union_all(np.r_[hulls, [geom]])


def seeable_region(
    photo_region: BaseGeometry,
    angle: float,
    footprint_m: tuple[float, float],
    slack_m: float | None = None,
) -> BaseGeometry:
    """Ground seen, with ``slack_m`` to spare, by a photo from some point of ``photo_region``.

    Intersect it with the searchable area for the seeable part of that (module docstring).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> s = seeable_region(box(0, 0, 10, 10), 0.0, (20.0, 20.0), slack_m=0.5)
    >>> s.bounds
    (-9.5, -9.5, 19.5, 19.5)
    """
    across, along = footprint_m
    slack_m = SLACK_SHARE * min(across, along) if slack_m is None else slack_m
    if photo_region.is_empty:
        return Polygon()
    return box_sum(
        photo_region, angle, max(along / 2 - slack_m, 0.0), max(across / 2 - slack_m, 0.0)
    )


def cover_cell(
    target: BaseGeometry,
    first: np.ndarray | None,
    inner: BaseGeometry,
    angle: float,
    footprint_m: tuple[float, float],
    *,
    tol_m2: float = 0.0,
    max_photos: int | None = None,
) -> np.ndarray:
    """Photo points (k, 2) in ``inner``, ``first`` (if given) and then as few more as the greedy
    finds, whose footprints cover ``target`` (a cell's seeable part) but ``tol_m2`` of it (and
    ``COVER_TOL`` of it), at most ``max_photos`` (``MAX_PHOTOS``) in all.

    Each new point is the candidate whose footprint covers most of what is still uncovered, among
    the vertices, a grid and a point inside each part of the region from which a footprint meets
    the uncovered ground (``(uncovered + R) & inner``).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> pts = cover_cell(box(0, 0, 20, 10), np.array([5.0, 5.0]), box(0, 0, 20, 10), 0.0,
    ...                  (10.0, 10.0))
    >>> len(pts), bool(box(0, 0, 20, 10).difference(
    ...     shapely.union_all(footprints(pts, 0.0, (10.0, 10.0)))).area < 1e-9)
    (2, True)
    """
    across, along = footprint_m
    pts: list[np.ndarray] = []
    left = target
    total = target.area
    if first is not None:
        pts.append(np.asarray(first, dtype=float))
        left = difference(target, footprints(pts[0], angle, footprint_m)[0])
    cap = MAX_PHOTOS if max_photos is None else max_photos
    tol = max(tol_m2, COVER_TOL * total)
    while total > 0 and left.area > tol and len(pts) < cap:
        cand = _candidates(left, inner, angle, (along / 2, across / 2))
        if not len(cand):
            break
        fps = footprints(cand, angle, footprint_m)
        gain = shapely.area(intersection(fps, left))
        k = int(np.argmax(gain))
        if not gain[k] > AREA_EPS_M2:
            break
        pts.append(cand[k])
        left = difference(left, fps[k])
    return np.array(pts).reshape(-1, 2)


def intersection(a: object, b: object) -> Any:
    """Robust ``a & b`` of polygonal geometries, polygonal (snapped to ``GRID_M``: GEOS 3.14's
    overlay returned a whole polygon as its intersection with a footprint sharing a
    near-collinear edge with it)."""
    return polygonal(shapely.intersection(polygonal(a), polygonal(b), grid_size=GRID_M))


def difference(a: object, b: object) -> Any:
    """Robust ``a - b`` of polygonal geometries, polygonal (see :func:`intersection`)."""
    return polygonal(shapely.difference(polygonal(a), polygonal(b), grid_size=GRID_M))


def _candidates(
    left: BaseGeometry, inner: BaseGeometry, angle: float, half: tuple[float, float]
) -> np.ndarray:
    """Where a new photo point may go to see ``left``: for each of its largest parts, the points
    of ``inner`` whose footprint holds the whole part (a point inside and the corners of that set)
    or, where there are none, the vertices of and a grid over the points of ``inner`` whose
    footprint meets the part."""
    parts = sorted(
        (p for p in shapely.get_parts(left) if isinstance(p, Polygon) and p.area > 0),
        key=lambda p: -p.area,
    )[:MAX_PARTS]
    out: list[np.ndarray] = []
    hu, hv = half
    for part in parts:
        uv = _rotate(shapely.get_coordinates(part), -angle)
        (u0, v0), (u1, v1) = uv.min(axis=0), uv.max(axis=0)
        if u1 - u0 <= 2 * hu and v1 - v0 <= 2 * hv:
            rect = np.array(
                [[u1 - hu, v1 - hv], [u0 + hu, v1 - hv], [u0 + hu, v0 + hv], [u1 - hu, v0 + hv]]
            )
            full = intersection(Polygon(_rotate(rect, angle)), inner)
            if not full.is_empty and full.area > 0:
                out.append(_points_of(full, angle, 3))
                continue
        region = intersection(box_sum(part, angle, hu, hv), inner)
        if not region.is_empty:
            out.append(_points_of(region, angle, GRID))
    if not out:
        return np.empty((0, 2))
    cand = np.vstack(out)
    return np.unique(np.round(cand, 9), axis=0) if len(cand) else cand


def _points_of(region: BaseGeometry, angle: float, grid: int) -> np.ndarray:
    """Points of ``region``: its vertices, a ``grid`` x ``grid`` grid (lattice frame) and one
    inside each part."""
    polys = [p for p in shapely.get_parts(region) if isinstance(p, Polygon) and p.area > 0]
    if not polys:
        return np.empty((0, 2))
    verts = shapely.get_coordinates(np.array(polys, dtype=object))
    inside = np.array([[q.x, q.y] for q in (p.point_on_surface() for p in polys)])
    uv = _rotate(verts, -angle)
    (u0, v0), (u1, v1) = uv.min(axis=0), uv.max(axis=0)
    gu, gv = np.meshgrid(np.linspace(u0, u1, grid), np.linspace(v0, v1, grid))
    gxy = _rotate(np.column_stack([gu.ravel(), gv.ravel()]), angle)
    cand = np.vstack([verts, gxy, inside])
    ok = np.asarray(shapely.distance(region, shapely.points(cand))) <= 1e-7
    return cand[ok]


def covered_area(
    target: BaseGeometry, photos_xy: np.ndarray, angle: float, footprint_m: tuple[float, float]
) -> float:
    """Area of ``target`` the footprints at ``photos_xy`` cover together."""
    if not len(photos_xy) or target.is_empty:
        return 0.0
    fps = footprints(np.asarray(photos_xy, dtype=float).reshape(-1, 2), angle, footprint_m)
    return float(shapely.area(intersection(target, shapely.union_all(fps, grid_size=GRID_M))))


def cover_times(
    ground: np.ndarray,
    photos_xy: np.ndarray,
    times: np.ndarray,
    angle: float,
    footprint_m: tuple[float, float],
) -> np.ndarray:
    """(n,) first time the photos taken so far cover each polygon of ``ground`` together (up to
    ``COVER_TOL`` of its area or ``AREA_EPS_M2``), ``inf`` if they never do.

    ``photos_xy`` (k, 2) are taken at ``times`` (k,). Empty ground is never covered.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> g = np.array([box(0, 0, 10, 10), box(30, 0, 40, 10)], dtype=object)
    >>> cover_times(g, np.array([[0.0, 5], [10, 5]]), np.array([1.0, 2.0]), 0.0, (10.0, 10.0))
    array([ 2., inf])
    """
    n = len(ground)
    visit = np.full(n, np.inf)
    if not n or not len(photos_xy):
        return visit
    fps = footprints(photos_xy, angle, footprint_m)
    wi, pj = shapely.STRtree(fps).query(ground, predicate="intersects")
    order = np.lexsort((np.asarray(times)[pj], wi))
    wi, pj = wi[order], pj[order]
    start = np.searchsorted(wi, np.arange(n))
    count = np.bincount(wi, minlength=n)
    area0 = shapely.area(ground)
    tol = np.maximum(COVER_TOL * area0, AREA_EPS_M2)
    rem = np.array(ground, dtype=object)
    open_ = np.ones(n, dtype=bool)
    for r in range(int(count.max()) if len(count) else 0):
        act = np.flatnonzero(open_ & (count > r))
        if not len(act):
            break
        j = pj[start[act] + r]
        rem[act] = difference(rem[act], fps[j])
        done = shapely.area(rem[act]) <= tol[act]
        visit[act[done]] = np.asarray(times)[j[done]]
        open_[act[done]] = False
    return visit
