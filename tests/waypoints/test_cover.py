from __future__ import annotations

import math

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Point, Polygon, box

from lmpath.waypoints.cover import (
    box_sum,
    cover_cell,
    cover_times,
    footprints,
    intersection,
    seeable_region,
)


def _region() -> Polygon:
    """An L with a hole and a round bite, turned by 20 degrees: slanted and curved edges."""
    ell = Polygon([(0, 0), (80, 0), (80, 30), (30, 30), (30, 70), (0, 70)])
    ell = ell.difference(box(8, 8, 18, 18)).difference(Point(80, 0).buffer(12))
    return affinity.rotate(ell, 20, origin=(0, 0))


def test_box_sum_is_the_union_of_every_footprint_centred_in_the_region() -> None:
    region, angle, fp = _region(), math.radians(35), (14.0, 9.0)
    out = box_sum(region, angle, fp[1] / 2, fp[0] / 2)
    # centres densely along the boundary and inside: their footprints all lie in the sum ...
    ring = region.boundary
    along = [ring.interpolate(t, normalized=True) for t in np.linspace(0, 1, 4000)]
    xy = np.array([[p.x, p.y] for p in along])
    x0, y0, x1, y1 = region.bounds
    grid = np.stack(np.meshgrid(np.linspace(x0, x1, 60), np.linspace(y0, y1, 60)), -1)
    grid = grid.reshape(-1, 2)
    grid = grid[shapely.contains_xy(region, grid[:, 0], grid[:, 1])]
    fps = footprints(np.vstack([xy, grid]), angle, fp)
    union = shapely.union_all(fps)
    assert union.difference(out.buffer(1e-6)).area < 1e-6
    # ... and they fill it but for the saw-tooth left between neighbouring boundary centres
    assert out.difference(union).area < 1e-3 * out.area


def test_seeable_region_keeps_the_slack_inside_the_footprints() -> None:
    region, angle, fp = _region(), math.radians(35), (14.0, 9.0)
    full = seeable_region(region, angle, fp, slack_m=0.0)
    slack = seeable_region(region, angle, fp, slack_m=1.0)
    assert slack.difference(full).area < 1e-6
    # 1 m of slack on every side of a footprint: the sum loses a band of 1 m (edges along the
    # footprint's sides) to sqrt(2) m (at 45 degrees to them) along its boundary
    band = full.difference(slack).area / full.boundary.length
    assert 0.95 < band < math.sqrt(2)


def test_cover_cell_covers_what_reachable_photos_can_see() -> None:
    # a 20 x 20 cell, photo points only on a strip slanted 25 degrees below it: a footprint from
    # one point sees a corner of the cell; more points see all that the strip can see
    angle, fp = 0.0, (20.0, 20.0)
    cell = box(0, 0, 20, 20)
    inner = affinity.rotate(box(-30, -12, 60, -4), 25, origin=(0, 0))
    target = intersection(cell, seeable_region(inner, angle, fp))
    assert 0 < target.area < cell.area
    first = np.array(shapely.ops.nearest_points(inner, cell)[0].coords[0])
    pts = cover_cell(target, first, inner, angle, fp)
    assert len(pts) > 1 and np.allclose(pts[0], first)
    assert shapely.contains_xy(inner.buffer(1e-6), pts[:, 0], pts[:, 1]).all()
    left = target.difference(shapely.union_all(footprints(pts, angle, fp)))
    assert left.area <= 1e-4 * target.area  # teeth of a few cm2 along the slanted edge
    # the first point alone leaves much of it
    assert target.difference(footprints(first, angle, fp)[0]).area > 0.1 * target.area


def test_cover_times_wait_for_the_photo_that_completes_the_ground() -> None:
    ground = np.array([box(0, 0, 20, 10), box(0, 0, 5, 5)], dtype=object)
    photos = np.array([[5.0, 5.0], [15.0, 5.0], [5.0, 5.0]])
    t = cover_times(ground, photos, np.array([3.0, 7.0, 9.0]), 0.0, (10.0, 10.0))
    assert t.tolist() == [7.0, 3.0]


def test_overlays_are_robust_to_a_footprint_sharing_a_near_collinear_edge() -> None:
    # found on a generated fence: GEOS 3.14.1 returned the whole piece as the intersection of
    # these two polygons, which only touch along a near-collinear edge (no area in common)
    piece = Polygon(
        [
            (-7.702846103158525, 33.10278260702326),
            (7.263656136748763, 48.88461744023736),
            (11.661084641180867, 44.714372075426915),
            (1.8069547954573972, 24.084283937231948),
        ]
    )
    fp = Polygon(
        [
            (3.522030576771941, 44.93915873193384),
            (-6.983765631848594, 54.90219687990731),
            (-21.95026787175588, 39.1203620466932),
            (-11.444471663135348, 29.157323898719728),
        ]
    )
    assert intersection(fp, piece).area < 1e-6
