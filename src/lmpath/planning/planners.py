"""The planner family: a :class:`Planner` protocol and the registry keyed by ``--planner`` name."""

from __future__ import annotations

import logging
import time
from dataclasses import replace
from typing import Protocol, cast

import numpy as np

from lmpath.errors import ConfigError, PlanningError
from lmpath.params import PlannerParams
from lmpath.planning.lawnmower import lawnmower_route
from lmpath.planning.orienteering import solve_orienteering
from lmpath.planning.problem import PlanningProblem
from lmpath.planning.route import best_direction, route_from_order
from lmpath.planning.solve import exact_module, solve_min_latency
from lmpath.planning.tsp import TspSolver, problem_tour, tour_time_cap
from lmpath.progress import ProgressFactory, get_progress
from lmpath.registry import Registry
from lmpath.types import Route


class Planner(Protocol):
    """Plans a route on a problem; ``name`` is its registry key."""

    name: str

    def plan(
        self, problem: PlanningProblem, params: PlannerParams, *, progress: ProgressFactory | None
    ) -> Route: ...


planners: Registry[Planner] = Registry("planner")
log = logging.getLogger("lmpath")
#: Methods that search on-demand leg times above :data:`~lmpath.planning.estimate.LAZY_ABOVE`.
LAZY_METHODS = ("auto", "gils-rvnd", "greedy")


class MinLatencyPlanner:
    """Minimise the expected time to find, sum_i p_i t_i, with one of the matrix methods."""

    def __init__(self, name: str, method: str) -> None:
        self.name = name
        self.method = method

    def lazy(self, problem: PlanningProblem) -> bool:
        """Whether this problem is searched on on-demand leg times (large ``m``, no matrix)."""
        return problem.lazy and self.method in LAZY_METHODS

    def plan(
        self, problem: PlanningProblem, params: PlannerParams, *, progress: ProgressFactory | None
    ) -> Route:
        """Solve on the problem's time matrix (its leg model when large); no return leg counted."""
        bar = get_progress(progress)(None, f"planning ({self.name})")
        try:
            res = solve_min_latency(
                problem.leg_model if self.lazy(problem) else problem.time_s,
                problem.weights,
                0,
                method=self.method,
                time_limit_s=params.time_limit_s,
                seed=params.seed,
                restarts=params.restarts,
            )
        finally:
            bar.close()
        return route_from_order(
            problem,
            res.order - 1,
            self.name,
            objective=res.objective,
            bound=res.bound,
            gap=res.gap,
            solver_seconds=res.seconds,
        )


class TourPlanner:
    """A TSP tour through the waypoints that pass a filter, flown in the better direction."""

    def __init__(self, name: str) -> None:
        self.name = name

    def select(self, problem: PlanningProblem, params: PlannerParams) -> np.ndarray:
        """Waypoints to visit (all of them)."""
        return np.arange(problem.m)

    def plan(
        self, problem: PlanningProblem, params: PlannerParams, *, progress: ProgressFactory | None
    ) -> Route:
        """TSP over the selection (LKH if installed, see :func:`problem_tour`), the faster way."""
        t0 = time.perf_counter()
        keep = self.select(problem, params)
        solver = cast(TspSolver, params.tsp_solver)
        cap = tour_time_cap(solver, params.time_limit_s)
        order = problem_tour(problem, keep + 1, time_limit_s=cap, seed=params.seed, solver=solver)
        order = order - 1
        order = best_direction(problem, order)
        return route_from_order(problem, order, self.name, solver_seconds=time.perf_counter() - t0)


class ThresholdPlanner(TourPlanner):
    """Paper II-B.2: drop p_i < rho (or keep the smallest set holding ``keep_mass``), then a TSP."""

    def select(self, problem: PlanningProblem, params: PlannerParams) -> np.ndarray:
        """Waypoints kept by ``threshold`` or ``keep_mass`` (exactly one must be set)."""
        return threshold_selection(problem.waypoints.p, params.threshold, params.keep_mass)


def threshold_selection(p: np.ndarray, rho: float | None, keep_mass: float | None) -> np.ndarray:
    """Indices kept: p_i >= rho, or the fewest highest-p waypoints whose mass reaches keep_mass.

    Examples
    --------
    >>> threshold_selection(np.array([0.1, 0.5, 0.4]), None, 0.8).tolist()
    [1, 2]
    >>> threshold_selection(np.array([0.1, 0.5, 0.4]), 0.2, None).tolist()
    [1, 2]
    """
    if (rho is None) == (keep_mass is None):
        raise ConfigError("the threshold planner needs exactly one of threshold or keep_mass")
    if not len(p):
        return np.empty(0, dtype=np.int64)
    if rho is not None:
        keep = np.flatnonzero(p >= rho)
    else:
        assert keep_mass is not None
        idx = np.argsort(-p, kind="stable")
        cum = np.cumsum(p[idx])
        k = int(np.searchsorted(cum, keep_mass * cum[-1] * (1 - 1e-12))) + 1 if len(p) else 0
        keep = np.sort(idx[: min(k, len(p))])
    if not len(keep):
        raise ConfigError(f"threshold {rho} drops every waypoint (largest p is {p.max():.3g})")
    return keep


class BudgetPlanner:
    """Most probability within ``budget_m`` or ``budget_s`` (return included), then fastest order.

    PyVRP's prize-collecting solver picks the set (half the time limit); GILS-RVND orders it for
    the lowest expected time, kept when that order also fits the budget, else the orienteering
    tour in its better direction is flown.
    """

    name = "budget"

    def plan(
        self, problem: PlanningProblem, params: PlannerParams, *, progress: ProgressFactory | None
    ) -> Route:
        """Solve the orienteering problem, then reorder the chosen waypoints."""
        if params.budget_m is None and params.budget_s is None:
            raise ConfigError(
                "the budget planner needs budget_m (--budget-m) or budget_s (--budget-s)"
            )
        self._check_budget(problem, params)
        t0 = time.perf_counter()
        bar = get_progress(progress)(None, "planning (budget)")
        try:
            res = solve_orienteering(
                problem.dist_m,
                problem.weights,
                0,
                max_distance=params.budget_m,
                durations=problem.time_s,
                max_duration=params.budget_s,
                time_limit_s=params.time_limit_s / 2,
                seed=params.seed,
            )
            order = self._reorder(problem, params, res.order, t0)
        finally:
            bar.close()
        return route_from_order(
            problem,
            order - 1,
            self.name,
            objective=float(problem.weights[order].sum()),
            solver_seconds=time.perf_counter() - t0,
        )

    @staticmethod
    def _check_budget(problem: PlanningProblem, params: PlannerParams) -> None:
        """Refuse a budget below the shortest round trip (launch, one waypoint, back)."""
        for budget, matrix, option, unit in (
            (params.budget_m, problem.dist_m, "--budget-m", "m"),
            (params.budget_s, problem.time_s, "--budget-s", "s"),
        ):
            if budget is None or matrix.shape[0] < 2:
                continue
            trips = matrix[0, 1:] + matrix[1:, 0]
            trips = trips[np.isfinite(trips)]
            shortest = float(trips.min()) if len(trips) else float("inf")
            if budget < shortest:
                raise PlanningError(
                    f"{option} {budget:g} {unit} cannot reach any waypoint: the shortest round "
                    f"trip from the launch point is {shortest:.0f} {unit}"
                )

    @staticmethod
    def _reorder(
        problem: PlanningProblem, params: PlannerParams, chosen: np.ndarray, t0: float
    ) -> np.ndarray:
        fallback = best_direction(problem, chosen - 1) + 1
        if len(chosen) < 3:
            return fallback
        sub = np.r_[0, chosen]
        left = max(params.time_limit_s - (time.perf_counter() - t0), 0.1)
        lat = solve_min_latency(
            problem.time_s[np.ix_(sub, sub)],
            problem.weights[sub],
            0,
            method="gils-rvnd",
            time_limit_s=left,
            seed=params.seed,
            restarts=params.restarts,
        )
        order = sub[lat.order]
        seq = np.r_[0, order, 0]
        length = float(np.sum(problem.leg_lengths(seq[:-1], seq[1:])))
        duration = float(np.sum(problem.leg_times(seq[:-1], seq[1:])))
        fits = (params.budget_m is None or length <= params.budget_m) and (
            params.budget_s is None or duration <= params.budget_s
        )
        return order if fits else fallback


class LawnmowerPlanner:
    """The boustrophedon survey baseline (see :mod:`lmpath.planning.lawnmower`)."""

    name = "lawnmower"

    def plan(
        self, problem: PlanningProblem, params: PlannerParams, *, progress: ProgressFactory | None
    ) -> Route:
        """Survey lines over the area; waypoints count as found when first photographed."""
        return lawnmower_route(problem, name=self.name)


class ExactPlanner(MinLatencyPlanner):
    """``paper-ilp`` or ``exact``: only available where ``lmpath.planning.exact`` is installed."""

    def __init__(self, name: str, method: str) -> None:
        exact_module()  # ConfigError now, not a silent fallback later
        super().__init__(name, method)


planners.register("min-time")(lambda: MinLatencyPlanner("min-time", "auto"))
planners.register("greedy")(lambda: MinLatencyPlanner("greedy", "greedy"))
planners.register("coverage-tsp")(lambda: TourPlanner("coverage-tsp"))
planners.register("threshold")(lambda: ThresholdPlanner("threshold"))
planners.register("budget")(BudgetPlanner)
planners.register("lawnmower")(LawnmowerPlanner)
planners.register("paper-ilp")(lambda: ExactPlanner("paper-ilp", "paper-ilp"))
planners.register("exact")(lambda: ExactPlanner("exact", "exact"))


#: The matrices each planner reads (built before its clock starts); others get both.
NEEDS = {
    "min-time": ("time_s",),
    "greedy": ("time_s",),
    "paper-ilp": ("time_s",),
    "exact": ("time_s",),
    "lawnmower": ("dist_m",),
}
#: Share of the time limit a solver still gets when the travel model took all of it.
MIN_SOLVE_SHARE = 0.05
#: Seconds kept back per waypoint, on demand, for building the route after the search (0.11 s
#: at 19,200 waypoints on the shared 2-core VM at load 6, 2026-12-15).
LAZY_RESERVE_S_PER_WAYPOINT = 1e-5


def plan_route(
    problem: PlanningProblem,
    params: PlannerParams,
    *,
    progress: ProgressFactory | None = None,
    started: float | None = None,
) -> Route:
    """Plan with the planner named ``params.name``.

    ``started`` (a :func:`time.perf_counter` reading) is when the route stage began, the travel
    model included: the matrices the planner needs are built first, and the planner then gets
    what is left of ``params.time_limit_s`` (at least ``MIN_SOLVE_SHARE`` of it, with a warning in
    the log), so that the whole stage keeps to the limit.

    Raises
    ------
    ConfigError
        An unknown planner name or settings the planner cannot use.
    PlanningError
        A planner that cannot produce a route.
    """
    planner = planners.create(params.name)
    if started is not None:
        lazy = isinstance(planner, MinLatencyPlanner) and planner.lazy(problem)
        for name in ("leg_model",) if lazy else NEEDS.get(params.name, ("dist_m", "time_s")):
            getattr(problem, name)  # built now, inside the stage's time limit
        spent = time.perf_counter() - started
        left = params.time_limit_s - spent
        floor = MIN_SOLVE_SHARE * params.time_limit_s
        if left < floor:
            log.warning(
                "the travel model of %d waypoints took %.1f s of the %.1f s time limit: "
                "the planner gets %.1f s",
                problem.m,
                spent,
                params.time_limit_s,
                floor,
            )
        if lazy:  # the route built from the order and its leg times, after the search
            left -= LAZY_RESERVE_S_PER_WAYPOINT * problem.m
        params = replace(params, time_limit_s=max(left, floor))
    return planner.plan(problem, params, progress=progress)
