from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import box

from lmpath.params import PlannerParams
from lmpath.planning import PlanningProblem, build_problem, check_route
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


def _site_problem(altitude: float, margin: float) -> tuple[PlanningProblem, PlannerParams]:
    from affine import Affine

    from lmpath.geo.rasterize import area_mask
    from lmpath.planning import TravelGraph
    from lmpath.types import GeoRaster
    from lmpath.waypoints import footprint, get_camera, search_waypoints
    from tests.sites import site_area

    area = site_area()
    fp = footprint(get_camera("sony-ilce-qx1"), altitude_m=altitude)
    h = GeoRaster(np.ones((130, 170), np.float32), Affine(2, 0, -20, 0, -2, 240), "EPSG:32632")
    mask = area_mask(h, area.area)
    h = h.with_data(np.where(mask, h.data, 0).astype(np.float32) / mask.sum())
    graph = TravelGraph(area, margin)
    site = search_waypoints(area.area, graph.reachable_region(), fp, h, mask)
    params = PlannerParams(safety_margin_m=margin, time_limit_s=2, restarts=1)
    pr = build_problem(
        site.waypoints,
        area,
        params,
        speed_m_s=10.0,
        line_spacing_m=fp.line_spacing_m,
        footprint_m=(fp.side_m, fp.front_m),
        graph=graph,
    )
    return pr, params


@pytest.mark.parametrize(("altitude", "margin"), [(20.0, 5.0), (40.0, 0.0), (60.0, 5.0)])
def test_coverage_planners_photograph_every_reachable_cell_of_a_real_site(
    altitude: float, margin: float
) -> None:
    import dataclasses

    from lmpath.planning import plan_route

    pr, params = _site_problem(altitude, margin)
    assert len(pr.dropped) == 0  # photo points are placed where the travel graph reaches
    for name in ("lawnmower", "coverage-tsp"):
        route = plan_route(pr, dataclasses.replace(params, name=name))
        check_route(route, pr)  # asserts every waypoint is photographed for these planners
        assert np.isfinite(route.visit_times_s).all()


def test_check_route_rejects_a_coverage_route_that_misses_a_waypoint() -> None:
    import dataclasses

    from lmpath.errors import PlanningError
    from lmpath.planning import plan_route

    pr, params = _site_problem(40.0, 0.0)
    full = plan_route(pr, dataclasses.replace(params, name="greedy"))
    short = dataclasses.replace(full, planner="coverage-tsp")
    check_route(short, pr)
    visit = short.visit_times_s.copy()
    k = int(short.order[-1])
    visit[k] = np.inf
    order = short.order[:-1]
    bad = dataclasses.replace(
        short,
        order=order,
        visit_times_s=visit,
        expected_time_s=float(np.dot(pr.waypoints.p[order], visit[order])),
    )
    with pytest.raises(PlanningError, match="leaves 1 of"):
        check_route(bad, pr)
    check_route(bad, pr, coverage=False)
