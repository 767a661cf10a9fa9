"""A closed TSP tour through chosen nodes: LKH-3 (via elkai) when installed, else fast-tsp.

LKH stops after a fixed number of trials from a fixed seed, so the same matrix gives the same
tour on any machine. fast-tsp seeds its random search from the clock and is cut by the wall
clock; its tours differ run to run. Either way the tour is rotated to ``start`` and oriented so
that its first node has the lower id of the two neighbours of ``start``.
"""

from __future__ import annotations

import importlib.util
import logging
import time
from typing import TYPE_CHECKING, Literal

import numpy as np

from lmpath.errors import PlanningError, require

if TYPE_CHECKING:
    from lmpath.planning.problem import PlanningProblem

_MAX_INT = 65535  # fast-tsp accepts integer distances up to 65535; LKH gets the same integers
_MAX_TRIALS = 500  # LKH's trials (its default is n): ~5 s at 1000 nodes, ~8 s at 2000
_ASCENT_PERIOD = 100  # LKH's INITIAL_PERIOD (default n / 2): 1.8 s instead of 4 s at 2000 nodes

#: above this many nodes, a tour whose legs are all straight is planned from the coordinates
#: (:func:`tsp_tour_xy`) instead of the n^2 distance matrix, when LKH is installed
XY_ABOVE = 2000

TspSolver = Literal["auto", "lkh", "fast-tsp"]
log = logging.getLogger("lmpath")
_told: list[bool] = []  # the fast-tsp fallback is logged once per process, not at every tour


def tsp_tour(
    dist: np.ndarray,
    nodes: np.ndarray,
    *,
    time_limit_s: float,
    start: int = 0,
    solver: TspSolver = "auto",
    seed: int = 0,
) -> np.ndarray:
    """Order of ``nodes`` (excluding ``start``) on a short closed tour start -> ... -> start.

    Parameters
    ----------
    dist
        Symmetric distance matrix over all nodes.
    nodes
        The nodes to visit besides ``start``.
    time_limit_s
        Safety cap. LKH (``"lkh"``) runs ``min(n, 500)`` trials from ``seed`` and gives the same
        tour for the same input unless this cap ends its trials first (then the tour depends on
        machine speed; the candidate-set preprocessing, ~2 s at 2000 nodes, comes on top).
        fast-tsp (``"fast-tsp"``) returns early once converged, else at the cap; its tours
        differ run to run.
    solver
        ``"auto"``: LKH when ``elkai`` is installed (``pip install 'lmpath[lkh]'``), else fast-tsp.
    seed
        LKH's seed (mapped to 1 ... 2**31 - 1: LKH's 0 would mean the clock).

    Examples
    --------
    >>> d = np.array([[0, 1, 2, 1], [1, 0, 1, 2], [2, 1, 0, 1], [1, 2, 1, 0]], float)
    >>> tsp_tour(d, np.array([1, 2, 3]), time_limit_s=1).tolist()
    [1, 2, 3]
    """
    nodes = np.asarray(nodes, dtype=np.int64)
    if len(nodes) <= 2:
        return np.sort(nodes)
    sub = np.r_[start, nodes]
    d = dist[np.ix_(sub, sub)]
    if not np.isfinite(d).all():
        raise PlanningError("some chosen waypoints cannot reach each other on a clear path")
    d = (d + d.T) / 2
    scale = _MAX_INT / max(float(d.max()), 1e-9)
    di = np.rint(d * scale).astype(np.int64)
    np.fill_diagonal(di, 0)
    if _use_lkh(solver):
        cyc = _lkh(di, time_limit_s, seed)
    else:
        import fast_tsp

        cyc = np.asarray(
            fast_tsp.find_tour(di.tolist(), float(time_limit_s), stop_when_converged=True),
            dtype=np.int64,
        )
    return sub[_canonical(cyc)]


def tour_time_cap(solver: TspSolver, time_limit_s: float) -> float:
    """The clock a TSP planner gives its tour: the planner's whole limit for LKH, which stops on
    its trials (so the tour repeats) unless that limit comes first; at most 10 s for fast-tsp,
    which the clock cuts unless it converges first.

    >>> tour_time_cap("fast-tsp", 30.0)
    10.0
    """
    return float(time_limit_s) if _use_lkh(solver) else min(float(time_limit_s), 10.0)


def _use_lkh(solver: TspSolver) -> bool:
    if solver == "lkh":
        require("elkai", extra="lkh")
        return True
    if solver == "fast-tsp":
        return False
    if solver != "auto":
        raise PlanningError(f"unknown TSP solver {solver!r}: choose auto, lkh or fast-tsp")
    if importlib.util.find_spec("elkai") is not None:
        return True
    if not _told:
        _told.append(True)
        log.info("elkai is not installed: TSP tours come from fast-tsp and differ run to run")
    return False


def _lkh(di: np.ndarray, time_limit_s: float, seed: int) -> np.ndarray:
    """LKH-3 tour (0-based cycle) on an integer symmetric matrix."""
    n = len(di)
    params = (
        f"RUNS = 1\nMAX_TRIALS = {min(n, _MAX_TRIALS)}\nINITIAL_PERIOD = {_ASCENT_PERIOD}\n"
        f"SEED = {int(seed) % (2**31 - 1) + 1}\n"
        f"TIME_LIMIT = {max(float(time_limit_s), 0.01)}\nTRACE_LEVEL = 0\nPROBLEM_FILE = :stdin:\n"
    )
    problem = (
        f"TYPE : TSP\nDIMENSION : {n}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
        "EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n"
        + " ".join(map(str, di.ravel().tolist()))
        + "\nEOF\n"
    )
    return _solve_lkh(params, problem, n, time_limit_s)


def _solve_lkh(params: str, problem: str, n: int, time_limit_s: float) -> np.ndarray:
    """LKH's 0-based cycle over ``n`` nodes; warns when its time limit may have cut its trials.

    LKH checks its clock between trials: a run that lasts the whole limit may have stopped there,
    and then a faster or less loaded machine runs more trials and can return another tour.
    """
    from elkai import _elkai

    t0 = time.perf_counter()
    cyc = np.asarray(_elkai.solve_problem(params, problem), dtype=np.int64) - 1
    wall = time.perf_counter() - t0
    if len(cyc) != n or not np.array_equal(np.sort(cyc), np.arange(n)):
        raise PlanningError(f"LKH returned an invalid tour over {n} nodes")
    if wall >= time_limit_s:
        log.warning(
            "the TSP tour over %d waypoints may have stopped on its %.3g s time limit before its "
            "%d trials (it took %.1f s): it can then differ between machines (for coverage-tsp "
            "and threshold, a longer [planner] time_limit_s lets it end on its trials)",
            n,
            time_limit_s,
            min(n, _MAX_TRIALS),
            wall,
        )
    return cyc


def problem_tour(
    problem: PlanningProblem,
    nodes: np.ndarray,
    *,
    time_limit_s: float,
    solver: TspSolver = "auto",
    seed: int = 0,
) -> np.ndarray:
    """:func:`tsp_tour` through ``nodes`` of ``problem`` (node 0 the launch), as cheaply as it can.

    Above :data:`XY_ABOVE` nodes, when no leg goes round a corner (no blocked legs) and LKH is
    the solver, the tour comes from the coordinates (:func:`tsp_tour_xy`: the same distances,
    no n^2 matrix); otherwise from ``problem.dist_m``.
    """
    nodes = np.asarray(nodes, dtype=np.int64)
    if len(nodes) > XY_ABOVE and not len(problem.blocked.i) and _use_lkh(solver):
        return tsp_tour_xy(problem.nodes_xy, nodes, time_limit_s=time_limit_s, seed=seed)
    return tsp_tour(problem.dist_m, nodes, time_limit_s=time_limit_s, solver=solver, seed=seed)


def tsp_tour_xy(
    xy: np.ndarray,
    nodes: np.ndarray,
    *,
    time_limit_s: float,
    start: int = 0,
    seed: int = 0,
) -> np.ndarray:
    """:func:`tsp_tour` on straight-line distances between points, without a distance matrix.

    For a travel model whose legs are all straight (a convex fence without no-fly zones): LKH
    reads the coordinates (``EUC_2D``, decimetres) and takes its candidate edges from the
    Delaunay triangulation, so memory grows with n, not n^2 (the matrix form needs about 90
    bytes per entry: 9 GB at 10,000 nodes). Needs LKH (``elkai``).

    Parameters
    ----------
    xy
        (n, 2) coordinates of all nodes in metres.
    nodes, time_limit_s, start, seed
        As in :func:`tsp_tour`; the time limit is LKH's own (its preprocessing comes on top,
        about 3 s at 10,000 nodes).

    Examples
    --------
    >>> xy = np.array([[0, 0], [10, 0], [10, 10], [0, 10], [5, 0]], float)
    >>> tsp_tour_xy(xy, np.array([1, 2, 3, 4]), time_limit_s=1).tolist()
    [3, 2, 1, 4]
    """
    require("elkai", extra="lkh")
    nodes = np.asarray(nodes, dtype=np.int64)
    if len(nodes) <= 2:
        return np.sort(nodes)
    sub = np.r_[start, nodes]
    pts = np.asarray(xy, dtype=np.float64)[sub]
    if not np.isfinite(pts).all():
        raise PlanningError("some waypoints have no finite coordinates")
    pts = np.rint((pts - pts.min(axis=0)) * 10.0).astype(np.int64)
    n = len(sub)
    params = (
        f"RUNS = 1\nMAX_TRIALS = {min(n, _MAX_TRIALS)}\nSUBGRADIENT = NO\n"
        f"CANDIDATE_SET_TYPE = DELAUNAY\nSEED = {int(seed) % (2**31 - 1) + 1}\n"
        f"TIME_LIMIT = {max(float(time_limit_s), 0.01)}\nTRACE_LEVEL = 0\nPROBLEM_FILE = :stdin:\n"
    )
    coords = "\n".join(f"{k + 1} {x} {y}" for k, (x, y) in enumerate(pts.tolist()))
    problem = (
        f"TYPE : TSP\nDIMENSION : {n}\nEDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n"
        f"{coords}\nEOF\n"
    )
    return sub[_canonical(_solve_lkh(params, problem, n, time_limit_s))]


def _canonical(cyc: np.ndarray) -> np.ndarray:
    """The cycle rotated to 0 (dropped), its first node the lower of 0's two neighbours.

    >>> _canonical(np.array([2, 0, 3, 1])).tolist()
    [2, 1, 3]
    """
    k = int(np.flatnonzero(cyc == 0)[0])
    rest = np.r_[cyc[k + 1 :], cyc[:k]]
    return rest if rest[0] < rest[-1] else rest[::-1].copy()
