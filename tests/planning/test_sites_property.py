"""Property tests over generated realistic fences (tests/fences.py): every planner plans them."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings

from lmpath.errors import GeometryError, PlanningError
from lmpath.params import PlannerParams
from lmpath.planning import check_route, plan_route
from tests.fences import Site, random_site, site_problem, sites

#: Every planner that needs no optional module, with the settings it needs.
PLANNERS: dict[str, dict[str, object]] = {
    "min-time": {},
    "greedy": {},
    "coverage-tsp": {},
    "lawnmower": {},
    "threshold": {"keep_mass": 0.8},
    "budget": {},
}
#: PyVRP (the budget planner) warns on some generated sites that its penalty hit the bound; it
#: still returns a route that check_route accepts. The warning belongs to the planner (left to its
#: owner), not to the fences, so these tests let it pass.
PYVRP_WARNING = "ignore::pyvrp.exceptions.PenaltyBoundWarning"
#: Planners that visit every waypoint: their visited mass plus the unreachable mass is 1.
VISIT_ALL = {"min-time", "greedy", "coverage-tsp", "lawnmower"}


def _check_site(site: Site) -> None:
    try:
        ws, problem = site_problem(site)
    except (GeometryError, PlanningError) as exc:  # the documented ones: nothing reachable
        assert "reachable" in str(exc) or "reached" in str(exc)
        return
    assert ws.mass.sum() == pytest.approx(1.0)
    assert problem.m == len(ws.waypoints) and problem.waypoints.p.sum() == pytest.approx(1.0)
    reach_mass = 1.0 - ws.unreachable_mass
    for name, extra in PLANNERS.items():
        params = PlannerParams(
            name=name,
            safety_margin_m=site.margin_m,
            time_limit_s=0.5,
            restarts=1,
            seed=site.seed % 1000,
            **extra,  # type: ignore[arg-type]
        )
        if name == "budget":  # half of the coverage tour's length
            tour = plan_route(problem, dataclasses.replace(params, name="coverage-tsp"))
            params = dataclasses.replace(params, budget_m=max(tour.path_length_m / 2, 1.0))
        try:
            route = plan_route(problem, params)
        except PlanningError as exc:  # documented: a budget shorter than any round trip
            assert name == "budget" and "budget" in str(exc)
            continue
        check_route(route, problem, budget_m=params.budget_m if name == "budget" else None)
        legs = problem.graph.clear(route.path_xy[:-1], route.path_xy[1:])  # margin kept too
        assert legs.all(), f"{name}: leg {int(np.flatnonzero(~legs)[0])} is not clear"
        visited = float(problem.waypoints.p[route.order].sum())
        if name in VISIT_ALL:
            assert reach_mass * visited + ws.unreachable_mass == pytest.approx(1.0)
        else:
            assert reach_mass * visited + ws.unreachable_mass <= 1.0 + 1e-9


@pytest.mark.filterwarnings(PYVRP_WARNING)
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sites())
def test_every_planner_plans_every_generated_site(site: Site) -> None:
    _check_site(site)


@pytest.mark.slow
@pytest.mark.filterwarnings(PYVRP_WARNING)
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sites())
def test_every_planner_plans_every_generated_site_many(site: Site) -> None:
    _check_site(site)


@pytest.mark.filterwarnings(PYVRP_WARNING)
@pytest.mark.parametrize("seed", [2, 11, 28, 1116, 2619])
def test_known_hard_sites(seed: int) -> None:
    # disconnected fence parts, many zones at 15 m, a corridor: cells left out, none aborts;
    # 1116: a launch inside the margin joins two free regions, legs between them fly over it;
    # 2619: simplifying a union of zones strayed 1.1 m, more than its 1 m tolerance
    _check_site(random_site(seed))


def test_the_generator_draws_what_real_sites_have() -> None:
    drawn = [random_site(s) for s in range(40)]
    assert {s.altitude_m for s in drawn} >= {15.0, 40.0, 120.0}
    assert max(len(s.area.no_fly) for s in drawn) >= 10
    straddle = sum(any(z.intersects(s.area.fence.boundary) for z in s.area.no_fly) for s in drawn)
    assert straddle >= 10
    for s in drawn:
        assert s.area.area.contains(shapely.Point(s.area.launch_xy))
    near = sum(
        bool(s.area.no_fly)
        and min(z.distance(shapely.Point(s.area.launch_xy)) for z in s.area.no_fly) < 5.0
        for s in drawn
    )
    assert near >= 5
    assert np.mean([len(s.area.no_fly) for s in drawn]) > 3
