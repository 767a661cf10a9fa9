r"""Held-Karp dynamic programming for the weighted minimum-latency path (exact, for small m).

Write the objective arc by arc: an arc flown while the still-unvisited weight is :math:`R` adds
:math:`c_{ij} R` (every unvisited node waits through it). With :math:`W` the total weight, :math:`r`
the weight of the counted return (0 or 1) and :math:`w(S)` the weight of a visited set :math:`S`,

.. math::

    F(\{j\}, j) = c_{bj} (W + r), \qquad
    F(S \cup \{k\}, k) = \min_{j \in S} F(S, j) + c_{jk} \bigl(W + r - w(S)\bigr),

and the optimum is :math:`\min_j F(V, j) + r\, c_{jb}`. The remaining weight depends only on
:math:`S`, so the recursion is exact. It takes :math:`O(2^m m^2)` time and :math:`O(2^m m)` memory
(m = 20: about 0.2 GB), vectorised with numpy one layer of equal-size subsets at a time.
"""

from __future__ import annotations

import logging
import time

import numpy as np

from lmpath.errors import PlanningError
from lmpath.planning.exact._instance import Instance

log = logging.getLogger("lmpath")

#: Largest number of waypoints the DP accepts (memory grows as 2^m m: 22 is about 0.8 GB).
DP_MAX_M = 22


class DpTimeout(Exception):
    """Raised inside :func:`dp_order` when the deadline passes (checked before every step)."""


def dp_order(inst: Instance, deadline: float | None = None) -> tuple[np.ndarray, float]:
    """Optimal order and objective by subset DP; raises :class:`DpTimeout` past ``deadline``.

    Examples
    --------
    >>> from lmpath.planning.exact._instance import check_instance
    >>> t = np.array([[0, 1, 5], [1, 0, 2], [5, 2, 0]], dtype=float)
    >>> order, obj = dp_order(check_instance(t, [0, 1, 1], 0))
    >>> order.tolist(), obj
    ([1, 2], 4.0)
    """
    others = inst.others
    m = others.size
    if m > DP_MAX_M:
        raise PlanningError(f"the subset DP takes at most {DP_MAX_M} waypoints, got {m}")
    if m == 0:
        return others.astype(np.int64), 0.0
    c = inst.times[np.ix_(others, others)]
    w = inst.weights[others]
    full = (1 << m) - 1
    masks = np.arange(1 << m, dtype=np.int64)
    rem = np.full(masks.size, inst.weights.sum() + inst.ret)  # weight unvisited after each set
    size = np.zeros(masks.size, dtype=np.int8)
    for b in range(m):
        bit = (masks >> b) & 1
        rem -= bit * w[b]
        size += bit.astype(np.int8)
    f = np.full((1 << m, m), np.inf)
    single = 1 << np.arange(m)
    f[single, np.arange(m)] = inst.times[inst.start, others] * (inst.weights.sum() + inst.ret)
    for k in range(2, m + 1):
        layer = masks[size == k]
        for j in range(m):
            if deadline is not None and time.perf_counter() > deadline:
                raise DpTimeout
            sets = layer[(layer >> j) & 1 == 1]
            prev = sets ^ (1 << j)
            cand = f[prev]
            cand += np.multiply.outer(rem[prev], c[:, j])
            f[sets, j] = cand.min(axis=1)
    final = f[full] + inst.ret * inst.times[others, inst.start]
    last = int(np.argmin(final))
    objective = float(final[last])
    return others[_backtrack(f, c, rem, last)].astype(np.int64), objective


def _backtrack(f: np.ndarray, c: np.ndarray, rem: np.ndarray, last: int) -> np.ndarray:
    """Recover the optimal order from the value table (no parent table: it would double memory)."""
    m = f.shape[1]
    mask = (1 << m) - 1
    order = [last]
    while len(order) < m:
        j = order[-1]
        prev = mask ^ (1 << j)
        order.append(int(np.argmin(f[prev] + c[:, j] * rem[prev])))
        mask = prev
    return np.array(order[::-1], dtype=np.int64)
