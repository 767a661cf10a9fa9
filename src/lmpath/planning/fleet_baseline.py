"""The fair fleet baseline: a coverage tour cut into N equal parts, then into battery sorties.

The coverage tour is a TSP tour through every waypoint from the launch (as ``coverage-tsp``). It is
cut into ``N`` contiguous parts of equal flight time along the tour, one per drone; each part is
flown from the launch in whichever direction gives it the lower cost, and with a battery each
direction is first split into sorties optimally (:func:`~lmpath.planning.sorties.split_tour`, the
same split the planner gets), so the baseline differs from lmpath only in the order it flies.

Examples
--------
>>> t = np.array([[0, 1, 2, 3], [1, 0, 1, 2], [2, 1, 0, 1], [3, 2, 1, 0]], float)
>>> fp = split_coverage(t, np.array([0, 0.5, 0.25, 0.25]), np.array([1, 2, 3]), 2)
>>> [d[0].tolist() for d in fp.sorties]
[[1], [2, 3]]
"""

from __future__ import annotations

import itertools

import numpy as np

from lmpath.errors import ConfigError
from lmpath.planning.detection import check_p_detect
from lmpath.planning.fleet_plan import FleetPlan, _evaluate
from lmpath.planning.sorties import sortie_times, split_tour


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
    battery_s: float | None = None,
    swap_s: float = 120.0,
    p_detect: float = 1.0,
) -> FleetPlan:
    """The coverage tour ``cycle`` (nodes besides ``start``) split for ``n_uavs`` drones."""
    if n_uavs < 1:
        raise ConfigError(f"n_uavs must be >= 1, got {n_uavs}")
    pd = check_p_detect(p_detect)
    t = np.asarray(times)
    if t.dtype.kind != "f":  # a float32 matrix stays float32: no float64 copy of n^2 entries
        t = t.astype(float)
    w = np.asarray(weights, dtype=float).copy()
    w[start] = 0.0
    starts = np.full(n_uavs, start)
    plan: list[list[np.ndarray]] = []
    for part in equal_parts(t, cycle, n_uavs, start):
        best: list[np.ndarray] = []
        best_cost = np.inf
        for o in (part, part[::-1]):
            if battery_s is None:
                cand = [o] if len(o) else []
            else:
                cand = list(split_tour(t, w, o, start, battery_s=battery_s, swap_s=swap_s).sorties)
            c = _evaluate(t, w, starts[:1], [cand], pd, battery_s, swap_s)
            if c < best_cost:
                best, best_cost = cand, c
        plan.append(best)
    take, dur = [], []
    for d in plan:
        a, b, _ = sortie_times(t, start, d, swap_s)
        take.append(a)
        dur.append(b)
    return FleetPlan(
        starts=tuple(int(s) for s in starts),
        sorties=tuple(tuple(np.asarray(o, dtype=np.int64) for o in d) for d in plan),
        takeoff_s=tuple(take),
        duration_s=tuple(dur),
        expected_time_s=_evaluate(t, w, starts, plan, pd, battery_s, swap_s),
        p_detect=pd,
        battery_s=battery_s,
        swap_s=float(swap_s),
    )
