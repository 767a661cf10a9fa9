"""Orienteering: the most prize within a distance or duration budget, return included (PyVRP).

PyVRP 0.14's prize-collecting model with one vehicle whose ``max_distance`` (or
``shift_duration``) is the budget. Matrices are scaled to integers and rounded *up*, so a tour
PyVRP accepts is within the budget in the real units too. The objective carries no distance cost
apart from a unit cost on the budgeted resource, with the prizes together worth a few budgets
(``_PRIZE_FACTORS``; each gets a share of the time and the better tour is kept): the travel cost
guides PyVRP's search (without it, it found 5-25 % less prize on OPLib in the same time). Any
budget PyVRP leaves unused is then filled by cheapest insertion of the remaining waypoints.

Each PyVRP run stops after ``max_iterations`` iterations, or at its share of ``time_limit_s`` if
that comes first: the same input and seed give the same tour unless the time cap is hit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from lmpath.errors import ConfigError, PlanningError

_UNITS = 1000.0  # integer units per metre (or second)
_PRIZE_FACTORS = (3.0, 20.0)
_MAX_ITERATIONS = 5000  # per prize scaling: ~1.5 s at 100 nodes, 2-4 s at 200-1000 (2 cores)


@dataclass(frozen=True, eq=False)
class OrienteeringResult:
    """A closed tour start -> order -> start within the budget.

    Attributes
    ----------
    order
        Visited nodes in tour order, the start excluded.
    prize
        Sum of the prizes of ``order``.
    length
        Tour distance (return included), in the matrix's units.
    duration
        Tour duration in the duration matrix's units, or None without one.
    seconds
        Wall time spent.
    """

    order: np.ndarray
    prize: float
    length: float
    duration: float | None
    seconds: float


def _ints(m: np.ndarray) -> np.ndarray:
    return np.ceil(np.asarray(m, dtype=float) * _UNITS - 1e-6).astype(np.int64)


def solve_orienteering(
    dist: np.ndarray,
    prizes: np.ndarray,
    start: int = 0,
    *,
    max_distance: float | None = None,
    durations: np.ndarray | None = None,
    max_duration: float | None = None,
    time_limit_s: float = 10.0,
    seed: int = 0,
    max_iterations: int = _MAX_ITERATIONS,
) -> OrienteeringResult:
    """Maximise the prize of a closed tour from ``start`` within the budget(s).

    Parameters
    ----------
    dist
        (n, n) distances.
    prizes
        (n,) non-negative prizes; the start's is ignored.
    max_distance, max_duration
        The budgets (at least one); ``max_duration`` needs ``durations``.
    time_limit_s, seed
        PyVRP's time cap (shared by the prize scalings) and seed.
    max_iterations
        PyVRP iterations per prize scaling: the work limit that normally ends each run.

    Examples
    --------
    >>> d = np.array([[0, 1, 1, 9], [1, 0, 1, 9], [1, 1, 0, 9], [9, 9, 9, 0]], float)
    >>> r = solve_orienteering(d, np.array([0, 1, 1, 5.0]), max_distance=4, time_limit_s=0.2)
    >>> sorted(r.order.tolist()), r.prize
    ([1, 2], 2.0)
    """

    t0 = time.perf_counter()
    n = len(dist)
    if max_distance is None and max_duration is None:
        raise ConfigError("the orienteering planner needs a distance or a duration budget")
    if max_duration is not None and durations is None:
        raise ConfigError("a duration budget needs a duration matrix")
    if max_iterations < 1:
        raise ConfigError(f"max_iterations must be at least 1, got {max_iterations}")
    p = np.asarray(prizes, dtype=float)
    top = float(np.max(np.delete(p, start))) if n > 1 else 0.0
    if n == 1 or top <= 0:
        return OrienteeringResult(
            np.empty(0, np.int64), 0.0, 0.0, 0.0 if durations is not None else None, 0.0
        )
    others = [i for i in range(n) if i != start]
    idx = np.array([start, *others])
    d = _ints(np.asarray(dist)[np.ix_(idx, idx)])
    dur = (
        _ints(np.asarray(durations)[np.ix_(idx, idx)])
        if durations is not None
        else np.zeros_like(d)
    )
    np.fill_diagonal(d, 0)  # PyVRP requires zero diagonals; staying put costs nothing
    np.fill_diagonal(dur, 0)
    big = np.iinfo(np.int64).max
    lim_d = big if max_distance is None else math.floor(max_distance * _UNITS + 1e-6)
    lim_t = big if max_duration is None else math.floor(max_duration * _UNITS + 1e-6)
    best: np.ndarray | None = None
    for k, factor in enumerate(_PRIZE_FACTORS):
        share = time_limit_s / len(_PRIZE_FACTORS)
        got = _pyvrp_run(
            d,
            dur,
            p[others],
            (lim_d, lim_t),
            max_distance is not None,
            factor,
            (max_iterations, share),
            seed + k,
        )
        if got is None:
            continue
        got = idx[got]
        got = _fill(np.asarray(dist), durations, p, start, got, max_distance, max_duration)
        if best is None or p[got].sum() > p[best].sum():
            best = got
    if best is None:
        raise PlanningError("the orienteering solver found no tour within the budget")
    order = best
    seq = np.r_[start, order, start]
    length = float(np.sum(np.asarray(dist)[seq[:-1], seq[1:]]))
    duration = (
        None if durations is None else float(np.sum(np.asarray(durations)[seq[:-1], seq[1:]]))
    )
    return OrienteeringResult(
        order, float(p[order].sum()), length, duration, time.perf_counter() - t0
    )


def _pyvrp_run(
    d: np.ndarray,
    dur: np.ndarray,
    prizes: np.ndarray,
    limits: tuple[int, int],
    by_distance: bool,
    factor: float,
    stop: tuple[int, float],
    seed: int,
) -> np.ndarray | None:
    """Visited rows of ``d`` (1-based: row 0 is the depot), or None if no feasible tour.

    ``limits`` is (distance, duration); ``stop`` is (iterations, seconds), whichever comes first.
    """
    import pyvrp
    from pyvrp.stop import MaxIterations, MaxRuntime, MultipleCriteria

    lim_d, lim_t = limits

    scale = factor * (lim_d if by_distance else lim_t) / max(float(prizes.sum()), 1e-300)
    ip = np.rint(prizes * scale).astype(np.int64)
    vt = pyvrp.VehicleType(
        num_available=1,
        max_distance=lim_d,
        shift_duration=lim_t,
        unit_distance_cost=int(by_distance),
        unit_duration_cost=int(not by_distance),
    )
    data = pyvrp.ProblemData(
        locations=[pyvrp.Location(0, 0) for _ in range(len(d))],
        clients=[
            pyvrp.Client(location=k, prize=int(ip[k - 1]), required=False) for k in range(1, len(d))
        ],
        depots=[pyvrp.Depot(location=0)],
        vehicle_types=[vt],
        distance_matrices=[d],  # type: ignore[list-item]
        duration_matrices=[dur],  # type: ignore[list-item]
    )
    criteria = MultipleCriteria([MaxIterations(stop[0]), MaxRuntime(stop[1])])
    res = pyvrp.solve(data, criteria, seed=seed, display=False, collect_stats=False)
    sol = res.best
    if not sol.is_feasible():
        return None
    locs = [c.location for c in data.clients()]
    return np.array(
        [locs[a.idx] for r in sol.routes() for a in r.schedule() if a.is_client()], dtype=np.int64
    )


def _fill(
    dist: np.ndarray,
    durations: np.ndarray | None,
    p: np.ndarray,
    start: int,
    order: np.ndarray,
    max_distance: float | None,
    max_duration: float | None,
) -> np.ndarray:
    """Insert unvisited nodes (most prize per added cost first) while the budgets allow."""
    seq = np.r_[start, order, start].astype(np.int64)
    left = np.setdiff1d(np.flatnonzero(p > 0), seq)
    while len(left):
        a, b = seq[:-1], seq[1:]
        ok = np.ones((len(left), len(a)), dtype=bool)
        added = np.zeros((len(left), len(a)))
        for mat, lim in ((dist, max_distance), (durations, max_duration)):
            if mat is None:
                continue
            add = (
                mat[a[None, :], left[:, None]] + mat[left[:, None], b[None, :]] - mat[a, b][None, :]
            )
            if lim is not None:
                ok &= float(np.sum(mat[a, b])) + add <= lim * (1 - 1e-12)
            if mat is dist:
                added = add
        if not ok.any():
            break
        ratio = np.where(ok, p[left][:, None] / np.maximum(added, 1e-9), -np.inf)
        u, pos = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
        seq = np.r_[seq[: pos + 1], left[u], seq[pos + 1 :]]
        left = np.delete(left, u)
    return seq[1:-1]
