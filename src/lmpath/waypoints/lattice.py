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

import numpy as np
import shapely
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


def waypoint_lattice(
    area: BaseGeometry, *, along_m: float, across_m: float, angle: float | None = None
) -> np.ndarray:
    """Waypoints (n, 2) covering ``area`` with cells ``along_m`` x ``across_m``.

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
    uc = u0 - (nu * along_m - (u1 - u0)) / 2 + along_m * (np.arange(nu) + 0.5)
    vc = v0 - (nv * across_m - (v1 - v0)) / 2 + across_m * (np.arange(nv) + 0.5)
    # Boustrophedon order of cells (row by row) keeps the output stable and readable.
    uu, vv = np.meshgrid(uc, vc)
    centres_uv = np.column_stack([uu.ravel(), vv.ravel()])
    centres = _rotate(centres_uv, theta)
    half = np.array([along_m / 2, across_m / 2])
    corners_uv = np.stack(
        [centres_uv + half * s for s in ((-1, -1), (1, -1), (1, 1), (-1, 1))], axis=1
    )
    cells = shapely.polygons(_rotate(corners_uv.reshape(-1, 2), theta).reshape(-1, 4, 2))
    shapely.prepare(area)
    pieces = shapely.intersection(cells, area)
    keep = shapely.area(pieces) >= MIN_CELL_SHARE * along_m * across_m
    centres, pieces = centres[keep], pieces[keep]
    if len(centres) > MAX_WAYPOINTS:
        raise GeometryError(f"{len(centres)} waypoints: raise the altitude or split the area")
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
