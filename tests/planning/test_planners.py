from __future__ import annotations

import importlib

import numpy as np
import pytest
from shapely.geometry import box

from lmpath.errors import ConfigError, PlanningError
from lmpath.params import PlannerParams
from lmpath.planning import PlanningProblem, check_route, plan_route
from lmpath.types import SearchArea

from .conftest import make_area, problem_for

HEURISTIC = ("min-time", "greedy", "coverage-tsp")


@pytest.mark.parametrize("name", HEURISTIC)
@pytest.mark.parametrize("fixture", ["square_problem", "l_problem"])
def test_every_planner_passes_the_checker(
    name: str, fixture: str, request: pytest.FixtureRequest
) -> None:
    problem: PlanningProblem = request.getfixturevalue(fixture)
    route = plan_route(problem, PlannerParams(name=name, time_limit_s=3.0))
    check_route(route, problem)
    assert route.planner == name
    assert sorted(route.order.tolist()) == list(range(problem.m))


def test_min_time_beats_coverage_tsp_on_expected_time(square_problem: PlanningProblem) -> None:
    mt = plan_route(square_problem, PlannerParams(name="min-time", time_limit_s=3.0))
    cov = plan_route(square_problem, PlannerParams(name="coverage-tsp", time_limit_s=3.0))
    assert mt.expected_time_s < cov.expected_time_s
    assert cov.path_length_m <= mt.path_length_m * 1.001


def test_threshold_keeps_the_mass_and_passes_the_checker(square_problem: PlanningProblem) -> None:
    route = plan_route(square_problem, PlannerParams(name="threshold", keep_mass=0.5))
    check_route(route, square_problem)
    p = square_problem.waypoints.p
    assert p[route.order].sum() >= 0.5
    assert len(route.order) < square_problem.m
    assert np.isinf(route.visit_times_s).sum() == square_problem.m - len(route.order)


def test_threshold_needs_one_setting(square_problem: PlanningProblem) -> None:
    with pytest.raises(ConfigError, match="exactly one"):
        plan_route(square_problem, PlannerParams(name="threshold"))
    with pytest.raises(ConfigError, match="drops every waypoint"):
        plan_route(square_problem, PlannerParams(name="threshold", threshold=0.9))


def test_routes_go_round_the_no_fly_box(square_problem: PlanningProblem) -> None:
    route = plan_route(square_problem, PlannerParams(name="greedy"))
    assert (~route.path_is_waypoint[1:-1]).any()  # some corner points were inserted


def test_unknown_planner_lists_the_choices(square_problem: PlanningProblem) -> None:
    with pytest.raises(ConfigError, match="coverage-tsp"):
        plan_route(square_problem, PlannerParams(name="nope"))


def test_exact_planners_fail_loudly_when_absent(
    square_problem: PlanningProblem, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sys

    # A None entry makes ``import lmpath.planning.exact`` raise ImportError, as if not installed.
    monkeypatch.setitem(sys.modules, "lmpath.planning.exact", None)
    with pytest.raises(ConfigError, match="not installed"):
        plan_route(square_problem, PlannerParams(name="paper-ilp"))


def test_same_seed_same_route(square_area: SearchArea) -> None:
    problem = problem_for(square_area, step=60.0)
    a = plan_route(problem, PlannerParams(name="min-time", seed=3, time_limit_s=60))
    b = plan_route(problem, PlannerParams(name="min-time", seed=3, time_limit_s=60))
    assert a.order.tolist() == b.order.tolist()
    assert a.expected_time_s == b.expected_time_s


def test_checker_catches_a_broken_route(square_problem: PlanningProblem) -> None:
    import dataclasses

    route = plan_route(square_problem, PlannerParams(name="greedy"))
    bad = dataclasses.replace(route, expected_time_s=route.expected_time_s + 1.0)
    with pytest.raises(PlanningError, match="expected_time_s"):
        check_route(bad, square_problem)
    path = route.path_xy.copy()
    keep = np.r_[True, route.path_is_waypoint[1:-1] | (np.arange(1, len(path) - 1) < 0), True]
    straight = dataclasses.replace(
        route,
        path_xy=path[keep],
        path_is_waypoint=route.path_is_waypoint[keep],
        path_length_m=float(np.sum(np.hypot(*np.diff(path[keep], axis=0).T))),
    )
    with pytest.raises(PlanningError, match="no-fly zone"):
        check_route(straight, square_problem)
    with pytest.raises(PlanningError, match="budget"):
        check_route(route, square_problem, budget_m=route.path_length_m / 2)


@pytest.mark.parametrize("fixture", ["square_problem", "l_problem"])
def test_budget_planner_respects_the_distance_budget(
    fixture: str, request: pytest.FixtureRequest
) -> None:
    problem: PlanningProblem = request.getfixturevalue(fixture)
    full = plan_route(problem, PlannerParams(name="coverage-tsp"))
    budget = full.path_length_m / 2
    route = plan_route(problem, PlannerParams(name="budget", budget_m=budget, time_limit_s=2))
    check_route(route, problem, budget_m=budget)
    mass = problem.waypoints.p[route.order].sum()
    assert 0.3 < mass < 1.0
    assert route.objective == pytest.approx(mass)


def test_budget_planner_respects_a_time_budget(square_problem: PlanningProblem) -> None:
    route = plan_route(square_problem, PlannerParams(name="budget", budget_s=60.0, time_limit_s=2))
    check_route(route, square_problem)
    seq = np.r_[0, route.order + 1, 0]
    assert square_problem.time_s[seq[:-1], seq[1:]].sum() <= 60.0
    assert len(route.order) > 0


def test_budget_planner_needs_a_budget(square_problem: PlanningProblem) -> None:
    with pytest.raises(ConfigError, match="budget_m"):
        plan_route(square_problem, PlannerParams(name="budget"))


@pytest.mark.parametrize("fixture", ["square_problem", "l_problem"])
def test_lawnmower_covers_the_area_and_passes_the_checker(
    fixture: str, request: pytest.FixtureRequest
) -> None:
    problem: PlanningProblem = request.getfixturevalue(fixture)
    route = plan_route(problem, PlannerParams(name="lawnmower"))
    check_route(route, problem)
    assert route.path_is_waypoint.sum() > 0
    covered = np.isfinite(route.visit_times_s).mean()
    assert covered > 0.9
    mt = plan_route(problem, PlannerParams(name="min-time", time_limit_s=2))
    assert mt.expected_time_s < route.expected_time_s


@pytest.mark.parametrize("n", [0, 1])
@pytest.mark.parametrize(
    "name", ["min-time", "greedy", "coverage-tsp", "lawnmower", "budget", "threshold"]
)
def test_tiny_missions(square_area: SearchArea, name: str, n: int) -> None:
    from lmpath.planning import build_problem
    from lmpath.types import Waypoints

    wp = Waypoints(np.array([[250.0, 250.0]])[:n], np.ones(n), "EPSG:32633")
    problem = build_problem(
        wp,
        square_area,
        PlannerParams(),
        speed_m_s=10.0,
        line_spacing_m=40.0,
        footprint_m=(40.0, 30.0),
    )
    params = PlannerParams(name=name, budget_m=2000.0, keep_mass=0.5, time_limit_s=1)
    route = plan_route(problem, params)
    check_route(route, problem, budget_m=2000.0 if name == "budget" else None)
    assert len(route.order) == n
    assert np.allclose(route.path_xy[0], square_area.launch_xy)


def _determinism_case(name: str) -> tuple[PlanningProblem, dict[str, object], tuple[float, float]]:
    """A problem, planner settings and two generous time limits for ``name``."""
    if name == "budget":  # PyVRP ends on its iterations (~1 s here) inside both limits
        problem = problem_for(make_area(box(0, 0, 360, 360), (), (0.0, 0.0)), step=30.0)
        return problem, {"budget_m": 1500.0}, (12.0, 24.0)
    # ~300 waypoints: LKH ends on its trials in well under 1 s; a clock-cut search would differ
    area = make_area(box(0, 0, 720, 720), (box(300, 300, 420, 420),), (0.0, 0.0))
    extra: dict[str, object] = {"keep_mass": 0.8} if name == "threshold" else {}
    return problem_for(area, step=40.0), extra, (1.0, 3.0)


@pytest.mark.parametrize("name", ["coverage-tsp", "threshold", "budget"])
def test_same_problem_same_route_under_generous_time_limits(name: str) -> None:
    pytest.importorskip("elkai", reason="deterministic TSP tours need elkai")
    problem, extra, (short, long) = _determinism_case(name)
    routes = [
        plan_route(problem, PlannerParams(name=name, time_limit_s=t, **extra))  # type: ignore[arg-type]
        for t in (short, short, long)
    ]
    assert len(routes[0].order) > 20
    assert routes[0].order.tolist() == routes[1].order.tolist() == routes[2].order.tolist()
    assert routes[0].expected_time_s == routes[2].expected_time_s


@pytest.mark.parametrize("solver", ["lkh", "fast-tsp"])
def test_tsp_solver_setting_is_honoured(solver: str, monkeypatch: pytest.MonkeyPatch) -> None:
    if solver == "lkh":
        pytest.importorskip("elkai", reason="the lkh solver needs elkai")
    import importlib

    mod = importlib.import_module("lmpath.planning.planners")  # the package re-exports a registry

    seen: list[str] = []
    real = mod.problem_tour

    def spy(*args: object, **kw: object) -> np.ndarray:
        seen.append(str(kw["solver"]))
        return real(*args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(mod, "problem_tour", spy)
    problem, _, _ = _determinism_case("coverage-tsp")
    route = plan_route(problem, PlannerParams(name="coverage-tsp", tsp_solver=solver))
    check_route(route, problem)
    assert seen == [solver] and sorted(route.order.tolist()) == list(range(problem.m))


def test_tsp_solver_must_be_known() -> None:
    with pytest.raises(ConfigError, match="tsp_solver must be auto, lkh or fast-tsp"):
        PlannerParams(tsp_solver="concorde")


@pytest.mark.parametrize("key", ["budget_m", "budget_s"])
def test_budget_planner_refuses_a_budget_below_the_shortest_round_trip(
    square_problem: PlanningProblem, key: str
) -> None:
    matrix = square_problem.dist_m if key == "budget_m" else square_problem.time_s
    shortest = float((matrix[0, 1:] + matrix[1:, 0]).min())
    params = PlannerParams(name="budget", time_limit_s=2, **{key: shortest * 0.9})
    with pytest.raises(
        PlanningError, match=f"shortest round trip from the launch point is {shortest:.0f}"
    ):
        plan_route(square_problem, params)
    # just enough for that trip: one waypoint is visited
    params = PlannerParams(name="budget", time_limit_s=2, **{key: shortest * 1.001})
    assert len(plan_route(square_problem, params).order) >= 1


@pytest.mark.parametrize("solver", ["lkh", "fast-tsp"])
def test_the_coverage_tour_gets_its_solver_cap(
    square_problem: PlanningProblem, solver: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """LKH, which ends on its trials, may use the planner's whole limit; fast-tsp at most 10 s."""
    # the module itself: the package's attribute of that name is the planner registry
    planners = importlib.import_module("lmpath.planning.planners")
    if solver == "lkh":
        pytest.importorskip("elkai", reason="LKH needs elkai (pip install 'lmpath[lkh]')")
    caps: list[float] = []
    real = planners.problem_tour

    def spy(*args: object, time_limit_s: float, **kwargs: object) -> np.ndarray:
        caps.append(time_limit_s)
        return real(*args, time_limit_s=time_limit_s, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(planners, "problem_tour", spy)
    plan_route(square_problem, PlannerParams(name="coverage-tsp", tsp_solver=solver))
    assert caps == [30.0 if solver == "lkh" else 10.0]
