from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
import shapely.affinity
from shapely.geometry import Point, Polygon, box

from lmpath.errors import GeometryError
from lmpath.waypoints.lattice import lattice_angle, waypoint_lattice


def _covered(
    area: shapely.Geometry, pts: np.ndarray, along: float, across: float, angle: float
) -> float:
    """Share of ``area`` inside the union of the waypoints' footprints."""
    c, s = math.cos(angle), math.sin(angle)
    foot = []
    for x, y in pts:
        corners = [
            (-along / 2, -across / 2),
            (along / 2, -across / 2),
            (along / 2, across / 2),
            (-along / 2, across / 2),
        ]
        foot.append(Polygon([(x + c * u - s * v, y + s * u + c * v) for u, v in corners]))
    return shapely.union_all(foot).intersection(area).area / area.area


def test_rectangle_exact_count_and_spacing() -> None:
    pts = waypoint_lattice(box(0, 0, 200, 90), along_m=40, across_m=30, angle=0.0)
    assert len(pts) == 5 * 3
    assert sorted(set(np.round(pts[:, 0], 6))) == [20, 60, 100, 140, 180]


def test_orientation_follows_long_axis() -> None:
    rot = shapely.affinity.rotate(box(0, 0, 400, 60), 30, origin=(0, 0))
    assert math.degrees(lattice_angle(rot)) % 180 == pytest.approx(30, abs=1e-6)
    pts = waypoint_lattice(rot, along_m=40, across_m=30)
    assert len(pts) <= 10 * 2 + 4  # aligned: ~20 cells, an axis-aligned grid would need far more


def test_no_uncovered_edge_strip_and_nothing_in_no_fly() -> None:
    fence = Polygon([(0, 0), (330, 0), (330, 170), (150, 260), (0, 200)])
    nofly = Point(160, 110).buffer(45)
    area = fence.difference(nofly)
    along, across = 36.0, 27.0
    angle = lattice_angle(area)
    pts = waypoint_lattice(area, along_m=along, across_m=across)
    assert shapely.contains_xy(area, pts[:, 0], pts[:, 1]).all()
    assert not shapely.contains_xy(nofly, pts[:, 0], pts[:, 1]).any()
    assert _covered(area, pts, along, across, angle) > 0.995


def test_errors() -> None:
    with pytest.raises(GeometryError, match="spacing"):
        waypoint_lattice(box(0, 0, 10, 10), along_m=0, across_m=5)
    with pytest.raises(GeometryError, match="empty"):
        waypoint_lattice(Polygon(), along_m=5, across_m=5)
    with pytest.raises(GeometryError, match="altitude"):
        waypoint_lattice(box(0, 0, 1e5, 1e5), along_m=1, across_m=1)


def test_sliver_cell_keeps_its_waypoint_strictly_inside() -> None:
    # The middle cell keeps only a 0.8 m strip below a no-fly box: thinner than the 1 m inset.
    area = box(0, 0, 60, 60).difference(box(20, 20.8, 40, 60))
    pts = waypoint_lattice(area, along_m=20, across_m=20, angle=0.0)
    assert shapely.contains_xy(area, pts[:, 0], pts[:, 1]).all()
    assert ((pts[:, 1] > 20) & (pts[:, 1] < 20.8) & (abs(pts[:, 0] - 30) < 10)).sum() == 1
