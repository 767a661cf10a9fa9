"""``solve_exact``: the fastest proof of optimality available for the size at hand.

Up to :data:`DP_AUTO_M` waypoints the subset DP of :mod:`~lmpath.planning.exact.dp` solves the
instance outright (exact, no solver, seconds at m = 20). Above it, the multi-commodity flow MILP of
:mod:`~lmpath.planning.exact.flow` runs on HiGHS, warm-started with the better of the caller's
``warm_start`` and a quick greedy + local-search route. When the time limit ends the search, the
best route so far comes back with the best proven bound (never an exception).
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np

from lmpath.errors import PlanningError
from lmpath.planning.exact._instance import (
    Instance,
    check_instance,
    check_order,
    heuristic_order,
    route_objective,
    simple_bound,
)
from lmpath.planning.exact._result import make_result
from lmpath.planning.exact.dp import DpTimeout, dp_order
from lmpath.planning.exact.flow import solve_flow
from lmpath.planning.result import LatencyResult

log = logging.getLogger("lmpath")

#: Largest number of waypoints solved by the subset DP (above it: the flow MILP).
DP_AUTO_M = 20
#: Above this many waypoints the flow MILP (O(m^3) columns) cannot even finish its root LP within a
#: minute here, and HiGHS overruns short limits while loading it; the local-search route comes back
#: instead, with the cheap bound (``method="local-search"``). Use the metaheuristic at that size.
FLOW_MAX_M = 40


def solve_exact(
    times: np.ndarray,
    weights: np.ndarray,
    start: int = 0,
    *,
    time_limit_s: float = 60.0,
    count_return: bool = False,
    warm_start: np.ndarray | None = None,
) -> LatencyResult:
    """Minimise sum_i w_i t_i over visit orders and prove it (DP for small m, flow MILP above).

    Parameters
    ----------
    times
        (n, n) non-negative travel times (seconds); need not be symmetric.
    weights
        (n,) non-negative weights p_i; the start's weight is ignored.
    start
        Index of the launch node.
    time_limit_s
        Wall-clock limit; on expiry the best route so far comes back with its bound and gap.
    count_return
        Count the arrival back at the start with weight 1 (TSPLIB minimum-latency convention).
    warm_start
        A visit order (every node but ``start`` once) to start from, e.g. a metaheuristic's.

    Returns
    -------
    LatencyResult
        ``method`` is ``"exact-dp"`` or ``"exact-flow"`` (``"local-search"`` above
        :data:`FLOW_MAX_M` waypoints); ``gap == 0`` when proven optimal.

    Examples
    --------
    >>> t = np.array([[0, 1, 5], [1, 0, 2], [5, 2, 0]], dtype=float)
    >>> res = solve_exact(t, np.array([0.0, 1.0, 1.0]), count_return=True)
    >>> res.order.tolist(), res.objective, res.proven_optimal  # 1*1 + 1*3 + 1*(3 + 5)
    ([1, 2], 12.0, True)
    """
    t0 = time.perf_counter()
    if not (isinstance(time_limit_s, int | float) and math.isfinite(time_limit_s)):
        raise PlanningError(f"time_limit_s = {time_limit_s!r} must be a finite number of seconds")
    if time_limit_s <= 0:
        raise PlanningError(f"time_limit_s = {time_limit_s} must be positive")
    inst = check_instance(times, weights, start, count_return=count_return)
    given = None if warm_start is None else check_order(inst, warm_start)
    deadline = t0 + float(time_limit_s)
    m = inst.n - 1
    if m <= DP_AUTO_M:
        try:
            order, _ = dp_order(inst, deadline=deadline)
            return make_result(inst, order, route_objective(inst, order), t0, "exact-dp")
        except DpTimeout:
            log.info("exact: the subset DP ran out of time at m = %d; returning the heuristic", m)
            incumbent = _best(inst, [given, heuristic_order(inst)])
            return make_result(inst, incumbent, simple_bound(inst), t0, "exact-dp")
    # the local search may use at most a tenth of the limit; the proof needs the rest
    incumbent = _best(inst, [given, heuristic_order(inst, deadline=t0 + 0.1 * time_limit_s)])
    if m > FLOW_MAX_M:
        log.warning("exact: %d waypoints is beyond the exact methods; returning a local optimum", m)
        return make_result(inst, incumbent, simple_bound(inst), t0, "local-search")
    found, out = solve_flow(inst, deadline=deadline, incumbent=incumbent)
    best = _best(inst, [found, incumbent])
    return make_result(inst, best, max(out.bound, simple_bound(inst)), t0, "exact-flow")


def _best(inst: Instance, orders: list[np.ndarray | None]) -> np.ndarray:
    """The order with the lowest objective among those given (None entries skipped)."""
    real = [o for o in orders if o is not None and o.size == inst.n - 1]
    return min(real, key=lambda o: route_objective(inst, o))
