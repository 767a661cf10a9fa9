"""The library call on a plain matrix: minimise sum_i w_i t_i over orders of the nodes.

Examples
--------
>>> import numpy as np
>>> t = np.array([[0, 1, 5], [1, 0, 1], [5, 1, 0]], float)
>>> r = solve_min_latency(t, np.array([0, 1, 1.0]), method="greedy")
>>> r.order.tolist(), r.objective
([1, 2], 3.0)
"""

from __future__ import annotations

import importlib
import time
from types import ModuleType

import numpy as np

from lmpath.errors import ConfigError
from lmpath.planning.latency import Tour, extend, greedy_order, latency_cost
from lmpath.planning.legs import LegTimes, greedy_order_lazy
from lmpath.planning.result import LatencyResult
from lmpath.planning.search import Neighbours, descend, gils_rvnd

METHODS = ("auto", "gils-rvnd", "greedy", "paper-ilp", "exact")
#: GRASP restarts of GILS-RVND by default (Silva et al. 2012 use 10).
DEFAULT_RESTARTS = 10
AUTO_EXACT_MAX = 20  # nodes besides the start up to which ``auto`` also runs the exact method


def exact_module() -> ModuleType:
    """``lmpath.planning.exact``, or a :class:`ConfigError` saying the exact solvers are absent."""
    try:
        return importlib.import_module("lmpath.planning.exact")
    except ImportError as exc:
        if exc.name not in ("lmpath.planning.exact", None):
            raise
        raise ConfigError(
            "the exact solvers (paper-ilp, exact) are not installed in this build of lmpath: "
            "module lmpath.planning.exact is missing"
        ) from None


def _check_inputs(
    times: np.ndarray | LegTimes, weights: np.ndarray, start: int
) -> tuple[np.ndarray | LegTimes, np.ndarray]:
    if isinstance(times, LegTimes):  # O(m) checks: the legs are computed, not stored
        n = len(times) - 1
        w = np.asarray(weights, dtype=float)
        if w.shape != (n,):
            raise ConfigError(f"weights must have shape ({n},), got {w.shape}")
        if not 0 <= start < n:
            raise ConfigError(f"start index {start} is outside 0..{n - 1}")
        if not times.finite():
            raise ConfigError("times must be finite and non-negative")
        if not np.isfinite(w).all() or (w < 0).any():
            raise ConfigError("weights must be finite and non-negative")
        return times, w
    t = np.asarray(times)
    if t.dtype not in (np.float32, np.float64):  # float32 stays float32 (large problems)
        t = t.astype(np.float64)
    w = np.asarray(weights, dtype=float)
    if t.ndim != 2 or t.shape[0] != t.shape[1]:
        raise ConfigError(f"times must be a square matrix, got shape {t.shape}")
    if w.shape != (len(t),):
        raise ConfigError(f"weights must have shape ({len(t)},), got {w.shape}")
    if not 0 <= start < len(t):
        raise ConfigError(f"start index {start} is outside 0..{len(t) - 1}")
    if not np.isfinite(t).all() or (t < 0).any():
        raise ConfigError("times must be finite and non-negative")
    if not np.isfinite(w).all() or (w < 0).any():
        raise ConfigError("weights must be finite and non-negative")
    return t, w


def objective(
    times: np.ndarray | LegTimes,
    weights: np.ndarray,
    order: np.ndarray,
    start: int,
    count_return: bool,
) -> float:
    """sum w_i t_i of ``order``, plus the arrival back at ``start`` with weight 1 if counted."""
    w = weights.copy()
    w[start] = 0.0
    val = latency_cost(times, w, order, start)
    if count_return:
        seq = np.r_[start, order, start]
        val += float(np.sum(times[seq[:-1], seq[1:]], dtype=np.float64))
    return val


def solve_min_latency(
    times: np.ndarray | LegTimes,
    weights: np.ndarray,
    start: int = 0,
    *,
    method: str = "auto",
    time_limit_s: float = 30.0,
    seed: int = 0,
    count_return: bool = False,
    restarts: int = DEFAULT_RESTARTS,
) -> LatencyResult:
    """Minimise sum_i w_i t_i, t_i the arrival time at node i from ``start``.

    Parameters
    ----------
    times
        (n, n) non-negative leg times (need not be symmetric), or a problem's on-demand
        :class:`~lmpath.planning.legs.LegTimes` (``gils-rvnd``, ``greedy`` and ``auto`` only,
        without ``count_return``): no matrix, k-d tree neighbour lists and greedy start.
    weights
        (n,) non-negative node weights; the start's is ignored.
    start
        Index of the start node.
    method
        ``auto`` (the exact method as well for up to ``AUTO_EXACT_MAX`` nodes, when installed;
        otherwise GILS-RVND), ``gils-rvnd``, ``greedy`` (greedy + 2-opt), ``paper-ilp``, ``exact``.
    time_limit_s
        Wall-clock limit; the best order found so far is returned when it runs out.
    seed
        Seed of the metaheuristic. The same seed gives the same order as long as the search ends
        on its iteration limits rather than on the clock.
    count_return
        Add the arrival back at ``start`` with weight 1 (the TSPLIB MLP convention).
    restarts
        GRASP restarts of GILS-RVND (each followed by its iterated local search). Fewer restarts
        end sooner on the iteration limit, so the result does not depend on the machine's speed.
    """
    t0 = time.perf_counter()
    if method not in METHODS:
        raise ConfigError(
            f"unknown min-latency method {method!r}; choose one of: {', '.join(METHODS)}"
        )
    if not time_limit_s > 0:
        raise ConfigError(f"time_limit_s must be positive, got {time_limit_s}")
    t, w = _check_inputs(times, weights, start)
    lazy = isinstance(t, LegTimes)
    if lazy and (count_return or method in ("paper-ilp", "exact")):
        raise ConfigError(
            f"on-demand leg times serve gils-rvnd, greedy and auto without the return leg, "
            f"not method {method!r}" + (" with count_return" if count_return else "")
        )
    if method in ("paper-ilp", "exact"):
        assert not isinstance(t, LegTimes)
        ex = exact_module()
        fn = ex.solve_paper_ilp if method == "paper-ilp" else ex.solve_exact
        res: LatencyResult = fn(t, w, start, time_limit_s=time_limit_s, count_return=count_return)
        return res
    if len(t) - lazy == 1:
        return LatencyResult(np.empty(0, np.int64), 0.0, 0.0, 0.0, 0.0, method)
    deadline = t0 + time_limit_s
    if restarts < 1:
        raise ConfigError(f"restarts must be >= 1, got {restarts}")
    order = _heuristic(t, w, start, method, deadline, seed, count_return, restarts)
    obj = objective(t, w, order, start, count_return)
    name = "greedy-2opt" if method == "greedy" else "gils-rvnd"
    result = LatencyResult(order, obj, None, None, time.perf_counter() - t0, name)
    if method == "auto" and len(t) - 1 <= AUTO_EXACT_MAX and not isinstance(t, LegTimes):
        result = _with_exact(result, t, w, start, deadline, count_return, t0)
    return result


def _heuristic(
    t: np.ndarray | LegTimes,
    w: np.ndarray,
    start: int,
    method: str,
    deadline: float,
    seed: int,
    count_return: bool,
    restarts: int,
) -> np.ndarray:
    te, we, end = extend(t, w, start, count_return)
    n = len(t) - 1 if isinstance(t, LegTimes) else len(t)
    movable = np.array([i for i in range(n) if i != start], dtype=np.int64)
    lazy = isinstance(te, LegTimes)
    nb = Neighbours(te, movable, start) if lazy else None  # k-d tree: before the greedy
    g0 = time.perf_counter()
    if isinstance(te, LegTimes):  # past the deadline the rest follows a space-filling curve
        first = greedy_order_lazy(te, we, start, movable, deadline)
    else:
        first = greedy_order(te, we, start, movable)
    seq = np.r_[start, first, end]
    greedy_s = time.perf_counter() - g0  # a GRASP construction costs about as much
    if lazy and time.perf_counter() >= deadline:  # the first route took all the time
        return seq[1:-1].copy()
    if lazy:  # ... on a matrix; on demand it computes ~n^2 / 2 legs
        g0 = time.perf_counter()
        te[start, movable]
        greedy_s = 0.6 * len(movable) * (time.perf_counter() - g0)
    tour = Tour(te, we, seq)
    if nb is None:
        nb = Neighbours(te, movable, start)
    descend(tour, nb, ("two_opt",), None, deadline)
    if method != "greedy":
        rng = np.random.default_rng(seed)
        tour.set(
            gils_rvnd(
                te,
                we,
                tour.seq,
                deadline=deadline,
                rng=rng,
                max_restarts=restarts,
                neighbours=nb,
                construct_s=greedy_s,
            )
        )
    return tour.seq[1:-1].copy()


def _with_exact(
    heur: LatencyResult,
    t: np.ndarray,
    w: np.ndarray,
    start: int,
    deadline: float,
    count_return: bool,
    t0: float,
) -> LatencyResult:
    try:
        ex = exact_module()
    except ConfigError:
        return heur
    left = max(deadline - time.perf_counter(), 0.1)
    res: LatencyResult = ex.solve_exact(t, w, start, time_limit_s=left, count_return=count_return)
    best = res if res.objective <= heur.objective else heur
    bound = res.bound
    gap = (
        None if bound is None else max(0.0, (best.objective - bound) / max(best.objective, 1e-300))
    )
    return LatencyResult(
        best.order, best.objective, bound, gap, time.perf_counter() - t0, f"auto:{best.method}"
    )
