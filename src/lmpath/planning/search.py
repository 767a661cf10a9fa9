"""Local search on the weighted latency: 2-opt descent (the greedy baseline) and GILS-RVND.

GILS-RVND (Silva, Subramanian, Vidal, Ochi, EJOR 2012): GRASP construction, then iterated local
search whose descent is a randomised variable neighbourhood descent over swap, 2-opt and or-opt
(1, 2, 3), and whose perturbation is a double bridge. Every move is priced in O(1) by subsequence
concatenation (:class:`~lmpath.planning.latency.Tour`); a neighbourhood is one numpy expression.
Beyond ``FULL_MAX`` nodes the neighbourhoods are granular: only moves that create an edge to one of
the ``K_NEAR`` nearest nodes are tried. ``times`` is a matrix or, on large problems, the on-demand
:class:`~lmpath.planning.legs.LegTimes` (neighbour lists from a k-d tree, no n x n work).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from lmpath.planning.latency import Tour, greedy_order, move_span, permute
from lmpath.planning.legs import LegTimes

FULL_MAX = 250
K_NEAR = 20
KNN_CHUNK = 4_000_000  # matrix entries per block when the nearest neighbours are found
MULTI_MAX = 256  # improving moves considered for one multi-move step
ALPHAS = np.arange(0.0, 0.26, 0.01)
NEIGHBOURHOODS = ("swap", "two_opt", "or1", "or2", "or3")


class Neighbours:
    """Candidate moves for a tour: all of them for small tours, granular ones for large."""

    def __init__(self, times: np.ndarray | LegTimes, movable: np.ndarray, start: int) -> None:
        self.full = len(movable) <= FULL_MAX
        self._cache: dict[tuple[str, int], tuple[np.ndarray, np.ndarray]] = {}
        #: on demand, a scan is not begun that the longest one so far would carry past the deadline
        self.lazy = isinstance(times, LegTimes)
        self.scan_s = 0.0
        if not self.full:
            nodes = np.r_[start, movable]
            k = min(K_NEAR, len(nodes) - 1)
            self.knn = np.full((len(times), k), start, dtype=np.int64)
            if isinstance(times, LegTimes):
                self.knn[nodes] = times.nearest(nodes, k)
                return
            step = max(1, KNN_CHUNK // len(nodes))
            whole = bool(np.array_equal(nodes, np.arange(len(nodes))))  # slices, no gathers
            for s in range(0, len(nodes), step):  # row blocks: no n x n temporaries
                rows = nodes[s : s + step]
                if whole:
                    e, n = s + len(rows), len(nodes)
                    sub = times[s:e, :n] + times[:n, s:e].T
                else:
                    sub = times[np.ix_(rows, nodes)] + times[np.ix_(nodes, rows)].T
                sub[np.arange(len(rows)), np.arange(s, s + len(rows))] = np.inf
                near = np.argpartition(sub, k - 1, axis=1)[:, :k]
                self.knn[rows] = nodes[near]

    def pairs(self, tour: Tour, kind: str) -> tuple[np.ndarray, np.ndarray]:
        """(i, j) position pairs with 1 <= i < j <= n - 1 for ``two_opt`` or ``swap``."""
        n = tour.n
        if self.full:
            key = ("pairs", n)
            if key not in self._cache:
                iu, ju = np.triu_indices(n - 1, 1)
                self._cache[key] = (iu + 1, ju + 1)
            return self._cache[key]
        a = np.repeat(np.arange(n), self.knn.shape[1])
        q = tour.pos[self.knn[tour.seq[:n]].ravel()]
        if kind == "two_opt":
            i = np.r_[a + 1, q]
            j = np.r_[q, a - 1]
        else:
            i = np.r_[a + 1, a - 1]
            j = np.r_[q, q]
        lo, hi = np.minimum(i, j), np.maximum(i, j)
        ok = (lo >= 1) & (hi <= n - 1) & (lo < hi)
        return lo[ok], hi[ok]

    def inserts(self, tour: Tour, size: int) -> tuple[np.ndarray, np.ndarray]:
        """(i, p): move seq[i..i+size-1] after position p."""
        n = tour.n
        if self.full:
            key = (f"or{size}", n)
            if key not in self._cache:
                gi, gp = np.meshgrid(np.arange(1, n - size + 1), np.arange(n), indexing="ij")
                i, p = gi.ravel(), gp.ravel()
                ok = (p < i - 1) | (p >= i + size)
                self._cache[key] = (i[ok], p[ok])
            return self._cache[key]
        else:
            k = self.knn.shape[1]
            i0 = np.arange(1, max(n - size + 1, 1))
            i = np.repeat(i0, k)
            p1 = tour.pos[self.knn[tour.seq[i0]].ravel()]
            p2 = tour.pos[self.knn[tour.seq[i0 + size - 1]].ravel()] - 1
            i, p = np.r_[i, i], np.r_[p1, p2]
        ok = (p >= 0) & (p <= n - 1) & ((p < i - 1) | (p >= i + size)) & (i + size - 1 <= n - 1)
        return i[ok], p[ok]


def _deltas(
    tour: Tour, nb: Neighbours, kind: str
) -> tuple[np.ndarray, str, np.ndarray, np.ndarray, int]:
    if kind in ("swap", "two_opt"):
        i, j = nb.pairs(tour, kind)
        fn = tour.swap_delta if kind == "swap" else tour.two_opt_delta
        return (fn(i, j) if len(i) else np.empty(0)), kind, i, j, 1
    size = int(kind[-1])
    i, p = nb.inserts(tour, size)
    return (tour.or_opt_delta(i, p, size) if len(i) else np.empty(0)), "or", i, p, size


def _independent(
    delta: np.ndarray, move: str, i: np.ndarray, j: np.ndarray, size: int, n: int, tol: float
) -> list[int]:
    """Improving moves whose spans (plus the neighbour each side) do not overlap, best first.

    A move only rearranges its span and its price depends only on times inside it and on the
    weight after it, so moves on disjoint spans keep their prices when applied together.
    """
    good = np.flatnonzero(delta < -tol)
    good = good[np.argsort(delta[good], kind="stable")][:MULTI_MAX]
    lo, hi = move_span(move, i[good], j[good], size)
    used = np.zeros(n + 2, dtype=bool)
    picked = []
    for k, a, b in zip(good, lo - 1, hi + 1, strict=True):
        if not used[a : b + 1].any():
            used[a : b + 1] = True
            picked.append(int(k))
    return picked


def descend(
    tour: Tour,
    nb: Neighbours,
    kinds: tuple[str, ...],
    rng: np.random.Generator | None,
    deadline: float,
) -> None:
    """Improve ``tour`` in place until no move in ``kinds`` improves it (RVND if ``rng`` is set).

    On granular (large) tours every scan applies all its improving moves on disjoint spans. On
    :class:`~lmpath.planning.legs.LegTimes` a scan that the longest one so far would carry past
    the deadline is not begun (one scan of 20,000 nodes takes about half a second).
    """
    left = list(kinds)
    while left and time.perf_counter() + nb.scan_s < deadline:
        t0 = time.perf_counter()
        k = int(rng.integers(len(left))) if rng is not None else 0
        delta, move, i, j, size = _deltas(tour, nb, left[k])
        tol = 1e-9 * max(1.0, abs(tour.cost))
        if not len(delta) or delta.min() >= -tol:
            left.pop(k)
            if nb.lazy:
                nb.scan_s = max(nb.scan_s, time.perf_counter() - t0)
            continue
        picks = (
            _independent(delta, move, i, j, size, tour.n, tol)
            if not nb.full
            else [int(np.argmin(delta))]
        )
        s = tour.seq.copy()
        for m in picks:
            permute(s, move, int(i[m]), int(j[m]), size)
        tour.set(s)
        left = list(kinds)
        if nb.lazy:
            nb.scan_s = max(nb.scan_s, time.perf_counter() - t0)


def construct(
    times: np.ndarray | LegTimes,
    weights: np.ndarray,
    start: int,
    movable: np.ndarray,
    alpha: float,
    rng: np.random.Generator,
    deadline: float | None = None,
) -> np.ndarray | None:
    """GRASP: pick at random among the best ``alpha`` share of candidates by Smith's ratio.

    None when ``deadline`` passes first (checked every 64 steps).
    """
    if alpha <= 0:
        assert not isinstance(times, LegTimes)
        return greedy_order(times, weights, start, movable)
    left = movable.copy()
    order = np.empty(len(left), dtype=np.int64)
    cur = start
    floor = 1e-12 * max(float(weights[left].max()) if len(left) else 1.0, 1e-300)
    for k in range(len(order)):
        if deadline is not None and not k % 64 and time.perf_counter() >= deadline:
            return None
        score = (weights[left] + floor) / np.maximum(times[cur, left], 1e-9)
        rcl = max(1, int(np.ceil(alpha * len(left))))
        top = np.argpartition(-score, rcl - 1)[:rcl] if rcl < len(left) else np.arange(len(left))
        b = int(top[rng.integers(len(top))])
        cur = int(left[b])
        order[k] = cur
        left = np.delete(left, b)
    return order


def double_bridge(seq: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Swap two random non-overlapping segments of the movable part (start and end stay)."""
    inner = seq[1:-1]
    n = len(inner)
    if n < 4:
        return seq.copy()
    lmax = max(1, int(np.ceil(n / 10)))
    l1, l2 = int(rng.integers(1, lmax + 1)), int(rng.integers(1, lmax + 1))
    l1, l2 = min(l1, n // 2), min(l2, n // 2)
    a = int(rng.integers(0, n - l1 - l2 + 1))
    b = int(rng.integers(a + l1, n - l2 + 1))
    s1, s2 = inner[a : a + l1], inner[b : b + l2]
    new = np.r_[inner[:a], s2, inner[a + l1 : b], s1, inner[b + l2 :]]
    return np.r_[seq[0], new, seq[-1]]


def gils_rvnd(
    times: np.ndarray | LegTimes,
    weights: np.ndarray,
    seq0: np.ndarray,
    *,
    deadline: float,
    rng: np.random.Generator,
    max_restarts: int = 10,
    ils_iterations: int | None = None,
    on_improve: Callable[[float], None] | None = None,
    neighbours: Neighbours | None = None,
    construct_s: float = 0.0,
) -> np.ndarray:
    """Best sequence found; ``seq0`` (start ... end) is the first restart's starting point.

    ``neighbours`` reuses candidate lists already built for the same matrix and nodes;
    ``construct_s`` guesses how long one GRASP construction takes (then it is measured): no
    restart is begun that cannot finish its construction before the deadline.
    """
    movable = seq0[1:-1]
    start, end = int(seq0[0]), int(seq0[-1])
    n = len(movable)
    i_ils = ils_iterations if ils_iterations is not None else min(100, max(n, 1))
    nb = Neighbours(times, movable, start) if neighbours is None else neighbours
    best = seq0.copy()
    best_cost = Tour(times, weights, best).cost
    build_s = construct_s  # how long a construction takes (measured after the first one)
    for r in range(max_restarts):
        if time.perf_counter() + (build_s if r else 0.0) >= deadline:
            break
        if r == 0:
            seq = seq0.copy()
        else:
            alpha = float(rng.choice(ALPHAS[1:]))
            t0 = time.perf_counter()
            lazy = isinstance(times, LegTimes)  # the dense path keeps its old rule
            order = construct(
                times, weights, start, movable, alpha, rng, deadline if lazy else None
            )
            if order is None:  # the clock ran out while building: no restart from it
                break
            build_s = time.perf_counter() - t0
            seq = np.r_[start, order, end]
        tour = Tour(times, weights, seq)
        descend(tour, nb, NEIGHBOURHOODS, rng, deadline)
        local, local_cost = tour.seq.copy(), tour.cost
        it = 0
        while it < i_ils and time.perf_counter() < deadline:
            tour.set(double_bridge(local, rng))
            descend(tour, nb, NEIGHBOURHOODS, rng, deadline)
            if tour.cost < local_cost - 1e-9 * max(1.0, abs(local_cost)):
                local, local_cost, it = tour.seq.copy(), tour.cost, 0
            else:
                it += 1
        if local_cost < best_cost - 1e-9 * max(1.0, abs(best_cost)):
            best, best_cost = local, local_cost
            if on_improve is not None:
                on_improve(best_cost)
    return best
