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

On large fleets a dense (nA, nB) array per route pair and move costs seconds (5,000 x 5,000
entries at 10,000 nodes); there :func:`candidate_pairs` lists only the moves that create an edge
to one of a node's nearest neighbours (:func:`nearest`, built once per solve) and
:func:`pair_deltas` prices just those, as :mod:`lmpath.planning.search` does inside a route.
"""

from __future__ import annotations

import numpy as np

from lmpath.planning.latency import Tour

KNN_CHUNK = 4_000_000  # matrix entries per block when the nearest neighbours are found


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


def nearest(t: np.ndarray, k: int) -> np.ndarray:
    """(n, k) every node's ``k`` nearest others by t[i, j] + t[j, i], nearest first.

    Built in row blocks (no n x n temporaries).

    >>> nearest(np.array([[0, 1, 5], [1, 0, 2], [5, 2, 0]], float), 2).tolist()
    [[1, 2], [0, 2], [1, 0]]
    """
    n = len(t)
    k = min(k, n - 1)
    out = np.empty((n, k), dtype=np.int64)
    step = max(1, KNN_CHUNK // max(n, 1))
    for s in range(0, n, step):
        e = min(n, s + step)
        sub = t[s:e, :] + t[:, s:e].T
        sub[np.arange(e - s), np.arange(s, e)] = np.inf
        near = np.argpartition(sub, k - 1, axis=1)[:, :k]
        order = np.argsort(np.take_along_axis(sub, near, axis=1), axis=1, kind="stable")
        out[s:e] = np.take_along_axis(near, order, axis=1)
    return out


def candidate_pairs(
    a_t: Tour, b_t: Tour, near: np.ndarray, kind: str
) -> tuple[np.ndarray, np.ndarray]:
    """(i, j) indices, as the ``*_deltas`` arrays read them, of the moves that make a near edge.

    relocate: A's node next to (before or after) one of its neighbours in B, or at B's end;
    swap: A's node and a neighbour of it in B, or that neighbour's predecessor or successor;
    cross: tails exchanged so that A[a] -> B[b + 1] or B[b] -> A[a + 1] is a near edge.
    """
    na, nb = a_t.n, b_t.n
    sa, sb = a_t.seq, b_t.seq
    in_a = np.zeros(len(a_t.t), dtype=bool)
    in_b = np.zeros(len(a_t.t), dtype=bool)
    in_a[sa[:na]] = True
    in_b[sb[:nb]] = True
    if kind == "cross":
        pa = np.repeat(np.arange(na), near.shape[1])
        v = near[sa[:na]].ravel()
        ok = in_b[v]
        i1, j1 = pa[ok], b_t.pos[v[ok]] - 1
        pb = np.repeat(np.arange(nb), near.shape[1])
        u = near[sb[:nb]].ravel()
        ok = in_a[u]
        i2, j2 = a_t.pos[u[ok]] - 1, pb[ok]
        i, j = np.r_[i1, i2], np.r_[j1, j2]
        ok = (i >= 0) & (j >= 0)
        return i[ok], j[ok]
    a = np.repeat(np.arange(1, na), near.shape[1])
    v = near[sa[1:na]].ravel()
    ok = in_b[v]
    a, q = a[ok], b_t.pos[v[ok]]
    if kind == "relocate":
        i = np.r_[a, a, np.arange(1, na)] - 1
        j = np.r_[q, q - 1, np.full(na - 1, nb - 1)]
        ok = j >= 0
    else:
        i = np.r_[a, a, a] - 1
        j = np.r_[q, q - 1, q + 1] - 1
        ok = (j >= 0) & (j <= nb - 2)
    return i[ok], j[ok]


def pair_deltas(a_t: Tour, b_t: Tour, kind: str, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """The ``*_deltas`` arrays' entries at (i, j) only, priced one by one (same formulas)."""
    t, w = a_t.t, a_t.w
    sa, sb, Fa, Fb = a_t.seq, b_t.seq, a_t.F, b_t.F
    if kind == "relocate":
        a, b = i + 1, j
        u = sa[a]
        rem = -w[u] * Fa[a] - _after(a_t, a) * (Fa[a + 1] - Fa[a - 1] - t[sa[a - 1], sa[a + 1]])
        t_in, t_out = t[sb[b], u], t[u, sb[b + 1]]
        ins = w[u] * (Fb[b] + t_in) + _after(b_t, b) * (t_in + t_out - t[sb[b], sb[b + 1]])
        return np.asarray(rem + ins)
    if kind == "swap":
        a, b = i + 1, j + 1
        return np.asarray(_replace_one(a_t, a, sb[b]) + _replace_one(b_t, b, sa[a]))
    a, b = i, j
    shift_b = Fa[a] + t[sa[a], sb[b + 1]] - Fb[b + 1]
    shift_a = Fb[b] + t[sb[b], sa[a + 1]] - Fa[a + 1]
    return np.asarray(_after(b_t, b) * shift_b + _after(a_t, a) * shift_a)


def _replace_one(x_t: Tour, a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cost change of X when its node at position a[k] is replaced by node v[k]."""
    s, t, w, F = x_t.seq, x_t.t, x_t.w, x_t.F
    u, prev, nxt = s[a], s[a - 1], s[a + 1]
    t_pv, t_vn = t[prev, v], t[v, nxt]
    shift = t_pv + t_vn - (t[prev, u] + t[u, nxt])
    return np.asarray(w[v] * (F[a - 1] + t_pv) - w[u] * F[a] + _after(x_t, a) * shift)
