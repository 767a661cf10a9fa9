"""Leg times computed on demand: the min-time search on 10,000-20,000 waypoints without a matrix.

On a fence with few no-fly zones almost every leg is straight, so its time follows from the two
end points: ``d / v`` plus the dwell and turn paid when leaving a waypoint. :class:`LegTimes`
answers ``t[a, b]`` for index arrays exactly as the dense time matrix of
:class:`~lmpath.planning.problem.PlanningProblem` would (the same float operations in the same
dtype, the routed legs from the sparse :class:`~lmpath.planning.visibility.BlockedLegs`), with the
solvers' zero-time end node appended, in O(m) memory. The search of
:mod:`lmpath.planning.search` indexes it like the matrix; its neighbour lists come from a k-d tree
(:meth:`LegTimes.nearest`) and its greedy start from :func:`greedy_order_lazy`, in O(m log m) for
a prior whose weights vary little between neighbours.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from scipy.spatial import cKDTree

    from lmpath.planning.problem import PlanningProblem

#: Nearest candidates of the greedy's first k-d tree query (x8 per retry up to ``GREEDY_KMAX``,
#: then the step scans every node left).
GREEDY_K0 = 16
GREEDY_KMAX = 1024
#: Extra candidates fetched per node for the neighbour lists, re-ranked by the leg times.
KNN_EXTRA = 8


class LegTimes:
    """The (m + 2) x (m + 2) leg-time "matrix" of a problem, launch first, end node last.

    Indexing ``t[a, b]`` with integers or broadcastable integer arrays returns the entries of
    :attr:`PlanningProblem.time_s` (bit for bit, in :attr:`PlanningProblem.dtype`), with a last
    row and column of zeros: the solvers' end node, a zero-time sink (the return is not counted).
    """

    ndim = 2

    def __init__(self, problem: PlanningProblem) -> None:
        self.xy = np.vstack([np.asarray(problem.nodes_xy, dtype=np.float64), np.zeros((1, 2))])
        n = len(self.xy)
        self._x, self._y = self.xy[:, 0].copy(), self.xy[:, 1].copy()
        self.end = n - 1
        self.dtype = problem.dtype
        self.speed = float(problem.speed_m_s)
        leave = np.where(np.arange(n) == 0, 0.0, problem.dwell_s + problem.turn_penalty_s)
        leave[self.end] = 0.0
        self.leave = leave
        b = problem.blocked
        self._keys = b.keys
        self._n = b.n
        tp = problem.turn_penalty_s
        fwd = b.length / self.speed + leave[b.i] + tp * b.n_ij
        rev = b.length / self.speed + leave[b.j] + tp * b.n_ji
        self._fwd = fwd.astype(self.dtype)
        self._rev = rev.astype(self.dtype)
        self._lo = np.zeros(n, dtype=bool)  # nodes that are the lower end of a routed leg
        self._hi = np.zeros(n, dtype=bool)
        self._lo[b.i] = True
        self._hi[b.j] = True
        self._tree: cKDTree | None = None  # scipy.spatial is imported when first needed

    @property
    def shape(self) -> tuple[int, int]:
        """(m + 2, m + 2)."""
        return (len(self.xy), len(self.xy))

    def __len__(self) -> int:
        return len(self.xy)

    def finite(self) -> bool:
        """True when every leg time is finite and non-negative (checked in O(m + blocked))."""
        return bool(
            np.isfinite(self.xy).all()
            and np.isfinite(self._fwd).all()
            and np.isfinite(self._rev).all()
            and (self._fwd >= 0).all()
            and (self._rev >= 0).all()
            and self.speed > 0
            and (self.leave >= 0).all()
        )

    def straight(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Straight-leg times a -> b (broadcast), in the matrix's dtype and rounding."""
        dx = (self._x[a] - self._x[b]).astype(self.dtype)
        dy = (self._y[a] - self._y[b]).astype(self.dtype)
        d = np.hypot(dx, dy)
        d /= self.speed
        out: np.ndarray = (d + self.leave[a]).astype(self.dtype)
        return out

    def __getitem__(self, key: tuple[Any, ...]) -> np.ndarray:
        a = np.asarray(key[0], dtype=np.int64)
        b = np.asarray(key[1], dtype=np.int64)
        out = np.asarray(self.straight(a, b))
        if len(self._keys):
            a_, b_ = np.broadcast_arrays(a, b)
            lo, hi = np.minimum(a_, b_), np.maximum(a_, b_)
            maybe = self._lo[lo] & self._hi[hi]  # both ends on some routed leg
            if maybe.any():
                q = lo[maybe] * self._n + hi[maybe]
                pos = np.minimum(np.searchsorted(self._keys, q), len(self._keys) - 1)
                hit = self._keys[pos] == q
                sub = out[maybe]
                rev = (a_[maybe] > b_[maybe])[hit]
                sub[hit] = np.where(rev, self._rev[pos[hit]], self._fwd[pos[hit]])
                out[maybe] = sub
        zero = (a == b) | (a == self.end) | (b == self.end)
        if zero.any():
            out = np.where(zero, self.dtype(0), out)
        return out

    def routed_nodes(self) -> np.ndarray:
        """(m + 2,) True for the nodes at an end of some routed (not straight) leg."""
        out: np.ndarray = self._lo | self._hi
        return out

    def row(self, i: int, j: np.ndarray, routed: np.ndarray | None = None) -> np.ndarray:
        """``self[i, j]`` for one node ``i`` and waypoint nodes ``j`` (not the end node): the
        straight legs inline when ``i`` is on no routed leg (``routed``: :meth:`routed_nodes`)."""
        if routed is None or routed[i] or i == self.end:
            return self[i, j]
        dx = (self._x[j] - self._x[i]).astype(self.dtype)
        dy = (self._y[j] - self._y[i]).astype(self.dtype)
        d = np.hypot(dx, dy)
        d /= self.speed
        out: np.ndarray = (d + self.leave[i]).astype(self.dtype)
        out[j == i] = 0.0
        return out

    def tree(self) -> cKDTree:
        """A k-d tree over the launch and the waypoints (built once)."""
        from scipy.spatial import cKDTree

        if self._tree is None:
            self._tree = cKDTree(self.xy[:-1])
        return self._tree

    def nearest(self, nodes: np.ndarray, k: int) -> np.ndarray:
        """(len(nodes), k): for each node, the k others of ``nodes`` with the least t[i,j] + t[j,i].

        Candidates are the ``k + KNN_EXTRA`` nearest by straight distance, re-ranked by the leg
        times (a routed leg counts as long as it is flown). ``nodes`` are indices below the end node.
        """
        from scipy.spatial import cKDTree

        nodes = np.asarray(nodes, dtype=np.int64)
        whole = len(nodes) == len(self.xy) - 1
        tree = self.tree() if whole else cKDTree(self.xy[nodes])
        q = min(k + 1 + KNN_EXTRA, len(nodes))
        _, idx = tree.query(self.xy[nodes], k=q)
        idx = np.asarray(idx).reshape(len(nodes), q)
        cand = nodes[idx]
        rows = nodes[:, None]
        sym = self[rows, cand].astype(np.float64) + self[cand, rows]
        sym[cand == rows] = np.inf
        pick = np.argsort(sym, axis=1, kind="stable")[:, :k]
        out: np.ndarray = np.take_along_axis(cand, pick, axis=1)
        return out


def greedy_order_lazy(
    times: LegTimes,
    weights: np.ndarray,
    start: int,
    nodes: np.ndarray,
    deadline: float | None = None,
) -> np.ndarray:
    """:func:`~lmpath.planning.latency.greedy_order` on leg times, with k-d tree candidates.

    Each step takes the node with the most weight per second of travel, as the dense greedy does
    (the same node, ties to the lowest index). It looks among the ``GREEDY_K0`` nearest nodes
    (then 8x, 64x as many): when the best of those beats what any farther node could reach (at
    least as slow to reach, at most the heaviest weight left), it is the answer; else every node
    left is scanned, as the dense step does. Past ``deadline`` the nodes left are appended along a space-filling
    curve (:func:`curve_order`), so that a route exists when the time is up.
    """
    from scipy.spatial import cKDTree

    ids = np.asarray(nodes, dtype=np.int64).copy()  # nodes left, ascending as in the dense rule
    order = np.empty(len(ids), dtype=np.int64)
    if not len(ids):
        return order
    w = np.asarray(weights, dtype=np.float64)
    floor = 1e-12 * max(float(w[ids].max()), 1e-300)
    alive = np.zeros(len(times), dtype=bool)
    alive[ids] = True
    by_w = ids[np.argsort(-w[ids], kind="stable")]  # heaviest first
    top = 0
    xy = times.xy
    routed = times.routed_nodes()
    tree_ids = ids.copy()
    tree = cKDTree(xy[tree_ids])
    gone_in_tree = 0
    cur = start
    k0 = min(GREEDY_K0, len(ids))
    for k in range(len(order)):
        if deadline is not None and not k % 64 and time.perf_counter() >= deadline:
            order[k:] = ids[curve_order(xy[ids], xy[cur])]
            return order
        while not alive[by_w[top]]:
            top += 1
        w_max = w[by_w[top]] + floor
        nxt = -1
        kk = k0
        while nxt < 0 and kk < len(ids) and kk <= GREEDY_KMAX:
            kq = min(kk, len(tree_ids))
            dist, idx = tree.query(xy[cur], k=kq)
            cand = tree_ids[np.atleast_1d(idx)]
            c = np.sort(cand[alive[cand]])
            if len(c):
                t = times.row(cur, c, routed)
                score = (w[c] + floor) / np.maximum(t, 1e-9)
                b = int(np.argmax(score))
                r = float(np.atleast_1d(dist)[-1])
                t_far = (r / times.speed + times.leave[cur]) * (1.0 - 1e-5)
                if score[b] > w_max / max(t_far, 1e-9):
                    nxt = int(c[b])
            kk *= 8
        if nxt < 0:  # the dense step, on the nodes left
            t = times.row(cur, ids, routed)
            score = (w[ids] + floor) / np.maximum(t, 1e-9)
            nxt = int(ids[int(np.argmax(score))])
        order[k] = nxt
        alive[nxt] = False
        ids = np.delete(ids, np.searchsorted(ids, nxt))
        cur = nxt
        gone_in_tree += 1
        if gone_in_tree * 2 > len(tree_ids) and len(tree_ids) > 4 * GREEDY_K0:
            tree_ids = ids.copy()
            tree = cKDTree(xy[tree_ids])
            gone_in_tree = 0
    return order


def curve_order(xy: np.ndarray, near: np.ndarray, bits: int = 16) -> np.ndarray:
    """Indices of ``xy`` along a Hilbert curve, starting at the point nearest ``near``.

    O(m log m); a fallback order when the time runs out before the greedy finishes.

    Examples
    --------
    >>> xy = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]])
    >>> curve_order(xy, np.array([0.0, 0.0])).tolist()
    [0, 1, 2, 3]
    """
    if not len(xy):
        return np.empty(0, dtype=np.int64)
    lo = xy.min(axis=0)
    span = max(float((xy.max(axis=0) - lo).max()), 1e-9)
    side = (1 << bits) - 1
    p = np.round((xy - lo) / span * side).astype(np.int64)
    x, y = p[:, 0].copy(), p[:, 1].copy()
    d = np.zeros(len(xy), dtype=np.int64)
    s = 1 << (bits - 1)
    while s > 0:
        rx = (x & s) > 0
        ry = (y & s) > 0
        d += s * s * ((3 * rx) ^ ry)
        # rotate the quadrant
        flip = ~ry & rx
        x = np.where(flip, side - x, x)
        y = np.where(flip, side - y, y)
        swap = ~ry
        x, y = np.where(swap, y, x), np.where(swap, x, y)
        s >>= 1
    seq = np.argsort(d, kind="stable")
    first = int(np.argmin(np.hypot(*(xy[seq] - near).T)))
    return np.r_[seq[first:], seq[:first][::-1]].astype(np.int64)
