"""Validated weighted-latency instances, route evaluation and a quick incumbent (greedy + local search).

Every exact solver works on an :class:`Instance`: a square matrix of non-negative travel times, one
weight per node and a start node. The weight of the start is ignored (it is visited at time 0). With
``count_return`` the flight back to the start counts as one more visit of weight 1, the TSPLIB
minimum-latency convention.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from lmpath.errors import PlanningError


@dataclass(frozen=True, eq=False)
class Instance:
    """A checked instance.

    Attributes
    ----------
    times
        (n, n) float64 travel times, diagonal zero.
    weights
        (n,) float64 weights, the start's set to 0.
    start
        Index of the start node.
    ret
        Weight of the return to the start: 1.0 when it counts, else 0.0.
    """

    times: np.ndarray
    weights: np.ndarray
    start: int
    ret: float

    @property
    def n(self) -> int:
        """Number of nodes, start included."""
        return int(self.times.shape[0])

    @property
    def others(self) -> np.ndarray:
        """The nodes to visit (every node but the start), ascending."""
        return np.delete(np.arange(self.n), self.start)


def check_instance(
    times: object, weights: object, start: object, *, count_return: bool = False
) -> Instance:
    """Validate the inputs of a solver; every fault is a :class:`PlanningError` naming the value.

    Examples
    --------
    >>> inst = check_instance([[0, 2], [2, 0]], [0.0, 1.0], 0)
    >>> inst.n, inst.ret
    (2, 0.0)
    >>> check_instance([[0, -1], [1, 0]], [0, 1], 0)
    Traceback (most recent call last):
    ...
    lmpath.errors.PlanningError: times[0, 1] = -1.0 is negative; travel times must be >= 0
    """
    t = _as_float_array(times, "times")
    if t.ndim != 2 or t.shape[0] != t.shape[1] or t.shape[0] < 1:
        raise PlanningError(f"times must be a non-empty square matrix, got shape {t.shape}")
    _check_finite_nonneg(t, "times", "travel times")
    w = _as_float_array(weights, "weights")
    if w.shape != (t.shape[0],):
        raise PlanningError(
            f"weights has shape {w.shape} but times is {t.shape}; give one weight per node"
        )
    _check_finite_nonneg(w, "weights", "weights")
    if isinstance(start, bool) or not isinstance(start, int | np.integer):
        raise PlanningError(f"start = {start!r} must be an integer node index")
    if not 0 <= int(start) < t.shape[0]:
        raise PlanningError(f"start = {start} is out of range for {t.shape[0]} nodes")
    t = t.copy()
    np.fill_diagonal(t, 0.0)
    w = w.copy()
    w[int(start)] = 0.0
    return Instance(t, w, int(start), 1.0 if count_return else 0.0)


def _as_float_array(value: object, name: str) -> np.ndarray:
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise PlanningError(f"{name} is not a numeric array: {exc}") from None


def _check_finite_nonneg(a: np.ndarray, name: str, what: str) -> None:
    bad = ~np.isfinite(a)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise PlanningError(f"{name}{list(idx)} = {a[idx]} is not finite; {what} must be finite")
    neg = a < 0
    if neg.any():
        idx = tuple(int(i) for i in np.argwhere(neg)[0])
        label = ", ".join(str(i) for i in idx)
        raise PlanningError(f"{name}[{label}] = {a[idx]} is negative; {what} must be >= 0")


def route_objective(inst: Instance, order: np.ndarray) -> float:
    """sum_i w_i t_i along ``start -> order`` (plus the weighted return when it counts).

    Examples
    --------
    >>> inst = check_instance([[0, 1, 5], [1, 0, 2], [5, 2, 0]], [0, 1, 1], 0)
    >>> route_objective(inst, np.array([1, 2]))  # t1 = 1, t2 = 3
    4.0
    """
    return float(batch_objectives(inst, np.asarray(order)[None, :])[0])


def batch_objectives(inst: Instance, orders: np.ndarray) -> np.ndarray:
    """Objectives of many complete orders at once, shape (k,) from (k, n - 1)."""
    k = orders.shape[0]
    if orders.shape[1] == 0:
        return np.zeros(k)
    path = np.concatenate([np.full((k, 1), inst.start), orders], axis=1)
    arrival = np.cumsum(inst.times[path[:, :-1], path[:, 1:]], axis=1)
    obj = (arrival * inst.weights[orders]).sum(axis=1)
    if inst.ret:
        obj = obj + inst.ret * (arrival[:, -1] + inst.times[orders[:, -1], inst.start])
    return np.asarray(obj, dtype=np.float64)


def check_order(inst: Instance, order: object, name: str = "warm_start") -> np.ndarray:
    """Validate a user-supplied visit order: a permutation of every node but the start."""
    arr = np.asarray(order)
    if arr.ndim != 1 or arr.dtype.kind not in "iu":
        raise PlanningError(f"{name} must be a 1-D integer array of node indices, got {arr!r}")
    if sorted(arr.tolist()) != inst.others.tolist():
        raise PlanningError(
            f"{name} = {arr.tolist()} must visit every node except start = {inst.start} exactly once"
        )
    return arr.astype(np.int64)


def greedy_order(inst: Instance) -> np.ndarray:
    """Visit next the node with the best weight per unit of travel time (ties: nearest, lowest index)."""
    left = list(inst.others)
    order: list[int] = []
    here = inst.start
    while left:
        cand = np.array(left)
        c = inst.times[here, cand]
        # weight gained per second; the 1e-12 keeps zero-weight nodes ordered by distance
        score = (inst.weights[cand] + 1e-12) / np.maximum(c, 1e-12)
        best = int(cand[np.lexsort((cand, c, -score))[0]])
        order.append(best)
        left.remove(best)
        here = best
    return np.array(order, dtype=np.int64)


def _neighbours(order: np.ndarray) -> np.ndarray:
    """Every relocation, swap and reversal of ``order``, one per row (deterministic)."""
    m = order.size
    rows = []
    for i in range(m):
        rest = np.delete(order, i)
        for j in range(m):
            if j != i:
                rows.append(np.insert(rest, j, order[i]))
    for i in range(m):
        for j in range(i + 2, m + 1):
            cand = order.copy()
            cand[i:j] = cand[i:j][::-1]
            rows.append(cand)
    return np.array(rows, dtype=np.int64).reshape(-1, m)


def local_search(
    inst: Instance, order: np.ndarray, max_rounds: int = 200, deadline: float | None = None
) -> np.ndarray:
    """Best-improvement descent over relocations and reversals, evaluated in vectorised batches."""
    best = np.asarray(order, dtype=np.int64)
    if best.size < 2:
        return best
    best_obj = route_objective(inst, best)
    for _ in range(max_rounds):
        if deadline is not None and time.perf_counter() > deadline:
            break
        cand = _neighbours(best)
        obj = batch_objectives(inst, cand)
        k = int(np.argmin(obj))
        if obj[k] >= best_obj * (1 - 1e-12) - 1e-12:
            break
        best, best_obj = cand[k], float(obj[k])
    return best


def heuristic_order(inst: Instance, deadline: float | None = None) -> np.ndarray:
    """A quick incumbent: the better of greedy and nearest-neighbour, polished by local search."""
    starts = [greedy_order(inst), _nearest_order(inst)]
    polished = [local_search(inst, s, deadline=deadline) for s in starts]
    objs = [route_objective(inst, o) for o in polished]
    return polished[int(np.argmin(objs))]


def _nearest_order(inst: Instance) -> np.ndarray:
    left = set(inst.others.tolist())
    order: list[int] = []
    here = inst.start
    while left:
        cand = np.array(sorted(left))
        here = int(cand[np.argmin(inst.times[here, cand])])
        order.append(here)
        left.remove(here)
    return np.array(order, dtype=np.int64)


def simple_bound(inst: Instance) -> float:
    """A cheap valid lower bound on the optimum (no solver needed).

    The k-th arc flown enters a distinct node, so the k-th arrival is at least the sum of the k
    smallest entering costs; pairing the largest weights with the earliest such times
    (rearrangement inequality) bounds sum w_i t_i from below.
    """
    others = inst.others
    if others.size == 0:
        return 0.0
    sub = inst.times[np.ix_(np.r_[inst.start, others], others)]
    sub[1:][np.eye(others.size, dtype=bool)] = np.inf
    enter = np.sort(sub.min(axis=0))
    first = float(inst.times[inst.start, others].min())
    arrival = np.maximum(np.cumsum(enter), first + np.r_[0.0, np.cumsum(enter)[:-1]])
    w = np.sort(inst.weights[others])[::-1]
    bound = float((w * arrival).sum())
    if inst.ret:
        back = float(inst.times[others, inst.start].min())
        bound += inst.ret * (arrival[-1] + back)
    return bound
