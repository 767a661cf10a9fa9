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

The planner
-----------
Each cell i gets its first look as a node of weight p_i P; the best further looks (k = 2..
``max_looks``, weight p_i (1 - P)^(k - 1) P, the ``extra`` heaviest of them) become copies of its
node with the same travel times (two looks in a row at one cell are forbidden: they would be one
photo). A minimum-latency solver orders all the nodes; since the weights of a cell's looks
decrease, the cost of any order is an upper bound on J of the same flight, with equality when each
cell's looks come in decreasing weight, which the optimum does. Then every further look whose
removal lowers the exact J is dropped (:func:`prune_looks`).
"""

from __future__ import annotations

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
) -> tuple[list[list[np.ndarray]], float]:
    """Drop repeat looks (nodes whose cell is looked at more than once) while ``cost`` falls.

    ``routes[k][j]`` are the nodes of drone k's sortie j; ``cost`` prices a whole plan (inf when
    infeasible). Visits are tried from the last one back; a pass repeats until nothing drops.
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
