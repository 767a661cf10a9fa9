"""Weighted latency on a time matrix: evaluation, subsequence concatenation, greedy and local search.

A subsequence s = (s_1, ..., s_k) started at time 0 carries its duration ``T`` (s_1 to s_k), its
weight ``W`` (sum of w) and its cost ``C = sum_l w_{s_l} * (arrival at s_l)``. Flying s then u,
with the leg time t from the last node of s to the first of u, gives (Silva et al. 2012, weighted)::

    T = T_s + t + T_u,   W = W_s + W_u,   C = C_s + W_u * (T_s + t) + C_u

since every node of u arrives ``T_s + t`` later than it would alone. A move cuts the tour into
blocks and re-concatenates them, so its price is sum(block weight * shift of the block's arrival
times); on the current tour every such term comes in O(1) from prefix sums of the forward and
backward leg times and of the weights (see :class:`Tour`), and a whole neighbourhood is priced in
one vectorised expression.

The tour is held as ``start, ..., end`` where ``end`` is an extra node: a copy of the start with
weight 1 when the return counts (the TSPLIB MLP), or a zero-time, zero-weight sink otherwise.
"""

from __future__ import annotations

import numpy as np

from lmpath.planning.legs import LegTimes


def latency_cost(
    times: np.ndarray | LegTimes, weights: np.ndarray, order: np.ndarray, start: int = 0
) -> float:
    """sum_i w_i t_i of visiting ``order`` from ``start`` (the return leg not counted).

    Examples
    --------
    >>> t = np.array([[0, 1, 3], [1, 0, 1], [3, 1, 0]], float)
    >>> latency_cost(t, np.array([0, 1, 2.0]), np.array([1, 2]))
    5.0
    """
    seq = np.r_[start, np.asarray(order, dtype=np.int64)]
    arrive = np.cumsum(times[seq[:-1], seq[1:]], dtype=np.float64)
    return float(np.dot(weights[seq[1:]], arrive))


def extend(
    times: np.ndarray | LegTimes, weights: np.ndarray, start: int, count_return: bool
) -> tuple[np.ndarray | LegTimes, np.ndarray, int]:
    """The matrix and weights with the ``end`` node appended (its index is returned).

    Without the return, a ``times`` that is the top-left block of a buffer whose extra last row
    and column are zero (:attr:`PlanningProblem.time_s`) is extended by that buffer, not copied.
    :class:`~lmpath.planning.legs.LegTimes` has its end node already (``weights`` are given
    without it).
    """
    if isinstance(times, LegTimes):
        if count_return:
            raise ValueError("on-demand leg times have a zero-time end node: no return leg")
        w = np.r_[np.asarray(weights, dtype=float), 0.0]
        w[start] = 0.0
        return times, w, times.end
    n = len(times)
    w = np.r_[np.asarray(weights, dtype=float), 0.0]
    w[start] = 0.0
    base = times.base
    if (
        not count_return
        and isinstance(base, np.ndarray)
        and base.shape == (n + 1, n + 1)
        and base.dtype == times.dtype
        and times.strides == base.strides
        and times.__array_interface__["data"][0] == base.__array_interface__["data"][0]
        and not base[n].any()
        and not base[:, n].any()
    ):
        return base, w, n
    t = np.zeros((n + 1, n + 1), dtype=np.result_type(times, np.float32))
    t[:n, :n] = times
    if count_return:
        t[:n, n] = times[:, start]
        w[n] = 1.0
    return t, w, n


class Tour:
    """A sequence ``seq`` (start first, end node last) with the prefix sums for O(1) move prices."""

    def __init__(self, times: np.ndarray | LegTimes, weights: np.ndarray, seq: np.ndarray) -> None:
        self.t = times
        self.w = weights
        self.set(seq)

    def set(self, seq: np.ndarray) -> None:
        """Replace the sequence and recompute the prefix sums (O(n))."""
        self.seq = np.asarray(seq, dtype=np.int64)
        s = self.seq
        self.pos = np.empty(len(self.t), dtype=np.int64)
        self.pos[s] = np.arange(len(s))
        fw = np.r_[0.0, np.cumsum(self.t[s[:-1], s[1:]], dtype=np.float64)]
        bw = np.r_[0.0, np.cumsum(self.t[s[1:], s[:-1]], dtype=np.float64)]
        ws = self.w[s]
        self.F, self.B = fw, bw
        # cumulative sums with a leading 0 so that index i - 1 = -1 maps to entry 0
        self.Wc = np.r_[0.0, np.cumsum(ws)]
        self.WF = np.r_[0.0, np.cumsum(ws * fw)]
        self.WB = np.r_[0.0, np.cumsum(ws * bw)]

    @property
    def cost(self) -> float:
        """Cost of the whole sequence."""
        return float(self.WF[-1])

    @property
    def n(self) -> int:
        """Position of the end node (= number of movable nodes + 1)."""
        return len(self.seq) - 1

    # -- neighbourhoods: each returns (delta, i, j) of the best move, delta < 0 if improving ----
    # The deltas below are the concatenation rule written out: a move shifts the arrival time of
    # each block of the tour by a constant, so the cost changes by sum(block weight * shift).

    @staticmethod
    def _pick(delta: np.ndarray, i: np.ndarray, j: np.ndarray) -> tuple[float, int, int]:
        k = int(np.argmin(delta))
        return float(delta[k]), int(i[k]), int(j[k])

    def best_two_opt(self, i: np.ndarray, j: np.ndarray) -> tuple[float, int, int]:
        """Reverse seq[i..j] for candidate pairs 1 <= i < j < n."""
        if not len(i):
            return 0.0, 0, 0
        return self._pick(self.two_opt_delta(i, j), i, j)

    def best_swap(self, i: np.ndarray, j: np.ndarray) -> tuple[float, int, int]:
        """Swap seq[i] and seq[j] for candidate pairs 1 <= i < j < n."""
        if not len(i):
            return 0.0, 0, 0
        return self._pick(self.swap_delta(i, j), i, j)

    def best_or_opt(self, i: np.ndarray, p: np.ndarray, size: int) -> tuple[float, int, int]:
        """Move seq[i..i+size-1] to just after position p (p < i - 1 or p >= i + size)."""
        if not len(i):
            return 0.0, 0, 0
        return self._pick(self.or_opt_delta(i, p, size), i, p)

    def two_opt_delta(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """Cost change of reversing seq[i..j]."""
        F, B, Wc, s, t = self.F, self.B, self.Wc, self.seq, self.t
        w_r = Wc[j + 1] - Wc[i]
        head = F[i - 1] + t[s[i - 1], s[j]]
        new_r = w_r * (head + B[j]) - (self.WB[j + 1] - self.WB[i])
        old_r = self.WF[j + 1] - self.WF[i]
        shift_d = head + B[j] - B[i] + t[s[i], s[j + 1]] - F[j + 1]
        return new_r - old_r + (Wc[-1] - Wc[j + 1]) * shift_d

    def swap_delta(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """Cost change of swapping seq[i] and seq[j] (i < j)."""
        F, Wc, s, t, w = self.F, self.Wc, self.seq, self.t, self.w
        si, sj = s[i], s[j]
        adj = j == i + 1
        arr_j = F[i - 1] + t[s[i - 1], sj]
        shift_m = arr_j + t[sj, s[i + 1]] - F[i + 1]  # block i+1..j-1 (empty when adjacent)
        w_m = np.where(adj, 0.0, Wc[j] - Wc[i + 1])
        arr_i = np.where(adj, arr_j + t[sj, si], F[j - 1] + shift_m + t[s[j - 1], si])
        shift_d = arr_i + t[si, s[j + 1]] - F[j + 1]
        delta = (
            w[sj] * (arr_j - F[j])
            + w_m * shift_m
            + w[si] * (arr_i - F[i])
            + (Wc[-1] - Wc[j + 1]) * shift_d
        )
        return np.asarray(delta)

    def or_opt_delta(self, i: np.ndarray, p: np.ndarray, size: int) -> np.ndarray:
        """Cost change of moving seq[i..i+size-1] to just after position p."""
        F, Wc, s, t = self.F, self.Wc, self.seq, self.t
        e = i + size - 1
        w_s = Wc[e + 1] - Wc[i]
        t_in = t[s[p], s[i]]  # edge into the moved block
        t_out = t[s[e], s[p + 1]]  # edge out of it
        t_gap = t[s[i - 1], s[e + 1]]  # edge closing the hole it leaves
        before = p < i
        # moved earlier: blocks A=[0..p], S, B=[p+1..i-1], D=[e+1..]
        sh_s1 = F[p] + t_in - F[i]
        sh_b1 = sh_s1 + F[e] + t_out - F[p + 1]
        sh_d1 = F[i - 1] + sh_b1 + t_gap - F[e + 1]
        d1 = w_s * sh_s1 + (Wc[i] - Wc[p + 1]) * sh_b1 + (Wc[-1] - Wc[e + 1]) * sh_d1
        # moved later: blocks A=[0..i-1], B=[e+1..p], S, D=[p+1..]
        sh_b2 = F[i - 1] + t_gap - F[e + 1]
        sh_s2 = F[p] + sh_b2 + t_in - F[i]
        sh_d2 = F[e] + sh_s2 + t_out - F[p + 1]
        d2 = (Wc[p + 1] - Wc[e + 1]) * sh_b2 + w_s * sh_s2 + (Wc[-1] - Wc[p + 1]) * sh_d2
        return np.where(before, d1, d2)

    def apply(self, move: str, i: int, j: int, size: int = 1) -> None:
        """Apply a move found by one of the ``best_*`` methods."""
        s = self.seq.copy()
        permute(s, move, i, j, size)
        self.set(s)


def move_span(move: str, i: np.ndarray, j: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """First and last positions a move rearranges (it reads one more on each side)."""
    if move != "or":
        return i, j
    e = i + size - 1
    return np.where(j < i, j + 1, i), np.where(j < i, e, j)


def permute(s: np.ndarray, move: str, i: int, j: int, size: int = 1) -> None:
    """Rearrange ``s`` in place by a move; only positions in its :func:`move_span` change."""
    if move == "two_opt":
        s[i : j + 1] = s[i : j + 1][::-1].copy()
    elif move == "swap":
        s[i], s[j] = s[j], s[i]
    elif j < i:  # or-opt, block moved earlier to just after position j
        s[j + 1 : i + size] = np.r_[s[i : i + size], s[j + 1 : i]]
    else:  # or-opt, block moved later
        s[i : j + 1] = np.r_[s[i + size : j + 1], s[i : i + size]]


def greedy_order(
    times: np.ndarray, weights: np.ndarray, start: int, nodes: np.ndarray
) -> np.ndarray:
    """Greedy by Smith's ratio: next the node with the most weight per second of travel.

    Zero-weight nodes are taken nearest-first once nothing weighted is left.
    """
    left = np.asarray(nodes, dtype=np.int64).copy()
    order = np.empty(len(left), dtype=np.int64)
    cur = start
    w = weights
    floor = 1e-12 * max(float(w[left].max()) if len(left) else 1.0, 1e-300)
    for k in range(len(order)):
        t = times[cur, left]
        score = (w[left] + floor) / np.maximum(t, 1e-9)
        b = int(np.argmax(score))
        cur = int(left[b])
        order[k] = cur
        left = np.delete(left, b)
    return order
