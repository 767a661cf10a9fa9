"""Imperfect detection: the expected time to find when each look finds the target with P.

The objective
-------------
The target lies in cell i with probability p_i (sum p_i = 1). A look is a photo of a cell; each
look at the target's cell detects it with probability P, independently of every other look. The
plan takes looks (cell c_l at wall-clock time tau_l, l = 1..L, all drones and sorties on one
clock); if the k-th look at cell i in time order happens at tau_ik, then

    P(found at tau_ik) = p_i (1 - P)^(k - 1) P,     R = sum_i p_i (1 - P)^(K_i)

where K_i is the number of looks at cell i and R the probability the plan never finds the target.
A finite plan leaves R > 0, so the expected time to find is infinite; what the planner minimises is
the expected time to find *counting a miss at the plan's end* H (the last look's time)::

    J = sum_i sum_k p_i (1 - P)^(k - 1) P tau_ik + R H  =  E[min(T, H)]

which is the simulator's ``penalised_mean_s`` with the mission's end as the penalty. With P = 1 it
is sum_i p_i t_i, the paper's objective. Extra looks lower R but lengthen the plan, so a look is
worth taking only when it lowers J (Koopman's and Stone's search theory: the k-th look at a cell is
worth p_i (1 - P)^(k - 1) P, a decreasing return).

The horizon-free objective (the default)
----------------------------------------
J charges every miss at the plan's end, so it rewards short plans over repeat looks, and two
plans of different length are charged at different horizons. The search does not stop at the
plan's end, though: the default objective is the expected time to find when the *whole plan is
flown again and again* until the target is found, with period C (the cycle: the last drone has
landed and every battery is swapped, ``C = max_k end_k + swap_s``). With K_i >= 1 looks at cell i
per cycle (times tau_i1 <= ... <= tau_iK), q = 1 - P and Q_i = q^K_i, the n-th look overall at
cell i detects with q^(n-1) P, so summing the geometric series over the cycles::

    J_inf = sum_i p_i [ sum_k q^(k-1) P tau_ik / (1 - Q_i)  +  C Q_i / (1 - Q_i) ]

(:func:`expected_time_cyclic`), finite for every plan that looks at every cell of positive
p at least once, and equal to sum_i p_i t_i when P = 1 (Q_i = 0). It is the expected time to find
of a well-defined continuation, the same one for every plan compared, so no plan gets a shorter
horizon than another.

The planner
-----------
Each cell i gets its first look as a node of weight p_i P; the best further looks (k = 2..
``max_looks``, weight p_i (1 - P)^(k - 1) P, the ``extra`` heaviest of them) become copies of its
node with the same travel times (two looks in a row at one cell are forbidden: they would be one
photo). A minimum-latency solver orders all the nodes; since the weights of a cell's looks
decrease, the cost of any order is an upper bound on J of the same flight, with equality when each
cell's looks come in decreasing weight, which the optimum does. Then every further look whose
removal lowers the exact J is dropped (:func:`prune_looks`). Under J_inf the plan made for P = 1
(and any given candidate) is priced too, the best kept, and then improved by inserting and
removing repeat looks one at a time, each change kept only when it lowers J_inf
(:func:`improve_looks`), so the result is never worse under J_inf than the P-unaware plan.

Which ground a look sees (``[fleet] detection_model``)
-------------------------------------------------------
The formulas above are written for *cells*: a photo at node k is one look at cell k. That is
the ``"cell"`` model. The default ``"footprint"`` model (:mod:`lmpath.planning.footprint_looks`)
counts what the simulator and a camera see: a photo is a look at every *piece* of ground its
footprint covers, a piece being a part of one cell covered by one fixed set of photos (the cells
split exactly by the overlapping footprint rectangles; mass uniform within a cell). J and J_inf
are the formulas above with the pieces s (mass w_s, sum over a cell's pieces = p_i) in place of
the cells and K_s the photos covering s per cycle; where no footprint overlaps another cell, a
piece is a cell and the two models agree exactly. It applies only for P < 1.

Repeat looks after the P-unaware plan (``[fleet] repeat_looks = "after"``, the default)
-----------------------------------------------------------------------------------------
:func:`plan_fleet <lmpath.planning.fleet_plan.plan_fleet>` puts repeat looks anywhere (above)
with ``repeats="anywhere"``. With ``"after"`` the plan is the P-unaware plan
with repeat looks added only after each drone's last photo (:func:`append_looks`), each kept
when J_inf falls: no photo of the P-unaware plan is moved or delayed, so flown once, for every
target and every draw of the looks it needs, it finds the target no later than the P-unaware
plan (the repeat looks can only find earlier what that plan misses). It gains less in J_inf.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np

from lmpath.errors import ConfigError


def check_p_detect(p_detect: float) -> float:
    """``p_detect`` as a float in (0, 1], else :class:`ConfigError`."""
    p = float(p_detect)
    if not 0.0 < p <= 1.0:
        raise ConfigError(f"p_detect must be in (0, 1], got {p_detect}")
    return p


def expected_time_looks(
    cells: np.ndarray,
    times_s: np.ndarray,
    p: np.ndarray,
    p_detect: float,
    horizon_s: float | None = None,
) -> float:
    """J = E[min(T, H)] of looks at ``cells`` taken at ``times_s`` (see the module notes).

    ``p`` is indexed by cell; cells never looked at add their whole p_i to the miss R. The horizon
    H defaults to the last look's time.

    Examples
    --------
    >>> p = np.array([0.5, 0.5])
    >>> expected_time_looks(np.array([0, 1]), np.array([1.0, 2.0]), p, 1.0)
    1.5
    >>> expected_time_looks(np.array([0, 1, 0]), np.array([1.0, 2.0, 3.0]), p, 0.5)
    2.25
    """
    pd = check_p_detect(p_detect)
    cells = np.asarray(cells, dtype=np.int64)
    tau = np.asarray(times_s, dtype=float)
    if not len(cells):
        return 0.0 if horizon_s is None else float(horizon_s) * float(np.sum(p))
    order = np.argsort(tau, kind="stable")
    c, tt = cells[order], tau[order]
    # k-th look of each cell (0-based), in time order
    srt = np.lexsort((np.arange(len(c)), c))
    first = np.r_[True, c[srt][1:] != c[srt][:-1]]
    grp_start = np.maximum.accumulate(np.where(first, np.arange(len(c)), 0))
    k = np.empty(len(c), dtype=np.int64)
    k[srt] = np.arange(len(c)) - grp_start
    found = p[c] * (1.0 - pd) ** k * pd
    counts = np.bincount(c, minlength=len(p))
    miss = float(np.sum(p * (1.0 - pd) ** counts))
    h = float(tt[-1]) if horizon_s is None else float(horizon_s)
    return float(np.dot(found, tt)) + miss * h


def expected_time_cyclic(
    cells: np.ndarray, times_s: np.ndarray, p: np.ndarray, p_detect: float, cycle_s: float
) -> float:
    """J_inf: the expected time to find when the looks repeat every ``cycle_s`` (module notes).

    ``cycle_s`` must be at least the last look's time; a cell of positive ``p`` never looked at
    makes it infinite.

    Examples
    --------
    >>> p = np.array([0.5, 0.5])
    >>> expected_time_cyclic(np.array([0, 1]), np.array([1.0, 2.0]), p, 1.0, 10.0)
    1.5
    >>> # P = 0.5, one look each per 4 s cycle: 0.5 (1 + 4) + 0.5 (2 + 4)
    >>> expected_time_cyclic(np.array([0, 1]), np.array([1.0, 2.0]), p, 0.5, 4.0)
    5.5
    """
    pd = check_p_detect(p_detect)
    cells = np.asarray(cells, dtype=np.int64)
    tau = np.asarray(times_s, dtype=float)
    pp = np.asarray(p, dtype=float)
    counts = np.bincount(cells, minlength=len(pp)) if len(cells) else np.zeros(len(pp), int)
    if ((counts == 0) & (pp > 0)).any():
        return float("inf")
    if not len(cells):
        return 0.0
    q = 1.0 - pd
    order = np.lexsort((tau, cells))  # by cell, then time
    c, tt = cells[order], tau[order]
    first = np.r_[True, c[1:] != c[:-1]]
    grp = np.maximum.accumulate(np.where(first, np.arange(len(c)), 0))
    k = np.arange(len(c)) - grp  # 0-based look index within the cycle
    big_q = q ** counts.astype(float)
    inner = np.bincount(c, weights=q**k * pd * tt, minlength=len(pp))
    seen = counts > 0
    per = np.zeros(len(pp))
    per[seen] = (inner[seen] + float(cycle_s) * big_q[seen]) / (1.0 - big_q[seen])
    return float(np.dot(pp[seen], per[seen]))


def expand_looks(
    times: np.ndarray,
    p_nodes: np.ndarray,
    p_detect: float,
    starts: Sequence[int] | np.ndarray,
    *,
    max_looks: int = 3,
    extra: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The matrix and weights with further looks as node copies, and each node's original node.

    Returns ``(times_x, weights_x, cell_of)``: the first ``n`` nodes are the originals (weight
    p P), the rest copies: the heaviest further looks worth at least the lightest first look,
    at most ``extra`` of them (default: the number of cells).
    """
    pd = check_p_detect(p_detect)
    if max_looks < 1:
        raise ConfigError(f"max_looks must be >= 1, got {max_looks}")
    n = len(times)
    p = np.asarray(p_nodes, dtype=float).copy()
    p[np.asarray(starts, dtype=np.int64)] = 0.0
    cells = np.flatnonzero(p > 0)
    cap = len(cells) if extra is None else int(extra)
    cand_c = np.repeat(cells, max(max_looks - 1, 0))
    cand_k = np.tile(np.arange(1, max_looks), len(cells))
    cand_w = p[cand_c] * (1.0 - pd) ** cand_k * pd
    keep = np.argsort(-cand_w, kind="stable")[: cap if pd < 1 else 0]
    # a further look is a candidate only if it is worth at least the lightest first look
    floor = float((p[cells] * pd).min()) if len(cells) else 0.0
    keep = keep[(cand_w[keep] > 0) & (cand_w[keep] >= floor * (1 - 1e-9))]
    copies = cand_c[keep]
    cell_of = np.r_[np.arange(n), copies].astype(np.int64)
    tx = times[np.ix_(cell_of, cell_of)].copy()
    same = cell_of[:, None] == cell_of[None, :]
    big = 10.0 * (float(times.max()) * n + 1.0)
    tx[same] = big
    np.fill_diagonal(tx, 0.0)
    wx = np.r_[p * pd, cand_w[keep]]
    return tx, wx, cell_of


def prune_looks(
    routes: list[list[np.ndarray]],
    cost: Callable[[list[list[np.ndarray]]], float],
    cell_of: np.ndarray,
    deadline: float = float("inf"),
) -> tuple[list[list[np.ndarray]], float]:
    """Drop repeat looks (nodes whose cell is looked at more than once) while ``cost`` falls.

    ``routes[k][j]`` are the nodes of drone k's sortie j; ``cost`` prices a whole plan (inf when
    infeasible). Visits are tried from the last one back; a pass repeats until nothing drops or
    ``deadline`` (:func:`time.perf_counter`) passes.
    """
    best = cost(routes)
    changed = True
    while changed:
        changed = False
        flat = [
            (k, j, q) for k, d in enumerate(routes) for j, s in enumerate(d) for q in range(len(s))
        ]
        seen = np.bincount(cell_of[np.concatenate([s for d in routes for s in d] or [np.empty(0, int)])],
                           minlength=int(cell_of.max()) + 1)  # fmt: skip
        for k, j, q in reversed(flat):
            if time.perf_counter() >= deadline:
                return routes, best
            if q >= len(routes[k][j]):
                continue
            c = int(cell_of[routes[k][j][q]])
            if seen[c] < 2:
                continue
            trial = [list(d) for d in routes]
            trial[k][j] = np.delete(routes[k][j], q)
            val = cost(trial)
            if val < best - 1e-12 * max(1.0, abs(best)):
                routes, best, changed = trial, val, True
                seen[c] -= 1
    return routes, best


def _candidates(p: np.ndarray, cells: int) -> np.ndarray:
    """The ``cells`` most likely cells of positive p, most likely first."""
    cand = np.argsort(-np.asarray(p), kind="stable")[:cells]
    return cand[np.asarray(p)[cand] > 0]


def _insert_best(
    best: list[list[np.ndarray]],
    best_cost: float,
    c: int,
    slots: Sequence[tuple[int, int, int]],
    cost: Callable[[list[list[np.ndarray]]], float],
    deadline: float,
) -> tuple[list[list[np.ndarray]], float, bool]:
    """Insert a look at ``c`` where it lowers ``cost`` most; (plan, cost, whether it moved).

    ``slots``: (drone k, sortie j, first position q0): positions q0..len of that sortie are
    tried, never next to a look at ``c`` (two looks in a row would be one photo). The deadline
    is checked within long sorties too. Only a strict improvement is taken.
    """
    top: tuple[float, int, int, int] = (best_cost, -1, -1, -1)
    for k, j, q0 in slots:
        o = best[k][j]
        for q in range(q0, len(o) + 1):
            if (q > 0 and o[q - 1] == c) or (q < len(o) and o[q] == c):
                continue
            if q % 64 == 0 and time.perf_counter() >= deadline:
                break
            trial = [list(x) for x in best]
            trial[k][j] = np.insert(o, q, c)
            val = cost(trial)
            if val < top[0] - 1e-12 * max(1.0, abs(top[0])):
                top = (val, k, j, q)
    if top[1] < 0:
        return best, best_cost, False
    _, k, j, q = top
    best[k][j] = np.insert(best[k][j], q, c)
    return best, top[0], True


def improve_looks(
    routes: list[list[np.ndarray]],
    cost: Callable[[list[list[np.ndarray]]], float],
    p: np.ndarray,
    *,
    deadline: float,
    cells: int = 30,
) -> tuple[list[list[np.ndarray]], float]:
    """Insert repeat looks (the ``cells`` most likely cells) and drop looks while ``cost`` falls.

    Each pass tries, for every candidate cell, its best new position in any sortie (not next to
    a look at the same cell), and keeps it when the whole plan's ``cost`` is lower; then drops
    every look whose removal lowers it (a cell keeps at least one). Only strict improvements
    are kept, so the result never costs more than ``routes``. Stops at ``deadline``
    (:func:`time.perf_counter`).
    """
    best = [list(d) for d in routes]
    best_cost = cost(best)
    cand = _candidates(p, cells)
    improved = True
    while improved and time.perf_counter() < deadline:
        improved = False
        for c in cand:
            if time.perf_counter() >= deadline:
                break
            slots = [(k, j, 0) for k, d in enumerate(best) for j in range(len(d))]
            best, best_cost, moved = _insert_best(best, best_cost, c, slots, cost, deadline)
            improved |= moved
        for k in range(len(best)):
            for j in range(len(best[k])):
                q = len(best[k][j]) - 1
                while q >= 0 and time.perf_counter() < deadline:
                    o = best[k][j]
                    looks = sum(int((s == o[q]).sum()) for d in best for s in d)
                    if looks > 1:
                        trial = [list(x) for x in best]
                        trial[k][j] = np.delete(o, q)
                        val = cost(trial)
                        if val < best_cost - 1e-12 * max(1.0, abs(best_cost)):
                            best, best_cost, improved = trial, val, True
                    q -= 1
    return best, best_cost


def append_looks(
    routes: list[list[np.ndarray]],
    cost: Callable[[list[list[np.ndarray]]], float],
    p: np.ndarray,
    *,
    deadline: float,
    cells: int = 30,
) -> tuple[list[list[np.ndarray]], float]:
    """Repeat looks only *after* the photos of ``routes``: each drone's last sortie gets a tail.

    Every photo of ``routes`` keeps its place and time; the candidate cells (the ``cells`` most
    likely) are inserted only into the tail of each drone's last sortie (after its last photo,
    before the flight home), and only tail looks are removed again, each change kept when
    ``cost`` falls (inf: the battery breaks). So for every target and every draw of the looks it
    needs, the result finds it no later than ``routes`` would within the first pass over the
    plan: the plan flown once can only gain on ``routes`` (only the next cycle starts later).
    Stops at ``deadline`` (:func:`time.perf_counter`).

    Examples
    --------
    >>> p = np.array([0.0, 0.9, 0.1])
    >>> t = np.array([[0, 1, 1], [1, 0, 1], [1, 1, 0]], float)
    >>> def cost(r):  # J_inf of one drone, no swap, the cycle = its flight
    ...     o = np.concatenate(r[0])
    ...     legs = t[np.r_[0, o], np.r_[o, 0]]
    ...     return expected_time_cyclic(o, np.cumsum(legs)[:-1], p, 0.5, legs.sum())
    >>> out, val = append_looks([[np.array([1, 2])]], cost, p, deadline=float("inf"))
    >>> out[0][0].tolist(), round(val, 3), round(cost([[np.array([1, 2])]]), 3)
    ([1, 2, 1], 3.3, 4.1)
    """
    best = [list(d) for d in routes]
    keep = [len(d[-1]) if d else 0 for d in best]  # the base photos of each last sortie
    best_cost = cost(best)
    cand = _candidates(p, cells)
    # the tail of each drone's last sortie: after its base photos
    slots = [(k, len(d) - 1, keep[k]) for k, d in enumerate(best) if d]
    improved = True
    while improved and time.perf_counter() < deadline:
        improved = False
        for c in cand:
            if time.perf_counter() >= deadline:
                break
            best, best_cost, moved = _insert_best(best, best_cost, c, slots, cost, deadline)
            improved |= moved
        for k, d in enumerate(best):
            if not d:
                continue
            for q in range(len(d[-1]) - 1, keep[k] - 1, -1):
                trial = [list(x) for x in best]
                trial[k][-1] = np.delete(best[k][-1], q)
                val = cost(trial)
                if val < best_cost - 1e-12 * max(1.0, abs(best_cost)):
                    best, best_cost, improved = trial, val, True
    return best, best_cost
