"""Coverage planners find every target that a reachable photo can see (issue 11).

Targets are drawn uniformly over the searchable area and flown over in the simulator (photos
only, ``p_detect`` 1, camera yaw along the lattice). A target counts as *seeable* when it lies in
``lmpath.waypoints.cover.seeable_region`` of the reachable region: some photo from a point the
drone can reach sees it with the slack to spare. coverage-tsp and lawnmower must find all of
them, on generated fences and on the real-looking site; and every target in a waypoint's ground
(the ground its p is the mass of) is found by every planner that visits all waypoints.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings

from lmpath.errors import GeometryError, PlanningError
from lmpath.params import PlannerParams
from lmpath.planning import check_route, plan_route
from lmpath.simulation import simulate
from lmpath.waypoints import footprint, get_camera
from lmpath.waypoints.cover import intersection, seeable_region
from lmpath.waypoints.placement import INSET_M
from tests.fences import CAMERA, Site, random_site, site_problem, sites

N_TARGETS = 3000


def found_shares(site: Site, planners: tuple[str, ...]) -> dict[str, tuple[float, float, int]]:
    """Per planner: (found share of the seeable targets, of all targets, seeable targets)."""
    ws, problem = site_problem(site)
    fp = footprint(get_camera(CAMERA), altitude_m=site.altitude_m)
    fpm = (fp.side_m, fp.front_m)
    area = site.area.area
    inner = problem.graph.reachable_region().buffer(-INSET_M)
    see = intersection(seeable_region(inner, ws.cells.angle, fpm), area)
    rng = np.random.default_rng(site.seed)
    x0, y0, x1, y1 = area.bounds
    pts = rng.uniform([x0, y0], [x1, y1], (20 * N_TARGETS, 2))
    pts = pts[shapely.contains_xy(area, pts[:, 0], pts[:, 1])][:N_TARGETS]
    seeable = shapely.contains_xy(see, pts[:, 0], pts[:, 1])
    out = {}
    for name in planners:
        params = PlannerParams(
            name=name, safety_margin_m=site.margin_m, time_limit_s=0.5, restarts=1, seed=1
        )
        route = plan_route(problem, params)
        check_route(route, problem)  # coverage by area, for these planners
        res = simulate(route, pts, speed_m_s=10.0, footprint_m=fpm, line_angle_rad=ws.cells.angle)
        share = float(res.found[seeable].mean()) if seeable.any() else 1.0
        out[name] = (share, float(res.found.mean()), int(seeable.sum()))
    return out


def _check(site: Site) -> None:
    try:
        shares = found_shares(site, ("coverage-tsp", "lawnmower"))
    except (GeometryError, PlanningError) as exc:  # the documented: nothing reachable
        assert "reach" in str(exc)
        return
    for name, (seeable, _, n) in shares.items():
        assert seeable == 1.0, f"{name} finds {seeable:.5f} of {n} seeable targets"


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sites())
def test_coverage_planners_find_every_seeable_target_on_generated_fences(site: Site) -> None:
    _check(site)


@pytest.mark.parametrize("seed", [4, 13, 1116])
@pytest.mark.parametrize("altitude", [15.0, 40.0, 90.0])
def test_coverage_planners_find_every_seeable_target_on_known_fences(
    seed: int, altitude: float
) -> None:
    # 4: many slanted edges, cells that need many extra photo points (80 at 40 m)
    _check(random_site(seed, altitude))


def test_a_lawnmower_waypoint_searched_by_an_earlier_photo_passes_check_route() -> None:
    # bench/robustness.py, seed 64 at 15 m: no survey line fits, the clean-up photos are the
    # waypoints, and one photo covers the ground of a waypoint photographed later
    site = random_site(64, 15.0)
    _, problem = site_problem(site)
    route = plan_route(problem, PlannerParams(name="lawnmower", safety_margin_m=site.margin_m))
    check_route(route, problem)
    assert np.isfinite(route.visit_times_s).all()


@pytest.mark.xfail(
    strict=True,
    reason="known defect: the launch sits inside the margin 15 m from the reachable region, "
    "reachable_region keeps that region (a straight leg from the launch reaches its "
    "representative point) but build_problem finds no clear path to 7 of its 16 photo points "
    "(no corner to route by) and drops them with their ground",
)
def test_a_launch_inside_the_margin_reaches_every_photo_point_of_its_region() -> None:
    _check(random_site(64, 15.0))


@pytest.mark.parametrize(("altitude", "margin"), [(15.0, 5.0), (30.0, 0.0), (60.0, 5.0)])
def test_coverage_planners_find_every_seeable_target_on_the_real_looking_site(
    altitude: float, margin: float
) -> None:
    from tests.sites import site_area

    _check(Site(seed=3, area=site_area(), altitude_m=altitude, margin_m=margin))


def test_every_target_in_a_waypoints_ground_is_found_by_a_planner_visiting_all() -> None:
    # the p accounting is what the photos see: a target in a waypoint's ground is found by the
    # photo at that waypoint, whoever orders the waypoints
    site = random_site(4, 40.0)
    ws, problem = site_problem(site)
    fp = footprint(get_camera(CAMERA), altitude_m=site.altitude_m)
    rng = np.random.default_rng(0)
    ground = shapely.union_all(problem.waypoints.ground)
    x0, y0, x1, y1 = ground.bounds
    pts = rng.uniform([x0, y0], [x1, y1], (20000, 2))
    pts = pts[shapely.contains_xy(ground, pts[:, 0], pts[:, 1])]
    assert len(pts) > 1000
    for name in ("min-time", "greedy", "coverage-tsp"):
        params = PlannerParams(name=name, safety_margin_m=site.margin_m, time_limit_s=0.5)
        route = plan_route(problem, params)
        res = simulate(
            route,
            pts,
            speed_m_s=10.0,
            footprint_m=(fp.side_m, fp.front_m),
            line_angle_rad=ws.cells.angle,
        )
        assert res.found.all(), name


def test_check_route_rejects_ground_the_photos_do_not_cover() -> None:
    # what main did: a moved photo point's p counted its whole cell, part of which no photo sees
    site = random_site(4, 40.0)
    ws, problem = site_problem(site)
    route = plan_route(problem, PlannerParams(name="coverage-tsp", safety_margin_m=5.0))
    check_route(route, problem)
    wp = problem.waypoints
    part = ws.placement.moved & (ws.placement.covered_share < 0.9)
    k = int(np.flatnonzero(part[ws.cell_index])[0])
    ground = wp.ground.copy()
    ground[k] = ws.cells.pieces[ws.cell_index[k]]
    claimed = dataclasses.replace(problem, waypoints=dataclasses.replace(wp, ground=ground))
    with pytest.raises(PlanningError, match="do not cover the ground of 1 of"):
        check_route(route, claimed)
