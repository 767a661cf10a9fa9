"""The fair fleet baseline: a coverage tour cut into N equal parts, then into battery sorties.

The coverage tour is a TSP tour through every waypoint from the launch (as ``coverage-tsp``). It is
cut into ``N`` contiguous parts of equal flight time along the tour, one per drone; each part is
flown from the launch in whichever direction gives it the lower cost, and with a battery each
direction is first split into sorties optimally (:func:`~lmpath.planning.sorties.split_tour`, the
same split the planner gets), so the baseline differs from lmpath only in the order it flies.
With drones at several launch points (``starts``) the parts are handed to the drones by the
assignment of least summed cost (every permutation up to 7 drones, else greedily), each part
flown from and back to its drone's launch.

Examples
--------
>>> t = np.array([[0, 1, 2, 3], [1, 0, 1, 2], [2, 1, 0, 1], [3, 2, 1, 0]], float)
>>> fp = split_coverage(t, np.array([0, 0.5, 0.25, 0.25]), np.array([1, 2, 3]), 2)
>>> [d[0].tolist() for d in fp.sorties]
[[1], [2, 3]]
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from lmpath.errors import ConfigError
from lmpath.planning.detection import check_p_detect
from lmpath.planning.fleet_plan import FleetPlan, _evaluate, timed_plan
from lmpath.planning.sorties import split_tour


def equal_parts(times: np.ndarray, cycle: np.ndarray, n: int, start: int = 0) -> list[np.ndarray]:
    """``cycle`` cut into ``n`` contiguous parts of about equal flight time along the tour."""
    cyc = np.asarray(cycle, dtype=np.int64)
    if not len(cyc):
        return [cyc.copy() for _ in range(n)]
    seq = np.r_[start, cyc]
    arr = np.cumsum(times[seq[:-1], seq[1:]])  # arrival at each node along the tour
    total = float(arr[-1])
    bounds = [0]
    for k in range(1, n):
        bounds.append(int(np.searchsorted(arr, k * total / n, side="left")))
    bounds.append(len(cyc))
    bounds = list(np.maximum.accumulate(bounds))
    return [cyc[a:b] for a, b in itertools.pairwise(bounds)]


def split_coverage(
    times: np.ndarray,
    weights: np.ndarray,
    cycle: np.ndarray,
    n_uavs: int,
    *,
    start: int = 0,
    starts: Sequence[int] | np.ndarray | None = None,
    battery_s: float | None = None,
    swap_s: float = 120.0,
    p_detect: float = 1.0,
    objective: str = "cyclic",
) -> FleetPlan:
    """The coverage tour ``cycle`` (nodes besides the starts) split for ``n_uavs`` drones.

    Directions and sorties are chosen, and the plan priced, by ``objective`` (see
    :func:`~lmpath.planning.fleet_plan.plan_fleet`).

    ``starts`` (one launch node per drone, default ``start`` for all): the tour begins at the
    first start; each part flies from its own drone's launch.
    """
    if n_uavs < 1:
        raise ConfigError(f"n_uavs must be >= 1, got {n_uavs}")
    pd = check_p_detect(p_detect)
    t = np.asarray(times)
    if t.dtype.kind != "f":  # a float32 matrix stays float32: no float64 copy of n^2 entries
        t = t.astype(float)
    w = np.asarray(weights, dtype=float).copy()
    st = np.full(n_uavs, start) if starts is None else np.asarray(starts, dtype=np.int64)
    if len(st) != n_uavs:
        raise ConfigError(f"starts must name {n_uavs} launch nodes, got {len(st)}")
    w[st] = 0.0
    parts = equal_parts(t, cycle, n_uavs, int(st[0]))
    # best direction (and sorties) of every part flown from every distinct launch
    flown: dict[tuple[int, int], tuple[float, list[np.ndarray]]] = {}
    for q, part in enumerate(parts):
        w_part = np.where(np.isin(np.arange(len(w)), part), w, 0.0)  # priced on its own cells
        for s0 in np.unique(st):
            best: list[np.ndarray] = []
            best_cost = np.inf
            for o in (part, part[::-1]):
                if battery_s is None:
                    cand = [o] if len(o) else []
                else:
                    cand = list(
                        split_tour(t, w, o, int(s0), battery_s=battery_s, swap_s=swap_s).sorties
                    )
                c = _evaluate(t, w_part, np.array([s0]), [cand], pd, battery_s, swap_s, objective)
                if c < best_cost:
                    best, best_cost = cand, c
            flown[q, int(s0)] = (best_cost, best)
    order = _assign([[flown[q, int(s0)][0] for s0 in st] for q in range(n_uavs)])
    plan = [flown[order[k], int(st[k])][1] for k in range(n_uavs)]
    cost = _evaluate(t, w, st, plan, pd, battery_s, swap_s, objective)
    return timed_plan(
        t, st, plan, cost, p_detect=pd, battery_s=battery_s, swap_s=swap_s, objective=objective
    )


def _assign(cost: list[list[float]]) -> list[int]:
    """``order[k]``: the part drone k flies, minimising sum cost[part][drone] (N <= 7 exactly).

    >>> _assign([[1.0, 5.0], [2.0, 1.0]])
    [0, 1]
    """
    n = len(cost)
    c = np.asarray(cost, dtype=float)
    if n <= 7:
        perms = np.array(list(itertools.permutations(range(n))))  # perms[:, k] = part of drone k
        total = c[perms, np.arange(n)].sum(axis=1)
        return [int(x) for x in perms[int(np.argmin(total))]]
    order = [-1] * n
    free = set(range(n))
    for k in range(n):
        q = min(free, key=lambda q: c[q, k])
        order[k] = q
        free.remove(q)
    return order
