"""Exact multi-vehicle minimum latency for tiny instances (a test oracle and a check).

The latency of a route is sum over its legs of (leg time) * (weight not yet seen, the leg's
destination included), so the best cost of seeing exactly the node set R starting from node i is

    h(R, i) = min_{j in R} t[i, j] * W(R) + h(R - {j}, j),     h({}, i) = 0,

which does not depend on anything visited before. The fleet optimum is then the best partition of
the nodes into one set per drone, F_k(U) = min_{S subset of U} F_{k-1}(U - S) + h(S, start_k):
O(2^m m^2 + N 3^m) for m nodes besides the starts.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from lmpath.errors import ConfigError
from lmpath.planning.fleet import MultiLatencyResult, _check, fleet_cost

EXACT_MAX = 12


def exact_multi_latency(
    times: np.ndarray, weights: np.ndarray, starts: Sequence[int]
) -> MultiLatencyResult:
    """The optimal routes by dynamic programming over subsets (at most ``EXACT_MAX`` nodes).

    Examples
    --------
    >>> t = np.array([[0, 1, 4], [1, 0, 1], [4, 1, 0]], float)
    >>> exact_multi_latency(t, np.array([0, 1, 1.0]), [0]).objective
    3.0
    """
    t0 = time.perf_counter()
    t, w, st = _check(times, weights, starts)
    nodes = np.setdiff1d(np.arange(len(t)), st)
    m = len(nodes)
    if m > EXACT_MAX:
        raise ConfigError(f"exact_multi_latency handles at most {EXACT_MAX} nodes, got {m}")
    full = 1 << m
    wsub = np.zeros(full)
    for mask in range(1, full):
        low = (mask & -mask).bit_length() - 1
        wsub[mask] = wsub[mask & (mask - 1)] + w[nodes[low]]
    # h[mask, i]: from local node i (m = a start, given separately below), see set mask.
    h = np.full((full, m), np.inf)
    nxt = np.full((full, m), -1, dtype=np.int64)
    h[0] = 0.0
    tn = t[np.ix_(nodes, nodes)]
    for mask in range(1, full):
        for j in range(m):
            if mask >> j & 1:
                rest = mask & ~(1 << j)
                c = tn[:, j] * wsub[mask] + h[rest, j]
                better = c < h[mask]
                h[mask][better] = c[better]
                nxt[mask][better] = j

    def from_start(s: int, mask: int) -> tuple[float, int]:
        if mask == 0:
            return 0.0, -1
        js = [j for j in range(m) if mask >> j & 1]
        costs = [t[s, nodes[j]] * wsub[mask] + h[mask & ~(1 << j), j] for j in js]
        k = int(np.argmin(costs))
        return float(costs[k]), js[k]

    # F[k][U]: best cost of drones 0..k covering exactly U, and the set drone k took.
    f = np.array([from_start(int(st[0]), u)[0] for u in range(full)])
    picks: list[np.ndarray] = [np.arange(full)]
    for s in st[1:]:
        own = np.array([from_start(int(s), u)[0] for u in range(full)])
        g = np.full(full, np.inf)
        pick = np.zeros(full, dtype=np.int64)
        for u in range(full):
            sub = u
            while True:
                c = f[u & ~sub] + own[sub]
                if c < g[u]:
                    g[u], pick[u] = c, sub
                if sub == 0:
                    break
                sub = (sub - 1) & u
        f = g
        picks.append(pick)
    sets: list[int] = []
    u = full - 1
    for pick in reversed(picks):
        sets.append(int(pick[u]))
        u &= ~int(pick[u])
    sets.reverse()
    routes = []
    for s, mask in zip(st, sets, strict=True):
        _, j = from_start(int(s), mask)
        order = []
        while mask:
            order.append(int(nodes[j]))
            mask &= ~(1 << j)
            j = int(nxt[mask, j]) if mask else -1
        routes.append(np.array(order, dtype=np.int64))
    arr = tuple(routes)
    return MultiLatencyResult(arr, fleet_cost(t, w, st, arr), time.perf_counter() - t0, "exact")
