r"""The paper's minimum-expected-time ILP, kept exactly as written as the reference.

With nodes :math:`V` (start :math:`b`), travel times :math:`c_{ij}`, weights :math:`p_i`, binary arc
variables :math:`x_{ij}` (:math:`i \ne j`) and arrival times :math:`t_i \ge 0`:

.. math::

    \min \sum_{i \ne b} p_i t_i
    \quad\text{s.t.}\quad
    \sum_{j} x_{ij} = 1,\; \sum_{j} x_{ji} = 1 \;\; \forall i, \qquad
    t_b = 0, \qquad
    t_j \ge t_i + c_{ij} - M (1 - x_{ij}) \;\; \forall i \ne j,\ j \ne b.

The tour closes at :math:`b`; the big-M time constraints forbid subtours that avoid :math:`b`.
:math:`M` is the sum over nodes of their longest outgoing arc, an upper bound on any arrival time.
With ``count_return`` one more time variable :math:`t_r \ge t_i + c_{ib} - M (1 - x_{ib})` enters the
objective with weight 1. Its LP relaxation is weak (the big-M rows vanish at fractional ``x``), which
is why :func:`lmpath.planning.exact.solve_exact` exists.
"""

from __future__ import annotations

import time

import numpy as np

from lmpath.planning.exact._highs import RowBuilder, solve_mip
from lmpath.planning.exact._instance import (
    Instance,
    check_instance,
    heuristic_order,
    route_objective,
)
from lmpath.planning.exact._result import make_result
from lmpath.planning.result import LatencyResult


def arc_index(n: int) -> np.ndarray:
    """(n, n) column index of arc (i, j) among the n (n - 1) arc variables; -1 on the diagonal."""
    idx = np.full((n, n), -1, dtype=np.int64)
    off = ~np.eye(n, dtype=bool)
    idx[off] = np.arange(n * (n - 1))
    return idx


def follow_arcs(x: np.ndarray, start: int) -> np.ndarray:
    """Visit order from an (n, n) 0/1 successor matrix, starting after ``start``."""
    n = x.shape[0]
    order: list[int] = []
    here = start
    for _ in range(n - 1):
        here = int(np.argmax(x[here]))
        if here == start or here in order:
            break
        order.append(here)
    return np.array(order, dtype=np.int64)


def solve_paper_ilp(
    times: np.ndarray,
    weights: np.ndarray,
    start: int = 0,
    *,
    time_limit_s: float = 60.0,
    count_return: bool = False,
) -> LatencyResult:
    """Solve the paper's big-M ILP on HiGHS (the reference; slow beyond about 8 waypoints).

    Parameters
    ----------
    times
        (n, n) non-negative travel times (seconds); need not be symmetric.
    weights
        (n,) non-negative weights p_i; the start's weight is ignored.
    start
        Index of the launch node.
    time_limit_s
        Wall-clock limit for HiGHS; on expiry the best route so far comes back with its bound and gap.
    count_return
        Count the arrival back at the start with weight 1 (TSPLIB minimum-latency convention).

    Returns
    -------
    LatencyResult
        ``method="paper-ilp"``; ``bound`` is HiGHS's dual bound.

    Examples
    --------
    >>> t = np.array([[0, 1, 5], [1, 0, 2], [5, 2, 0]], dtype=float)
    >>> res = solve_paper_ilp(t, np.array([0.0, 1.0, 1.0]))
    >>> res.order.tolist(), res.objective, res.proven_optimal
    ([1, 2], 4.0, True)
    """
    t0 = time.perf_counter()
    inst = check_instance(times, weights, start, count_return=count_return)
    if inst.n <= 2:
        order = inst.others
        return make_result(inst, order, route_objective(inst, order), t0, "paper-ilp")
    cost, lower, upper, integer, rows = _model(inst)
    out = solve_mip(cost, lower, upper, integer, rows, deadline=t0 + time_limit_s)
    n = inst.n
    if out.values is not None:
        x = np.zeros((n, n))
        idx = arc_index(n)
        off = idx >= 0
        x[off] = out.values[idx[off]]
        order = follow_arcs(x, inst.start)
    else:  # no incumbent before the limit: fall back on the quick heuristic, still with a bound
        order = heuristic_order(inst)
    return make_result(inst, order, out.bound, t0, "paper-ilp")


def _model(inst: Instance) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, RowBuilder]:
    n, b, c = inst.n, inst.start, inst.times
    idx = arc_index(n)
    n_arcs = n * (n - 1)
    t_col = n_arcs + np.arange(n)  # arrival time of each node
    r_col = n_arcs + n  # the counted return, if any
    ncol = n_arcs + n + (1 if inst.ret else 0)
    big_m = float(c.max(axis=1).sum())
    rows = RowBuilder()
    nodes = np.arange(n)
    out_cols = np.array([idx[i][idx[i] >= 0] for i in nodes])
    in_cols = np.array([idx[:, j][idx[:, j] >= 0] for j in nodes])
    rows.add(out_cols, 1.0, 1.0, 1.0)
    rows.add(in_cols, 1.0, 1.0, 1.0)
    ii, jj = np.nonzero((idx >= 0) & (nodes[None, :] != b))
    # t_j - t_i - M x_ij >= c_ij - M
    rows.add(
        np.stack([t_col[jj], t_col[ii], idx[ii, jj]], axis=1),
        np.array([1.0, -1.0, -big_m]),
        c[ii, jj] - big_m,
        np.inf,
    )
    if inst.ret:
        back = nodes[nodes != b]
        cols = np.stack([np.full(back.size, r_col), t_col[back], idx[back, b]], axis=1)
        rows.add(cols, np.array([1.0, -1.0, -big_m]), c[back, b] - big_m, np.inf)
    cost = np.zeros(ncol)
    cost[t_col] = inst.weights
    if inst.ret:
        cost[r_col] = inst.ret
    lower = np.zeros(ncol)
    upper = np.full(ncol, big_m)
    upper[:n_arcs] = 1.0
    upper[t_col[b]] = 0.0
    integer = np.zeros(ncol, dtype=bool)
    integer[:n_arcs] = True
    return cost, lower, upper, integer, rows
