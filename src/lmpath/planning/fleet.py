"""Several drones at once: multi-vehicle minimum latency on a plain time matrix.

N drones take off together, drone k from node ``starts[k]``. Every other node is visited by one
drone; node i is first seen at ``t_i``, the time the drone that visits it arrives (each drone's
clock starts at 0, the return leg is not counted). The expected time to find a target that lies
at node i with probability ``w_i`` is then, since the drone that sees it first is the one that
visits its node::

    E[T] = sum_i w_i t_i = sum_k latency(route_k)

The solver is GILS-RVND (Silva et al. 2012) over N routes: a GRASP list-scheduling construction
(the drone with the earliest clock takes the next node by Smith's ratio w / t), then iterated
local search whose descent is a randomised VND over the intra-route moves of
:mod:`lmpath.planning.search` and the inter-route moves relocate, swap and cross of
:mod:`lmpath.planning.fleet_moves`, and whose perturbation is a double bridge in each route plus a
random block moved to another route. :func:`exact_multi_latency` solves tiny instances exactly.

Above ``GRANULAR_ABOVE`` nodes the nodes' nearest neighbours are found once per solve
(:class:`FleetSearch`); each route's intra-route lists are read from them, and the inter-route
moves are only those that create a near edge (no dense route-pair delta matrices). The deadline is
checked before each route pair's scan: one that the longest so far would carry past it is not
begun. Below that size the search is the dense one and, unless the clock stops it, unchanged.

Examples
--------
>>> t = np.array([[0, 1, 1], [1, 0, 2], [1, 2, 0]], float)
>>> r = solve_multi_latency(t, np.array([0, 1, 1.0]), [0, 0], seed=0)
>>> sorted(len(o) for o in r.routes), r.objective
([1, 1], 2.0)
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lmpath.errors import ConfigError
from lmpath.planning.fleet_moves import (
    apply_move,
    candidate_pairs,
    cross_deltas,
    nearest,
    pair_deltas,
    relocate_deltas,
    swap_deltas,
)
from lmpath.planning.latency import Tour
from lmpath.planning.search import (
    ALPHAS,
    FULL_MAX,
    K_NEAR,
    NEIGHBOURHOODS,
    Neighbours,
    descend,
    double_bridge,
)

INTER = ("relocate", "swap", "cross")
GRANULAR_ABOVE = 2000  # nodes: above, neighbour lists once per solve and granular inter moves


class _RouteNeighbours(Neighbours):
    """Granular :class:`~lmpath.planning.search.Neighbours` from given lists (no matrix work)."""

    def __init__(self, knn: np.ndarray) -> None:
        self.full = False
        self._cache = {}
        self.lazy = False
        self.scan_s = 0.0
        self.knn = knn


class FleetSearch:
    """State shared by the descents of one solve: the nearest-neighbour lists, the scan clock.

    ``near`` (n, k): every non-sink node's nearest others (None below ``GRANULAR_ABOVE`` nodes:
    the dense search); ``scan_s``: the longest route-pair scan so far.
    """

    def __init__(self, te: np.ndarray, n_routes: int) -> None:
        n = len(te) - 1  # the last node is the sink
        self.near = nearest(te[:n, :n], K_NEAR * min(n_routes, 3)) if n > GRANULAR_ABOVE else None
        self.scan_s = 0.0

    def route_neighbours(self, tour: Tour) -> Neighbours:
        """A route's own lists: its K_NEAR nearest among ``near`` that lie on it."""
        movable = tour.seq[1:-1]
        start = int(tour.seq[0])
        if self.near is None or len(movable) <= FULL_MAX:
            return Neighbours(tour.t, movable, start)
        rows = tour.seq[:-1]
        v = self.near[rows]
        on = np.zeros(len(tour.t), dtype=bool)
        on[rows] = True
        mask = on[v]
        k = min(K_NEAR, len(rows) - 1)
        order = np.argsort(~mask, axis=1, kind="stable")[:, :k]
        pick = np.take_along_axis(v, order, axis=1)
        pick[~np.take_along_axis(mask, order, axis=1)] = start
        knn = np.full((len(tour.t), k), start, dtype=np.int64)
        knn[rows] = pick
        return _RouteNeighbours(knn)


@dataclass(frozen=True, eq=False)
class MultiLatencyResult:
    """N routes over a time matrix and their cost.

    Attributes
    ----------
    routes
        One array per drone: node indices in visit order, excluding its start.
    objective
        sum_i w_i t_i, t_i the arrival time of the drone visiting node i.
    seconds
        Wall time spent.
    method
        ``"gils-rvnd"`` or ``"exact"``.
    """

    routes: tuple[np.ndarray, ...]
    objective: float
    seconds: float
    method: str


def fleet_cost(
    times: np.ndarray,
    weights: np.ndarray,
    starts: Sequence[int] | np.ndarray,
    routes: Sequence[np.ndarray],
) -> float:
    """sum_k sum_{i in route k} w_i * (arrival of drone k at i), each drone from time 0."""
    total = 0.0
    for s, r in zip(starts, routes, strict=True):
        seq = np.r_[int(s), np.asarray(r, dtype=np.int64)]
        total += float(np.dot(weights[seq[1:]], np.cumsum(times[seq[:-1], seq[1:]])))
    return total


def _check(
    times: np.ndarray, weights: np.ndarray, starts: Sequence[int] | np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.asarray(times)
    if t.dtype.kind != "f":  # a float32 matrix (above 2000 nodes) stays float32: no n^2 copy
        t = t.astype(float)
    w = np.asarray(weights, dtype=float)
    st = np.asarray(list(starts), dtype=np.int64)
    if t.ndim != 2 or t.shape[0] != t.shape[1]:
        raise ConfigError(f"times must be a square matrix, got shape {t.shape}")
    if w.shape != (len(t),):
        raise ConfigError(f"weights must have shape ({len(t)},), got {w.shape}")
    if not len(st):
        raise ConfigError("starts must name at least one start node")
    if ((st < 0) | (st >= len(t))).any():
        raise ConfigError(f"start indices must be in 0..{len(t) - 1}, got {st.tolist()}")
    if not np.isfinite(t).all() or (t < 0).any():
        raise ConfigError("times must be finite and non-negative")
    if not np.isfinite(w).all() or (w < 0).any():
        raise ConfigError("weights must be finite and non-negative")
    return t, w, st


def _extended(
    t: np.ndarray, w: np.ndarray, starts: np.ndarray, end_weight: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """The matrix with a zero-time sink of weight ``end_weight`` appended; start weights zeroed."""
    n = len(t)
    te = np.zeros((n + 1, n + 1), dtype=t.dtype if t.dtype.kind == "f" else float)
    te[:n, :n] = t
    we = np.r_[w, float(end_weight)]
    we[starts] = 0.0
    return te, we


def construct_fleet(
    t: np.ndarray,
    w: np.ndarray,
    starts: np.ndarray,
    movable: np.ndarray,
    alpha: float,
    rng: np.random.Generator,
) -> list[list[int]]:
    """List scheduling: the drone with the earliest clock takes a node by Smith's ratio (GRASP)."""
    routes: list[list[int]] = [[] for _ in starts]
    clock = np.zeros(len(starts))
    cur = starts.copy()
    left = movable.copy()
    floor = 1e-12 * max(float(w[left].max()) if len(left) else 1.0, 1e-300)
    while len(left):
        k = int(np.argmin(clock))
        score = (w[left] + floor) / np.maximum(t[cur[k], left], 1e-9)
        rcl = max(1, int(np.ceil(alpha * len(left)))) if alpha > 0 else 1
        top = np.argpartition(-score, rcl - 1)[:rcl] if rcl < len(left) else np.arange(len(left))
        b = int(top[rng.integers(len(top))]) if alpha > 0 else int(np.argmax(score))
        node = int(left[b])
        clock[k] += t[cur[k], node]
        cur[k] = node
        routes[k].append(node)
        left = np.delete(left, b)
    return routes


def _best_inter(
    tours: list[Tour], kind: str, ctx: FleetSearch, deadline: float
) -> tuple[float, int, int, int, int]:
    """Best move of one inter-route kind over all route pairs: (delta, A, B, i, j).

    A pair's scan that the longest one so far would carry past ``deadline`` is not begun.
    """
    best = (0.0, -1, -1, 0, 0)
    fn = {"relocate": relocate_deltas, "swap": swap_deltas, "cross": cross_deltas}[kind]
    for a in range(len(tours)):
        for b in range(len(tours)):
            if a == b or (kind != "relocate" and b < a):
                continue
            t0 = time.perf_counter()
            if t0 + ctx.scan_s >= deadline:
                return best
            if ctx.near is not None:
                ii, jj = candidate_pairs(tours[a], tours[b], ctx.near, kind)
                d = pair_deltas(tours[a], tours[b], kind, ii, jj)
                k = int(np.argmin(d)) if d.size else -1
                if k >= 0 and d[k] < best[0]:
                    best = (float(d[k]), a, b, int(ii[k]), int(jj[k]))
            else:
                d = fn(tours[a], tours[b])
                if d.size:
                    k = int(np.argmin(d))
                    if d.flat[k] < best[0]:
                        i, j = np.unravel_index(k, d.shape)
                        best = (float(d.flat[k]), a, b, int(i), int(j))
            ctx.scan_s = max(ctx.scan_s, time.perf_counter() - t0)
    return best


def _intra(tour: Tour, rng: np.random.Generator, deadline: float, ctx: FleetSearch) -> None:
    if len(tour.seq) - 2 >= 2:
        descend(tour, ctx.route_neighbours(tour), NEIGHBOURHOODS, rng, deadline)


def fleet_descend(
    tours: list[Tour],
    rng: np.random.Generator,
    deadline: float,
    ctx: FleetSearch | None = None,
) -> None:
    """RVND over intra-route descent and the inter-route moves, until none improves.

    ``ctx``: the solve's :class:`FleetSearch` (built here, once for this descent, when None).
    """
    if ctx is None:
        ctx = FleetSearch(np.asarray(tours[0].t), len(tours))  # fleet tours: a dense matrix
    kinds = ["intra", *INTER]
    left = list(kinds)
    while left and time.perf_counter() < deadline:
        k = int(rng.integers(len(left)))
        kind = left[k]
        before = sum(x.cost for x in tours)
        tol = 1e-9 * max(1.0, abs(before))
        if kind == "intra":
            for x in tours:
                _intra(x, rng, deadline, ctx)
            improved = sum(x.cost for x in tours) < before - tol
        else:
            d, a, b, i, j = (
                _best_inter(tours, kind, ctx, deadline) if len(tours) > 1 else (0.0, -1, -1, 0, 0)
            )
            improved = d < -tol
            if improved:
                na, nb = apply_move(tours[a].seq, tours[b].seq, kind, i, j)
                tours[a].set(na)
                tours[b].set(nb)
        if improved:
            left = [x for x in kinds if x != kind] if kind == "intra" else list(kinds)
        else:
            left.pop(k)


def perturb(seqs: list[np.ndarray], rng: np.random.Generator) -> list[np.ndarray]:
    """A double bridge in every route, then a random block of 1-3 nodes moved to another route."""
    out = [double_bridge(s, rng) for s in seqs]
    donors = [k for k, s in enumerate(out) if len(s) > 2]
    if len(out) > 1 and donors:
        a = int(rng.choice(donors))
        b = int(rng.choice([k for k in range(len(out)) if k != a]))
        inner = out[a][1:-1]
        size = int(rng.integers(1, min(3, len(inner)) + 1))
        i = int(rng.integers(0, len(inner) - size + 1))
        block = inner[i : i + size]
        out[a] = np.r_[out[a][0], np.delete(inner, np.arange(i, i + size)), out[a][-1]]
        p = int(rng.integers(0, len(out[b]) - 1))
        out[b] = np.r_[out[b][: p + 1], block, out[b][p + 1 :]]
    return out


def solve_multi_latency(
    times: np.ndarray,
    weights: np.ndarray,
    starts: Sequence[int] | np.ndarray,
    *,
    time_limit_s: float = 30.0,
    seed: int = 0,
    restarts: int = 10,
    ils_iterations: int | None = None,
    end_weight: float = 0.0,
) -> MultiLatencyResult:
    """Minimise sum_i w_i t_i over N simultaneous routes, drone k from ``starts[k]``.

    Parameters
    ----------
    times
        (n, n) non-negative leg times.
    weights
        (n,) non-negative node weights; the starts' are ignored.
    starts
        Start node of each drone (repeat a node for drones sharing a launch point).
    time_limit_s
        Wall-clock limit; the best routes so far are returned when it runs out.
    seed
        Seed of the metaheuristic; the same seed gives the same routes unless the clock stops it.
    restarts, ils_iterations
        GRASP restarts, and ILS iterations without improvement before a restart ends
        (default min(100, number of nodes)).
    end_weight
        Added weight on each route's last arrival (its end): the cost becomes sum_i w_i t_i +
        end_weight * sum_k end_k. :mod:`lmpath.planning.detection` charges the target's miss
        there; 0 (the default) is the plain objective.
    """
    t0 = time.perf_counter()
    if not time_limit_s > 0:
        raise ConfigError(f"time_limit_s must be positive, got {time_limit_s}")
    if restarts < 1:
        raise ConfigError(f"restarts must be >= 1, got {restarts}")
    t, w, st = _check(times, weights, starts)
    movable = np.setdiff1d(np.arange(len(t)), st)
    if (len(st) == 1 and end_weight == 0) or not len(movable):
        routes0 = construct_fleet(t, w, st, movable, 0.0, np.random.default_rng(seed))
        if len(st) == 1 and len(movable):
            from lmpath.planning.solve import solve_min_latency

            one = solve_min_latency(
                t, w, int(st[0]), method="gils-rvnd", time_limit_s=time_limit_s, seed=seed,
                restarts=restarts,
            )  # fmt: skip
            routes0 = [one.order.tolist()]
        arr = tuple(np.asarray(x, dtype=np.int64) for x in routes0)
        return MultiLatencyResult(
            arr, fleet_cost(t, w, st, arr), time.perf_counter() - t0, "gils-rvnd"
        )
    deadline = t0 + time_limit_s
    te, we = _extended(t, w, st, end_weight)
    sink = len(t)
    rng = np.random.default_rng(seed)
    n_ils = ils_iterations if ils_iterations is not None else min(100, len(movable))
    ctx = FleetSearch(te, len(st))
    best: list[np.ndarray] | None = None
    best_cost = np.inf
    build_s = 0.0  # a restart that cannot build its routes before the deadline is not begun
    for r in range(restarts):
        if r > 0 and time.perf_counter() + build_s >= deadline:
            break
        b0 = time.perf_counter()
        alpha = 0.0 if r == 0 else float(rng.choice(ALPHAS[1:]))
        init = construct_fleet(t, w, st, movable, alpha, rng)
        tours = [
            Tour(te, we, np.r_[s, o, sink].astype(np.int64)) for s, o in zip(st, init, strict=True)
        ]
        build_s = max(build_s, time.perf_counter() - b0)
        fleet_descend(tours, rng, deadline, ctx)
        local = [x.seq.copy() for x in tours]
        local_cost = sum(x.cost for x in tours)
        it = 0
        while it < n_ils and time.perf_counter() < deadline:
            for x, s in zip(tours, perturb(local, rng), strict=True):
                x.set(s)
            fleet_descend(tours, rng, deadline, ctx)
            cost = sum(x.cost for x in tours)
            if cost < local_cost - 1e-9 * max(1.0, abs(local_cost)):
                local, local_cost, it = [x.seq.copy() for x in tours], cost, 0
            else:
                it += 1
        if best is None or local_cost < best_cost - 1e-9 * max(1.0, abs(best_cost)):
            best, best_cost = local, local_cost
    assert best is not None
    routes = tuple(s[1:-1].copy() for s in best)
    return MultiLatencyResult(
        routes, float(best_cost) if end_weight else fleet_cost(t, w, st, routes),
        time.perf_counter() - t0, "gils-rvnd",
    )  # fmt: skip
