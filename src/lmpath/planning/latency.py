"""Weighted latency on a time matrix: evaluation, subsequence concatenation, greedy and local search.

A subsequence s = (s_1, ..., s_k) started at time 0 carries its duration ``T`` (s_1 to s_k), its
weight ``W`` (sum of w) and its cost ``C = sum_l w_{s_l} * (arrival at s_l)``. Flying s then u,
with the leg time t from the last node of s to the first of u, gives (Silva et al. 2012, weighted)::

    T = T_s + t + T_u,   W = W_s + W_u,   C = C_s + W_u * (T_s + t) + C_u

since every node of u arrives ``T_s + t`` later than it would alone. On the current tour the data of
every forward or reversed subsequence come in O(1) from prefix sums, so a whole neighbourhood is
evaluated in one vectorised expression (see :class:`Tour`).

The tour is held as ``start, ..., end`` where ``end`` is an extra node: a copy of the start with
weight 1 when the return counts (the TSPLIB MLP), or a zero-time, zero-weight sink otherwise.
"""

from __future__ import annotations

import numpy as np

Seg = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # T, W, C, first, last


def latency_cost(
    times: np.ndarray, weights: np.ndarray, order: np.ndarray, start: int = 0
) -> float:
    """sum_i w_i t_i of visiting ``order`` from ``start`` (the return leg not counted).

    Examples
    --------
    >>> t = np.array([[0, 1, 3], [1, 0, 1], [3, 1, 0]], float)
    >>> latency_cost(t, np.array([0, 1, 2.0]), np.array([1, 2]))
    5.0
    """
    seq = np.r_[start, np.asarray(order, dtype=np.int64)]
    arrive = np.cumsum(times[seq[:-1], seq[1:]])
    return float(np.dot(weights[seq[1:]], arrive))


def extend(
    times: np.ndarray, weights: np.ndarray, start: int, count_return: bool
) -> tuple[np.ndarray, np.ndarray, int]:
    """The matrix and weights with the ``end`` node appended (its index is returned)."""
    n = len(times)
    t = np.zeros((n + 1, n + 1))
    t[:n, :n] = times
    w = np.r_[np.asarray(weights, dtype=float), 0.0]
    w[start] = 0.0
    if count_return:
        t[:n, n] = times[:, start]
        w[n] = 1.0
    return t, w, n


class Tour:
    """A sequence ``seq`` (start first, end node last) with the prefix sums for O(1) subsequences."""

    def __init__(self, times: np.ndarray, weights: np.ndarray, seq: np.ndarray) -> None:
        self.t = times
        self.w = weights
        self.set(seq)

    def set(self, seq: np.ndarray) -> None:
        """Replace the sequence and recompute the prefix sums (O(n))."""
        self.seq = np.asarray(seq, dtype=np.int64)
        s = self.seq
        self.pos = np.empty(len(self.t), dtype=np.int64)
        self.pos[s] = np.arange(len(s))
        fw = np.r_[0.0, np.cumsum(self.t[s[:-1], s[1:]])]
        bw = np.r_[0.0, np.cumsum(self.t[s[1:], s[:-1]])]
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

    def fwd(self, i: np.ndarray, j: np.ndarray) -> Seg:
        """Data of the forward subsequences seq[i..j] (i <= j)."""
        w = self.Wc[j + 1] - self.Wc[i]
        c = (self.WF[j + 1] - self.WF[i]) - self.F[i] * w
        return self.F[j] - self.F[i], w, c, self.seq[i], self.seq[j]

    def rev(self, i: np.ndarray, j: np.ndarray) -> Seg:
        """Data of the reversed subsequences seq[j..i] (flown from j down to i)."""
        w = self.Wc[j + 1] - self.Wc[i]
        c = self.B[j] * w - (self.WB[j + 1] - self.WB[i])
        return self.B[j] - self.B[i], w, c, self.seq[j], self.seq[i]

    def cat(self, *segs: Seg) -> np.ndarray:
        """Cost of flying the subsequences one after another."""
        T, W, C, _, last = segs[0]
        for T2, W2, C2, first2, last2 in segs[1:]:
            gap = T + self.t[last, first2]
            C = C + W2 * gap + C2
            T, W, last = gap + T2, W + W2, last2
        return C

    # -- neighbourhoods: each returns (delta, i, j) of the best move, delta < 0 if improving ----

    def best_two_opt(self, i: np.ndarray, j: np.ndarray) -> tuple[float, int, int]:
        """Reverse seq[i..j] for candidate pairs 1 <= i < j < n."""
        if not len(i):
            return 0.0, 0, 0
        z = np.zeros_like(i)
        new = self.cat(self.fwd(z, i - 1), self.rev(i, j), self.fwd(j + 1, z + self.n))
        k = int(np.argmin(new))
        return float(new[k]) - self.cost, int(i[k]), int(j[k])

    def best_swap(self, i: np.ndarray, j: np.ndarray) -> tuple[float, int, int]:
        """Swap seq[i] and seq[j] for candidate pairs 1 <= i < j < n."""
        if not len(i):
            return 0.0, 0, 0
        z = np.zeros_like(i)
        end = z + self.n
        adj = j == i + 1
        new = np.empty(len(i))
        a, b = adj, ~adj
        if a.any():
            ia, ja = i[a], j[a]
            new[a] = self.cat(
                self.fwd(z[a], ia - 1), self.fwd(ja, ja), self.fwd(ia, ia), self.fwd(ja + 1, end[a])
            )
        if b.any():
            ib, jb = i[b], j[b]
            new[b] = self.cat(
                self.fwd(z[b], ib - 1),
                self.fwd(jb, jb),
                self.fwd(ib + 1, jb - 1),
                self.fwd(ib, ib),
                self.fwd(jb + 1, end[b]),
            )
        k = int(np.argmin(new))
        return float(new[k]) - self.cost, int(i[k]), int(j[k])

    def best_or_opt(self, i: np.ndarray, p: np.ndarray, size: int) -> tuple[float, int, int]:
        """Move seq[i..i+size-1] to just after position p (p < i - 1 or p >= i + size)."""
        if not len(i):
            return 0.0, 0, 0
        z = np.zeros_like(i)
        end = z + self.n
        e = i + size - 1
        new = np.empty(len(i))
        before = p < i
        if before.any():
            ib, pb, eb = i[before], p[before], e[before]
            new[before] = self.cat(
                self.fwd(z[before], pb),
                self.fwd(ib, eb),
                self.fwd(pb + 1, ib - 1),
                self.fwd(eb + 1, end[before]),
            )
        after = ~before
        if after.any():
            ia, pa, ea = i[after], p[after], e[after]
            new[after] = self.cat(
                self.fwd(z[after], ia - 1),
                self.fwd(ea + 1, pa),
                self.fwd(ia, ea),
                self.fwd(pa + 1, end[after]),
            )
        k = int(np.argmin(new))
        return float(new[k]) - self.cost, int(i[k]), int(p[k])

    def apply(self, move: str, i: int, j: int, size: int = 1) -> None:
        """Apply a move found by one of the ``best_*`` methods."""
        s = self.seq.copy()
        if move == "two_opt":
            s[i : j + 1] = s[i : j + 1][::-1]
        elif move == "swap":
            s[i], s[j] = s[j], s[i]
        else:  # or-opt: j is the insertion position p
            seg = s[i : i + size]
            rest = np.r_[s[:i], s[i + size :]]
            at = j + 1 if j < i else j + 1 - size
            s = np.r_[rest[:at], seg, rest[at:]]
        self.set(s)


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
