"""Photo points where the drone can be: one per lattice cell, inside the reachable region.

A cell is the lattice cell's piece of the searchable area (:class:`LatticeCells`). Its photo point
is its centre when the centre lies in the *reachable region* (inside the fence shrunk by the
safety margin, outside every no-fly zone grown by it, in a part connected to the launch; the
planning stage computes it, see ``TravelGraph.reachable_region``). Otherwise the point moves: among
candidates in the reachable region (a 9 x 9 grid over the cell grown by half a footprint, plus the
region's points nearest the cell's centre and nearest its piece) it takes the one whose camera
footprint covers the largest share of the piece, the nearest to the centre on a tie.

A moved point's footprint (or a centre's, where the piece holds slivers of grid cells too small to
keep) may see only part of the piece: the cell then gets *extra photo points*
(:func:`lmpath.waypoints.cover.cover_cell`) until the footprints together cover the piece's
seeable part (what some reachable photo sees, :func:`lmpath.waypoints.cover.seeable_region`). Each
photo point carries the ground it sees first (``photo_ground``): the pieces' covered parts, split
without overlap. A cell no reachable point sees any of is *unreachable*: it gets no photo point;
its mass, and the mass of the unseen part of the other cells, is reported as lost rather than
planned for.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry
from shapely.ops import nearest_points

from lmpath.waypoints import cover
from lmpath.waypoints.cover import (
    COVER_TOL,
    cover_cell,
    difference,
    footprints,
    intersection,
    seeable_region,
)
from lmpath.waypoints.lattice import LatticeCells, _rotate

__all__ = ["Placement", "footprints", "place_photo_points"]

#: How far inside the reachable region a moved photo point is placed (metres).
INSET_M = 0.25
#: Candidates per axis on the grid over a cell whose centre cannot be flown to.
GRID = 9
#: A photo point must see at least this share of its cell's piece (else the cell is unreachable).
MIN_SEEN_SHARE = 1e-6


@dataclass(frozen=True, eq=False)
class Placement:
    """Where each cell is photographed from.

    Attributes
    ----------
    xy
        (n, 2) photo points; NaN rows for unreachable cells.
    reachable
        (n,) True where the cell has a photo point.
    moved
        (n,) True where the photo point is not the cell centre.
    seen_share
        (n,) share of the cell's piece inside the first photo's footprint (0 for unreachable
        cells).
    photo_xy, photo_cell, photo_ground
        Every photo point (k, 2), the cell it belongs to (k,) and the ground of that cell it sees
        first (k,) polygons; a cell's points come together, its first point first.
    covered_share
        (n,) share of the cell's piece its photos cover together.
    whole
        (n,) True where one photo covers the whole piece (that photo's ground is the piece).
    seeable
        The seeable region (``None`` where no photo needed it: every photo covers its piece).
    """

    xy: np.ndarray
    reachable: np.ndarray
    moved: np.ndarray
    seen_share: np.ndarray
    photo_xy: np.ndarray
    photo_cell: np.ndarray
    photo_ground: np.ndarray
    covered_share: np.ndarray
    whole: np.ndarray
    seeable: BaseGeometry | None = None


def place_photo_points(
    cells: LatticeCells, reach: BaseGeometry, footprint_m: tuple[float, float]
) -> Placement:
    """Photo points for ``cells`` inside ``reach`` (see the module docstring).

    Parameters
    ----------
    cells
        The lattice cells with their searchable pieces.
    reach
        The reachable region in the same frame (may be empty).
    footprint_m
        (across, along) size of one photo on the ground.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> from lmpath.waypoints.lattice import lattice_cells
    >>> cells = lattice_cells(box(0, 0, 40, 20), along_m=20, across_m=20, angle=0.0)
    >>> pl = place_photo_points(cells, box(0, 0, 25, 20), (20.0, 20.0))
    >>> pl.moved.tolist(), pl.xy[1].round(2).tolist(), pl.seen_share.round(2).tolist()
    ([False, True], [24.75, 10.0], [1.0, 0.74])
    """
    n = len(cells)
    xy = np.full((n, 2), np.nan)
    seen = np.zeros(n)
    moved = np.zeros(n, dtype=bool)
    inner = reach.buffer(-INSET_M) if not reach.is_empty else reach
    if inner.is_empty:
        inner = reach
    if n == 0 or inner.is_empty:
        return _assemble(cells, xy, moved, seen, [], None, footprint_m)
    shapely.prepare(inner)
    c = cells.centres
    at_centre = shapely.contains_xy(inner, c[:, 0], c[:, 1])
    xy[at_centre] = c[at_centre]
    areas = shapely.area(cells.pieces)
    shares = shapely.area(
        intersection(footprints(c[at_centre], cells.angle, footprint_m), cells.pieces[at_centre])
    )
    seen[at_centre] = shares / areas[at_centre]
    for i in np.flatnonzero(~at_centre):
        best = _best_point(cells, int(i), inner, footprint_m, float(areas[i]))
        if best is not None:
            xy[i], seen[i] = best
            moved[i] = True
    reachable = seen >= MIN_SEEN_SHARE
    xy[~reachable] = np.nan
    moved &= reachable
    seen[~reachable] = 0.0
    # cells a photo does not cover: more photo points, up to the seeable part of the piece
    partial = np.flatnonzero(~(seen >= 1.0 - COVER_TOL))
    near = [i for i in partial if inner.distance(cells.pieces[i]) <= _reach_of(footprint_m)]
    seeable = seeable_region(inner, cells.angle, footprint_m) if near else None
    extra: list[tuple[int, np.ndarray]] = []
    for i in near:
        target = intersection(cells.pieces[i], seeable)
        if target.area <= COVER_TOL * areas[i] and not reachable[i]:
            continue
        first = xy[i] if reachable[i] else None
        pts = cover_cell(
            target, first, inner, cells.angle, footprint_m, tol_m2=cover.LEFT_TOL * areas[i]
        )
        if len(pts) and not reachable[i]:  # a cell the first search missed
            xy[i], moved[i] = pts[0], True
            seen[i] = float(
                shapely.area(
                    intersection(footprints(pts[0], cells.angle, footprint_m)[0], cells.pieces[i])
                )
                / areas[i]
            )
            reachable[i] = seen[i] >= MIN_SEEN_SHARE
        if reachable[i]:
            extra.append((int(i), pts[1:]))
    return _assemble(cells, xy, moved, seen, extra, seeable, footprint_m)


def _reach_of(footprint_m: tuple[float, float]) -> float:
    """Farthest a footprint's edge lies from its centre."""
    return float(np.hypot(*footprint_m)) / 2


def _assemble(
    cells: LatticeCells,
    xy: np.ndarray,
    moved: np.ndarray,
    seen: np.ndarray,
    extra: list[tuple[int, np.ndarray]],
    seeable: BaseGeometry | None,
    footprint_m: tuple[float, float],
) -> Placement:
    """Photo points by cell (first point first) and the ground each sees first."""
    n = len(cells)
    reachable = np.isfinite(xy[:, 0]) if n else np.zeros(0, bool)
    more = dict(extra)
    pxy: list[np.ndarray] = []
    pcell: list[int] = []
    ground: list[BaseGeometry] = []
    covered = np.zeros(n)
    whole = np.zeros(n, dtype=bool)
    for i in np.flatnonzero(reachable):
        pts = np.vstack([xy[i][None], more.get(int(i), np.empty((0, 2)))])
        piece = cells.pieces[i]
        if len(pts) == 1 and seen[i] >= 1.0 - COVER_TOL:
            parts = [piece]
            whole[i] = True
        else:
            parts = []
            rest = piece
            for f in footprints(pts, cells.angle, footprint_m):
                parts.append(intersection(rest, f))
                rest = difference(rest, f)
        for q, g in zip(pts, parts, strict=True):
            pxy.append(q)
            pcell.append(int(i))
            ground.append(g)
        covered[i] = min(1.0, float(sum(g.area for g in parts)) / piece.area)
    return Placement(
        xy=xy,
        reachable=reachable,
        moved=moved & reachable,
        seen_share=np.where(reachable, seen, 0.0),
        photo_xy=np.array(pxy).reshape(-1, 2),
        photo_cell=np.array(pcell, dtype=np.int64),
        photo_ground=np.array(ground, dtype=object),
        covered_share=covered,
        whole=whole,
        seeable=seeable,
    )


def _best_point(
    cells: LatticeCells,
    i: int,
    inner: BaseGeometry,
    footprint_m: tuple[float, float],
    piece_area: float,
) -> tuple[np.ndarray, float] | None:
    """The candidate whose footprint sees most of cell ``i``'s piece, and that share."""
    piece = cells.pieces[i]
    centre = cells.centres[i]
    across, along = footprint_m
    reach_u = (cells.along_m + along) / 2
    reach_v = (cells.across_m + across) / 2
    if inner.distance(piece) > float(np.hypot(along, across)) / 2:
        return None
    gu = np.linspace(-reach_u, reach_u, GRID)
    gv = np.linspace(-reach_v, reach_v, GRID)
    uu, vv = np.meshgrid(gu, gv)
    cand = centre + _rotate(np.column_stack([uu.ravel(), vv.ravel()]), cells.angle)
    extra = [nearest_points(inner, shapely.Point(centre))[0]]
    extra.append(nearest_points(inner, piece)[0])
    cand = np.vstack([cand, [[p.x, p.y] for p in extra]])
    cand = cand[shapely.contains_xy(inner, cand[:, 0], cand[:, 1]) | _on(inner, cand)]
    if not len(cand):
        return None
    share = (
        shapely.area(intersection(footprints(cand, cells.angle, footprint_m), piece)) / piece_area
    )
    d = np.hypot(*(cand - centre).T)
    k = int(np.lexsort((d, -np.round(share, 9)))[0])
    return cand[k], float(share[k])


def _on(geom: BaseGeometry, xy: np.ndarray) -> np.ndarray:
    """True for points on ``geom`` or within a millimetre of it (nearest points on its edge)."""
    return np.asarray(shapely.distance(geom, shapely.points(xy))) <= 1e-3
