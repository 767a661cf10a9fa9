"""Photo points where the drone can be: one per lattice cell, inside the reachable region.

A cell is the lattice cell's piece of the searchable area (:class:`LatticeCells`). Its photo point
is its centre when the centre lies in the *reachable region* (inside the fence shrunk by the
safety margin, outside every no-fly zone grown by it, in a part connected to the launch; the
planning stage computes it, see ``TravelGraph.reachable_region``). Otherwise the point moves: among
candidates in the reachable region (a 9 x 9 grid over the cell grown by half a footprint, plus the
region's points nearest the cell's centre and nearest its piece) it takes the one whose camera
footprint covers the largest share of the piece, the nearest to the centre on a tie. A cell no
candidate sees any of is *unreachable*: it gets no photo point, and its probability mass is
reported as lost rather than planned for.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry
from shapely.ops import nearest_points

from lmpath.waypoints.lattice import LatticeCells, _rotate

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
        (n,) share of the cell's piece inside the photo's footprint (0 for unreachable cells).
    """

    xy: np.ndarray
    reachable: np.ndarray
    moved: np.ndarray
    seen_share: np.ndarray


def footprints(xy: np.ndarray, angle: float, footprint_m: tuple[float, float]) -> np.ndarray:
    """(n,) camera footprint rectangles at ``xy``: ``footprint_m = (across, along)`` the lines."""
    across, along = footprint_m
    half = np.array([along / 2, across / 2])
    uv = _rotate(np.asarray(xy, dtype=float).reshape(-1, 2), -angle)
    corners = np.stack([uv + half * s for s in ((-1, -1), (1, -1), (1, 1), (-1, 1))], axis=1)
    return shapely.polygons(_rotate(corners.reshape(-1, 2), angle).reshape(-1, 4, 2))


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
        return Placement(xy, np.zeros(n, bool), moved, seen)
    shapely.prepare(inner)
    c = cells.centres
    at_centre = shapely.contains_xy(inner, c[:, 0], c[:, 1])
    xy[at_centre] = c[at_centre]
    areas = shapely.area(cells.pieces)
    shares = shapely.area(
        shapely.intersection(
            footprints(c[at_centre], cells.angle, footprint_m), cells.pieces[at_centre]
        )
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
    return Placement(xy, reachable, moved, seen)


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
        shapely.area(shapely.intersection(footprints(cand, cells.angle, footprint_m), piece))
        / piece_area
    )
    d = np.hypot(*(cand - centre).T)
    k = int(np.lexsort((d, -np.round(share, 9)))[0])
    return cand[k], float(share[k])


def _on(geom: BaseGeometry, xy: np.ndarray) -> np.ndarray:
    """True for points on ``geom`` or within a millimetre of it (nearest points on its edge)."""
    return np.asarray(shapely.distance(geom, shapely.points(xy))) <= 1e-3
