"""Prices of the moves between two routes of a fleet, from each route's prefix sums.

Every route is a :class:`~lmpath.planning.latency.Tour` ``start_k, ..., sink`` on one extended
matrix whose last node is a zero-time, zero-weight sink, so the cost of a fleet is the sum of its
tours' costs (the drones fly at the same time, each from its own clock zero). A move between
routes A and B shifts blocks of both tours by constants, so its price is, as in
:mod:`lmpath.planning.latency`, sum(block weight * shift), read in O(1) from ``F`` (arrival times)
and ``Wc`` (cumulative weights) and priced for a whole neighbourhood in one numpy expression.

relocate
    Node at position ``a`` of A moved to just after position ``b`` of B.
swap
    Node at ``a`` of A and node at ``b`` of B exchanged.
cross
    The tails after ``a`` of A and after ``b`` of B exchanged (2-opt*).
"""

from __future__ import annotations

import numpy as np

from lmpath.planning.latency import Tour


def _after(tour: Tour, k: np.ndarray) -> np.ndarray:
    """Weight strictly after position ``k``."""
    return np.asarray(tour.Wc[-1] - tour.Wc[k + 1])


def relocate_deltas(a_t: Tour, b_t: Tour) -> np.ndarray:
    """(nA - 1, nB) cost change of moving A's node at position a (1..nA-1) after B's position b."""
    s, t, w, F = a_t.seq, a_t.t, a_t.w, a_t.F
    a = np.arange(1, a_t.n)
    if not len(a):
        return np.empty((0, b_t.n))
    u = s[a]
    rem = -w[u] * F[a] - _after(a_t, a) * (F[a + 1] - F[a - 1] - t[s[a - 1], s[a + 1]])
    sb, Fb = b_t.seq, b_t.F
    b = np.arange(b_t.n)
    t_in = t[np.ix_(sb[b], u)].T  # (a, b): leg B[b] -> u
    t_out = t[np.ix_(u, sb[b + 1])]  # (a, b): leg u -> B[b+1]
    ins = w[u][:, None] * (Fb[b][None, :] + t_in) + _after(b_t, b)[None, :] * (
        t_in + t_out - t[sb[b], sb[b + 1]][None, :]
    )
    return np.asarray(rem[:, None] + ins)


def _replace_delta(x_t: Tour, a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(len(a), len(v)) cost change of X when its node at position a is replaced by node v."""
    s, t, w, F = x_t.seq, x_t.t, x_t.w, x_t.F
    u, prev, nxt = s[a], s[a - 1], s[a + 1]
    t_pv = t[np.ix_(prev, v)]
    t_vn = t[np.ix_(v, nxt)].T
    shift = t_pv + t_vn - (t[prev, u] + t[u, nxt])[:, None]
    return np.asarray(
        w[v][None, :] * (F[a - 1][:, None] + t_pv)
        - (w[u] * F[a])[:, None]
        + _after(x_t, a)[:, None] * shift
    )


def swap_deltas(a_t: Tour, b_t: Tour) -> np.ndarray:
    """(nA - 1, nB - 1) cost change of exchanging A's node at a (1..) with B's node at b (1..)."""
    a, b = np.arange(1, a_t.n), np.arange(1, b_t.n)
    if not len(a) or not len(b):
        return np.empty((len(a), len(b)))
    da = _replace_delta(a_t, a, b_t.seq[b])
    db = _replace_delta(b_t, b, a_t.seq[a])
    return np.asarray(da + db.T)


def cross_deltas(a_t: Tour, b_t: Tour) -> np.ndarray:
    """(nA, nB) cost change of exchanging the tail after A's position a with B's after b."""
    t = a_t.t
    sa, sb, Fa, Fb = a_t.seq, b_t.seq, a_t.F, b_t.F
    a, b = np.arange(a_t.n), np.arange(b_t.n)
    shift_b = Fa[a][:, None] + t[np.ix_(sa[a], sb[b + 1])] - Fb[b + 1][None, :]
    shift_a = Fb[b][None, :] + t[np.ix_(sb[b], sa[a + 1])].T - Fa[a + 1][:, None]
    return np.asarray(_after(b_t, b)[None, :] * shift_b + _after(a_t, a)[:, None] * shift_a)


def apply_move(
    a_seq: np.ndarray, b_seq: np.ndarray, move: str, i: int, j: int
) -> tuple[np.ndarray, np.ndarray]:
    """New sequences of A and B after a move found by the ``*_deltas`` functions.

    ``i, j`` are the matrix indices the delta array was read at (relocate: ``a = i + 1``,
    ``b = j``; swap: ``a = i + 1, b = j + 1``; cross: ``a = i, b = j``).
    """
    if move == "relocate":
        a, b = i + 1, j
        u = a_seq[a]
        return np.delete(a_seq, a), np.insert(b_seq, b + 1, u)
    if move == "swap":
        a, b = i + 1, j + 1
        na, nb = a_seq.copy(), b_seq.copy()
        na[a], nb[b] = b_seq[b], a_seq[a]
        return na, nb
    a, b = i, j
    return np.r_[a_seq[: a + 1], b_seq[b + 1 :]], np.r_[b_seq[: b + 1], a_seq[a + 1 :]]
