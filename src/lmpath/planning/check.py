"""One invariant checker that every planner's route must pass."""

from __future__ import annotations

import numpy as np
import shapely

from lmpath.errors import PlanningError
from lmpath.planning.problem import PlanningProblem
from lmpath.planning.visibility import EPS_M
from lmpath.types import Route
from lmpath.waypoints.cover import cover_times
from lmpath.waypoints.lattice import lattice_angle

_TOL = 1e-6
#: Planners that must photograph every waypoint of the problem (``check_route(coverage=None)``).
COVERAGE_PLANNERS = frozenset({"lawnmower", "coverage-tsp"})


def _fail(route: Route, msg: str) -> None:
    raise PlanningError(f"route from planner {route.planner!r} is invalid: {msg}")


def path_times(route: Route, problem: PlanningProblem) -> np.ndarray:
    """Arrival time at every path vertex under the problem's travel model.

    Dwell and turn are paid when leaving a waypoint vertex, the turn alone at a corner.
    """
    path = route.path_xy
    legs = np.hypot(*np.diff(path, axis=0).T) / problem.speed_m_s
    leave = np.where(route.path_is_waypoint, problem.dwell_s + problem.turn_penalty_s, 0.0)
    corner = ~route.path_is_waypoint
    corner[0] = corner[-1] = False
    leave = leave + np.where(corner, problem.turn_penalty_s, 0.0)
    return np.r_[0.0, np.cumsum(legs + leave[:-1])]


def check_route(
    route: Route,
    problem: PlanningProblem,
    *,
    budget_m: float | None = None,
    coverage: bool | None = None,
) -> None:
    """Raise :class:`PlanningError` naming the first broken invariant of ``route``.

    Checks: starts and ends at launch; each waypoint in ``order`` once and nothing else visited;
    no leg enters a no-fly zone or leaves the fence (beyond ``EPS_M``); path length, visit times and
    expected time consistent with the path; the distance budget respected; with ``coverage``
    (by default for the planners in ``COVERAGE_PLANNERS``) every waypoint photographed and, where
    the waypoints carry their ground (``Waypoints.ground``), that ground covered by area by the
    route's photos (camera yaw along the lattice lines) no later than its visit time.
    """
    path, flags = route.path_xy, route.path_is_waypoint
    launch = problem.area.launch_xy
    if not (np.allclose(path[0], launch) and np.allclose(path[-1], launch)):
        _fail(route, "it does not start and end at the launch point")
    order = route.order
    if len(np.unique(order)) != len(order) or (
        len(order) and not 0 <= order.min() <= order.max() < problem.m
    ):
        _fail(route, "its order repeats a waypoint or names one that does not exist")
    visit = np.asarray(route.visit_times_s, dtype=float)
    if visit.shape != (problem.m,):
        _fail(route, f"visit_times_s has shape {visit.shape}, expected ({problem.m},)")
    seen = np.isfinite(visit)
    if set(np.flatnonzero(seen).tolist()) != set(order.tolist()):
        _fail(route, "the waypoints with a visit time are not those in its order")
    is_coverage = route.planner in COVERAGE_PLANNERS if coverage is None else coverage
    if is_coverage and not seen.all():
        miss = np.flatnonzero(~seen)
        _fail(
            route,
            f"a coverage route leaves {len(miss)} of {problem.m} reachable waypoint(s) unseen, "
            f"first: waypoint {int(miss[0])}",
        )
    length = float(np.sum(np.hypot(*np.diff(path, axis=0).T)))
    if abs(length - route.path_length_m) > _TOL * max(1.0, length) + 1e-6:
        _fail(
            route, f"path_length_m {route.path_length_m:.3f} differs from the path's {length:.3f}"
        )
    if budget_m is not None and length > budget_m * (1 + 1e-9):
        _fail(route, f"its length {length:.1f} m exceeds the budget {budget_m:.1f} m")
    _check_legs(route, problem)
    times = path_times(route, problem)
    pts = problem.waypoints.xy
    wp_times = times[flags]
    lattice = len(wp_times) == len(order) and np.allclose(path[flags], pts[order], atol=1e-6)
    arrivals = lattice and np.allclose(wp_times, visit[order], rtol=1e-6, atol=1e-6)
    if lattice and not arrivals and not is_coverage:
        _fail(route, "visit times differ from the arrival times along its path")
    # a coverage route may count a waypoint searched by an earlier photo that covers its ground
    if (
        not arrivals
        and len(order)
        and not np.all(
            np.min(np.abs(visit[order][:, None] - wp_times[None, :]), axis=1)
            <= 1e-6 * max(1.0, float(times[-1]))
        )
    ):
        _fail(route, "a visit time is not the time of any photo point on its path")
    if is_coverage and len(problem.waypoints.ground) == problem.m:
        _check_ground(route, problem, times, visit)
    expected = float(np.dot(problem.waypoints.p[seen], visit[seen]))
    if abs(expected - route.expected_time_s) > 1e-6 * max(1.0, expected):
        _fail(
            route,
            f"expected_time_s {route.expected_time_s:.3f} differs from sum p t = {expected:.3f}",
        )


def _check_ground(
    route: Route, problem: PlanningProblem, times: np.ndarray, visit: np.ndarray
) -> None:
    """Every waypoint's ground covered by area by the photos taken up to its visit time."""
    flags = route.path_is_waypoint
    yaw = lattice_angle(problem.area.area)
    done = cover_times(
        problem.waypoints.ground, route.path_xy[flags], times[flags], yaw, problem.footprint_m
    )
    late = ~(done <= visit + 1e-6 * max(1.0, float(times[-1])))
    if late.any():
        k = int(np.flatnonzero(late)[0])
        area = float(problem.waypoints.ground[k].area)
        _fail(
            route,
            f"its photos do not cover the ground of {int(late.sum())} of {problem.m} "
            f"waypoint(s) by area by their visit time, first: waypoint {k} ({area:.1f} m2)",
        )


def _check_legs(route: Route, problem: PlanningProblem) -> None:
    path = route.path_xy
    if len(path) < 2:
        return
    legs = shapely.linestrings(np.stack([path[:-1], path[1:]], axis=1))
    fence = problem.area.fence.buffer(
        EPS_M + float(problem.area.fence.distance(shapely.Point(problem.area.launch_xy))) + 1e-6
    )
    out = ~shapely.covered_by(legs, fence)
    if out.any():
        k = int(np.flatnonzero(out)[0])
        _fail(route, f"leg {k} ({path[k].round(1)} -> {path[k + 1].round(1)}) leaves the fence")
    for z, zone in enumerate(problem.area.no_fly):
        inner = zone.buffer(-EPS_M)
        if inner.is_empty:
            continue
        hit = shapely.intersects(legs, inner)
        if hit.any():
            k = int(np.flatnonzero(hit)[0])
            _fail(
                route,
                f"leg {k} ({path[k].round(1)} -> {path[k + 1].round(1)}) enters no-fly zone {z + 1}",
            )
