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
