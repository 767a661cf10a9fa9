"""Turn a node order on a :class:`PlanningProblem` into a flown :class:`~lmpath.types.Route`."""

from __future__ import annotations

import itertools

import numpy as np

from lmpath.planning.problem import PlanningProblem
from lmpath.types import Route


def route_from_order(
    problem: PlanningProblem,
    order: np.ndarray,
    planner: str,
    *,
    objective: float | None = None,
    bound: float | None = None,
    gap: float | None = None,
    solver_seconds: float = 0.0,
) -> Route:
    """The route launch -> waypoints ``order`` (0-based waypoint indices) -> launch.

    Corner points of routed legs are inserted; visit times come from the problem's time matrix.
    """
    order = np.asarray(order, dtype=np.int64)
    nodes = np.r_[0, order + 1, 0]
    pts: list[np.ndarray] = [problem.nodes_xy[:1]]
    flags: list[bool] = [False]
    routed = (  # only the listed legs can have corners: one lookup for all (O(m log m))
        problem.blocked.find(nodes[:-1], nodes[1:])[1]
        if len(problem.blocked.i)
        else np.zeros(len(nodes) - 1, dtype=bool)
    )
    none = np.empty((0, 2))
    for k, (a, b) in enumerate(itertools.pairwise(nodes)):
        corners = problem.leg_points(int(a), int(b)) if routed[k] else none
        pts.append(corners)
        flags += [False] * len(corners)
        pts.append(problem.nodes_xy[b : b + 1])
        flags.append(bool(b != 0))
    legs = problem.leg_times(nodes[:-1], nodes[1:])
    arrive = np.cumsum(legs)[:-1]
    visit = np.full(problem.m, np.inf)
    visit[order] = arrive
    expected = float(np.dot(problem.waypoints.p[order], arrive))
    length = float(np.sum(problem.leg_lengths(nodes[:-1], nodes[1:])))
    return Route(
        planner=planner,
        order=order,
        path_xy=np.vstack(pts),
        path_is_waypoint=np.array(flags),
        visit_times_s=visit,
        expected_time_s=expected,
        path_length_m=length,
        objective=expected if objective is None else objective,
        bound=bound,
        gap=gap,
        solver_seconds=solver_seconds,
    )


def best_direction(problem: PlanningProblem, cycle: np.ndarray) -> np.ndarray:
    """Of a closed tour's two directions (waypoint indices), the one with lower expected time."""
    cycle = np.asarray(cycle, dtype=np.int64)
    p = problem.waypoints.p

    def cost(o: np.ndarray) -> float:
        nodes = np.r_[0, o + 1]
        return float(np.dot(p[o], np.cumsum(problem.leg_times(nodes[:-1], nodes[1:]))))

    rev = cycle[::-1]
    return cycle if cost(cycle) <= cost(rev) else rev
