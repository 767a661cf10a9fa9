"""The waypoint lattice: one photo point per footprint-sized cell, over the whole searchable area.

The lattice is aligned with the long axis of the area's minimum rotated rectangle (fewest, longest
lines) and centred on it, so the outer cells overhang the fence evenly. Every cell that holds a
part of the searchable area keeps a waypoint, so no strip along the fence edge is left unseen. A
cell whose centre falls outside the area (beyond the fence, or inside a no-fly zone) moves its
waypoint to the nearest point of its own piece of the area, pulled a little inside so the photo
point itself is flyable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import nearest_points

from lmpath.errors import GeometryError

#: Cells holding less than this share of a full cell's area are dropped (their mass goes to neighbours).
MIN_CELL_SHARE = 0.005
#: How far inside its piece of the area a moved waypoint is placed (metres).
INSET_M = 1.0
#: A lattice larger than this is refused (raise the altitude or split the area).
MAX_WAYPOINTS = 20000


def lattice_angle(area: BaseGeometry) -> float:
    """Angle (radians, from the x axis) of the long side of the area's minimum rotated rectangle."""
    rect = shapely.minimum_rotated_rectangle(area)
    coords = np.asarray(rect.exterior.coords)[:4]
    edges = np.diff(np.vstack([coords, coords[:1]]), axis=0)
    longest = edges[np.argmax(np.hypot(edges[:, 0], edges[:, 1]))]
    return math.atan2(longest[1], longest[0])


def _rotate(xy: np.ndarray, angle: float) -> np.ndarray:
    """Rotate points (n, 2) by ``angle`` radians counter-clockwise about the origin."""
    c, s = math.cos(angle), math.sin(angle)
    return xy @ np.array([[c, s], [-s, c]])


def polygonal(g: Any) -> Any:
    """``g`` (a geometry or an array of them) with the points and lines of any geometry
    collection left out.

    Examples
    --------
    >>> from shapely.geometry import GeometryCollection, LineString, box
    >>> polygonal(GeometryCollection([box(0, 0, 1, 1), LineString([(2, 2), (3, 3)])])).area
    1.0
    """
    arr = np.asarray(g, dtype=object)
    if not arr.size:
        return g
    mixed = np.flatnonzero(shapely.get_type_id(arr.ravel()) == 7)
    if not len(mixed):
        return g
    flat = arr.ravel().copy()
    for i in mixed:
        polys = [p for p in shapely.get_parts(flat[i]) if shapely.get_type_id(p) in (3, 6)]
        flat[i] = shapely.union_all(polys) if polys else Polygon()
    if arr.ndim == 0:
        return flat[0]
    return flat.reshape(arr.shape)


@dataclass(frozen=True, eq=False)
class LatticeCells:
    """The lattice's cells that hold a part of the searchable area.

    Attributes
    ----------
    centres
        (n, 2) cell centres in the local frame.
    pieces
        (n,) shapely polygons: each cell intersected with the searchable area (the *cell* whose
        probability mass a waypoint carries).
    index
        (n, 2) integer (column along, row across) of each cell in the full lattice grid.
    shape
        (rows, columns) of the full grid, kept cells or not.
    origin_uv
        (u, v) of the grid's lower-left corner in the rotated frame.
    angle, along_m, across_m
        Direction of the lines (radians) and the cell size along / across them.
    owner
        (rows * columns,) the kept cell each grid cell's ground belongs to (itself where kept, the
        nearest kept cell for a grid cell too small to keep), -1 where the grid holds no kept cell.
    """

    centres: np.ndarray
    pieces: np.ndarray
    index: np.ndarray
    shape: tuple[int, int]
    origin_uv: tuple[float, float]
    angle: float
    along_m: float
    across_m: float
    owner: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))

    def __len__(self) -> int:
        return len(self.centres)

    def to_uv(self, xy: np.ndarray) -> np.ndarray:
        """Points (n, 2) in the lattice frame (u along the lines)."""
        return _rotate(np.asarray(xy, dtype=float).reshape(-1, 2), -self.angle)

    def grid_cell(self, xy: np.ndarray) -> np.ndarray:
        """(n,) flat grid index (row * columns + column) of the cell holding each point, -1 off
        the grid."""
        uv = self.to_uv(xy)
        col = np.floor((uv[:, 0] - self.origin_uv[0]) / self.along_m).astype(np.int64)
        row = np.floor((uv[:, 1] - self.origin_uv[1]) / self.across_m).astype(np.int64)
        rows, cols = self.shape
        ok = (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
        return np.where(ok, row * cols + col, -1)


def lattice_cells(
    area: BaseGeometry, *, along_m: float, across_m: float, angle: float | None = None
) -> LatticeCells:
    """The cells ``along_m`` x ``across_m`` of the lattice over ``area`` that hold part of it.

    Cells holding less than ``MIN_CELL_SHARE`` of a full cell are not kept: their ground joins the
    piece of the nearest kept cell (``owner``), which then photographs it. See
    :func:`waypoint_lattice`.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> cells = lattice_cells(box(0, 0, 100, 40), along_m=20, across_m=20, angle=0.0)
    >>> len(cells), cells.shape, float(cells.pieces[0].area)
    (10, (2, 5), 400.0)
    """
    if along_m <= 0 or across_m <= 0:
        raise GeometryError(f"lattice spacing must be positive, got {along_m} x {across_m}")
    if area.is_empty:
        raise GeometryError("the searchable area is empty")
    theta = lattice_angle(area) if angle is None else angle
    # Work in a frame where the lines run along u; rotate back at the end.
    ring = _rotate(np.asarray(shapely.get_coordinates(area)), -theta)
    u0, v0 = ring.min(axis=0)
    u1, v1 = ring.max(axis=0)
    nu = max(1, math.ceil((u1 - u0) / along_m - 1e-9))
    nv = max(1, math.ceil((v1 - v0) / across_m - 1e-9))
    if nu * nv > 4 * MAX_WAYPOINTS:
        raise GeometryError(
            f"the lattice would have ~{nu * nv} cells: raise the altitude or split the area"
        )
    gu = u0 - (nu * along_m - (u1 - u0)) / 2
    gv = v0 - (nv * across_m - (v1 - v0)) / 2
    uc = gu + along_m * (np.arange(nu) + 0.5)
    vc = gv + across_m * (np.arange(nv) + 0.5)
    # Boustrophedon order of cells (row by row) keeps the output stable and readable.
    uu, vv = np.meshgrid(uc, vc)
    ii, jj = np.meshgrid(np.arange(nu), np.arange(nv))
    centres_uv = np.column_stack([uu.ravel(), vv.ravel()])
    centres = _rotate(centres_uv, theta)
    half = np.array([along_m / 2, across_m / 2])
    corners_uv = np.stack(
        [centres_uv + half * s for s in ((-1, -1), (1, -1), (1, 1), (-1, 1))], axis=1
    )
    cells = shapely.polygons(_rotate(corners_uv.reshape(-1, 2), theta).reshape(-1, 4, 2))
    shapely.prepare(area)
    pieces = polygonal(shapely.intersection(cells, area))
    keep = shapely.area(pieces) >= MIN_CELL_SHARE * along_m * across_m
    if keep.sum() > MAX_WAYPOINTS:
        raise GeometryError(f"{keep.sum()} waypoints: raise the altitude or split the area")
    kept = np.flatnonzero(keep)
    owner = np.full(nu * nv, -1, dtype=np.int64)
    if len(kept):
        owner = cKDTree(centres_uv[kept]).query(centres_uv)[1].astype(np.int64)
        owner[kept] = np.arange(len(kept))
    kept_pieces = pieces[keep]
    tiny = np.flatnonzero(~keep & ~shapely.is_empty(pieces) & (shapely.area(pieces) > 0))
    if len(kept) and len(tiny):
        for c in np.unique(owner[tiny]):
            extra = pieces[tiny[owner[tiny] == c]]
            kept_pieces[c] = shapely.union_all(np.r_[extra, [kept_pieces[c]]])
    return LatticeCells(
        centres=centres[keep],
        pieces=kept_pieces,
        index=np.column_stack([ii.ravel(), jj.ravel()])[keep],
        shape=(nv, nu),
        origin_uv=(float(gu), float(gv)),
        angle=float(theta),
        along_m=float(along_m),
        across_m=float(across_m),
        owner=owner,
    )


def waypoint_lattice(
    area: BaseGeometry, *, along_m: float, across_m: float, angle: float | None = None
) -> np.ndarray:
    """Waypoints (n, 2) covering ``area`` with cells ``along_m`` x ``across_m``.

    Each cell's point is its centre, or, where the centre falls outside the area, the nearest
    point of the cell's piece of the area (``INSET_M`` inside it). This ignores the safety margin
    and reachability: :func:`lmpath.waypoints.placement.place_photo_points` places flyable points.

    Parameters
    ----------
    area
        The searchable area (fence minus no-fly zones) in a metric frame.
    along_m
        Spacing along the lattice lines (the camera's trigger distance).
    across_m
        Spacing between lines (the camera's line spacing).
    angle
        Direction of the lines in radians; by default the area's long axis.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> pts = waypoint_lattice(box(0, 0, 100, 40), along_m=20, across_m=20, angle=0.0)
    >>> len(pts), float(pts[:, 0].min()), float(pts[:, 1].min())
    (10, 10.0, 10.0)
    """
    cells = lattice_cells(area, along_m=along_m, across_m=across_m, angle=angle)
    centres, pieces = cells.centres, cells.pieces
    points = shapely.points(centres)
    inside = shapely.contains_xy(area, centres[:, 0], centres[:, 1])
    out = centres.copy()
    for i in np.nonzero(~inside)[0]:
        out[i] = _pull_inside(pieces[i], points[i])
    return out


def _pull_inside(piece: BaseGeometry, centre: BaseGeometry) -> np.ndarray:
    """The point of ``piece`` nearest ``centre``, moved INSET_M inside it (or any interior point of
    a sliver thinner than that)."""
    inner = piece.buffer(-INSET_M)
    if inner.is_empty:
        inside = piece.point_on_surface()
        return np.array([inside.x, inside.y])
    _, near = nearest_points(centre, inner)
    return np.array([near.x, near.y])
