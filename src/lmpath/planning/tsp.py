"""A closed TSP tour through chosen nodes with fast-tsp (integer, symmetric matrix)."""

from __future__ import annotations

import numpy as np

from lmpath.errors import PlanningError

_MAX_INT = 65535  # fast-tsp accepts integer distances up to 65535


def tsp_tour(
    dist: np.ndarray, nodes: np.ndarray, *, time_limit_s: float, start: int = 0
) -> np.ndarray:
    """Order of ``nodes`` (excluding ``start``) on a short closed tour start -> ... -> start.

    Parameters
    ----------
    dist
        Symmetric distance matrix over all nodes.
    nodes
        The nodes to visit besides ``start``.
    time_limit_s
        fast-tsp's budget; it returns early once converged.

    Examples
    --------
    >>> d = np.array([[0, 1, 2, 1], [1, 0, 1, 2], [2, 1, 0, 1], [1, 2, 1, 0]], float)
    >>> tsp_tour(d, np.array([1, 2, 3]), time_limit_s=1).tolist() in ([1, 2, 3], [3, 2, 1])
    True
    """
    import fast_tsp

    nodes = np.asarray(nodes, dtype=np.int64)
    if len(nodes) <= 2:
        return nodes.copy()
    sub = np.r_[start, nodes]
    d = dist[np.ix_(sub, sub)]
    if not np.isfinite(d).all():
        raise PlanningError("some chosen waypoints cannot reach each other on a clear path")
    d = (d + d.T) / 2
    scale = _MAX_INT / max(float(d.max()), 1e-9)
    tour = fast_tsp.find_tour(
        np.rint(d * scale).astype(int).tolist(), float(time_limit_s), stop_when_converged=True
    )
    cyc = np.asarray(tour, dtype=np.int64)
    k = int(np.flatnonzero(cyc == 0)[0])
    cyc = np.r_[cyc[k:], cyc[:k]]
    return sub[cyc[1:]]
