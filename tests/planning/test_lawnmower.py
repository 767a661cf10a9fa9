from __future__ import annotations

import numpy as np
from shapely.geometry import box

from lmpath.params import PlannerParams
from lmpath.planning import build_problem, check_route
from lmpath.planning.lawnmower import lawnmower_route

from .conftest import grid_waypoints, make_area


def test_lines_run_along_the_long_side_and_photos_cover_every_waypoint() -> None:
    area = make_area(box(0, 0, 400, 80), (), (0.0, 0.0))
    wp = grid_waypoints(area, 20.0)
    pr = build_problem(
        wp,
        area,
        PlannerParams(safety_margin_m=2.0),
        speed_m_s=10.0,
        line_spacing_m=40.0,
        footprint_m=(40.0, 40.0),
    )
    route = lawnmower_route(pr)
    check_route(route, pr)
    photos = route.path_xy[route.path_is_waypoint]
    assert len(np.unique(np.round(photos[:, 1]))) == 2  # two east-west lines
    assert np.isfinite(route.visit_times_s).all()
    # photos are at most one footprint apart along each line
    for y in np.unique(np.round(photos[:, 1])):
        xs = np.sort(photos[np.round(photos[:, 1]) == y, 0])
        assert np.diff(xs).max() <= 40.0 + 1e-9


def test_slanted_fence_and_no_fly_ring_are_still_photographed() -> None:
    # A parallelogram fence (slanted ends) with a no-fly circle: the lines alone leave corners and
    # the ring round the circle unseen; the clean-up pass must photograph every lattice waypoint.
    from shapely.geometry import Point, Polygon

    from lmpath.waypoints.lattice import waypoint_lattice

    fence = Polygon([(0, 0), (400, 0), (560, 240), (160, 240)])
    area = make_area(fence, (Point(280, 120).buffer(45),), (20.0, 10.0))
    xy = waypoint_lattice(area.area, along_m=40.0, across_m=50.0)
    from lmpath.types import Waypoints

    wp = Waypoints(xy, np.full(len(xy), 1 / len(xy)), area.frame.crs)
    pr = build_problem(
        wp,
        area,
        PlannerParams(safety_margin_m=5.0),
        speed_m_s=10.0,
        line_spacing_m=50.0,
        footprint_m=(50.0, 40.0),
    )
    route = lawnmower_route(pr)
    check_route(route, pr)
    assert np.isfinite(route.visit_times_s).all()
    assert sorted(route.order.tolist()) == list(range(len(xy)))
