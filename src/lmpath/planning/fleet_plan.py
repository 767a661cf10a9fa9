"""One call for search as teams fly it: N drones, battery sorties and imperfect detection together.

:func:`plan_fleet` plans on a plain time matrix (node indices as in the matrix; the pipeline's
:class:`~lmpath.planning.problem.PlanningProblem` has the launch at 0). Drones fly at the same
time, each its sorties one after another with a battery swap between them, all on one clock; the
objective is J_inf of :mod:`lmpath.planning.detection` (``objective="cyclic"``, the default: the
expected time to find when the plan is flown again until the target is found) or J =
E[min(T, end of the plan)] (``"horizon"``); both are sum_i p_i t_i when ``p_detect`` is 1.

Examples
--------
>>> t = np.array([[0, 1, 1], [1, 0, 2], [1, 2, 0]], float)
>>> fp = plan_fleet(t, np.array([0, 0.5, 0.5]), [0, 0])
>>> fp.expected_time_s, [len(d) for d in fp.sorties]
(1.0, [1, 1])
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from lmpath.errors import ConfigError
from lmpath.planning.detection import (
    append_looks,
    check_p_detect,
    expand_looks,
    expected_time_cyclic,
    expected_time_looks,
    improve_looks,
    prune_looks,
)
from lmpath.planning.fleet import _check, solve_multi_latency
from lmpath.planning.footprint_looks import LookModel
from lmpath.planning.sorties import solve_sorties, sortie_times

#: Above this many nodes the search over node copies (further looks, 1.5 x the nodes, a dense
#: matrix of them) is skipped: at 10,000 nodes building and solving it alone took 31 s of a 30 s
#: limit; repeat looks then come from ``improve_looks`` / ``append_looks`` only.
EXPAND_MAX = 2000


@dataclass(frozen=True, eq=False)
class FleetPlan:
    """The missions of a fleet.

    Attributes
    ----------
    starts
        Launch node of each drone.
    sorties
        ``sorties[k][j]``: the nodes drone k photographs on its sortie j, in order (a node may
        come back when ``p_detect < 1``).
    takeoff_s, duration_s
        ``[k][j]``: wall-clock take-off time and flight time (legs home included) of each sortie.
    expected_time_s
        The objective's value: J_inf (the plan repeated until the target is found) or J =
        E[min(T, end of the plan)]; sum_i p_i t_i with perfect detection.
    p_detect, battery_s, swap_s
        The settings it was planned for (``battery_s`` None: one sortie per drone).
    """

    starts: tuple[int, ...]
    sorties: tuple[tuple[np.ndarray, ...], ...]
    takeoff_s: tuple[np.ndarray, ...]
    duration_s: tuple[np.ndarray, ...]
    expected_time_s: float
    p_detect: float
    battery_s: float | None
    swap_s: float
    source: str = "search"  # "search", or "candidate" when a given candidate plan was better
    objective: str = "cyclic"  # "cyclic" (J_inf) or "horizon" (J)

    @property
    def n_missions(self) -> int:
        """Number of sorties over all drones (empty ones excluded)."""
        return sum(len(d) for d in self.sorties)

    def looks(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(cells, wall-clock times) of every photo of the plan."""
        cells, when = [], []
        for s, d in zip(self.starts, self.sorties, strict=True):
            _, _, arrive = sortie_times(times, s, d, self.swap_s)
            cells += list(d)
            when += arrive
        if not cells:
            return np.empty(0, np.int64), np.empty(0)
        return np.concatenate(cells).astype(np.int64), np.concatenate(when)


def _evaluate(
    t: np.ndarray,
    p: np.ndarray,
    starts: np.ndarray,
    routes: list[list[np.ndarray]],
    p_detect: float,
    battery_s: float | None,
    swap_s: float,
    objective: str = "cyclic",
    looks: LookModel | None = None,
) -> float:
    """The objective of a plan in original node indices; inf when a sortie breaks the battery.

    ``"cyclic"``: J_inf, the plan flown again every C = (last landing) + ``swap_s``;
    ``"horizon"``: J = E[min(T, last look)] (:mod:`lmpath.planning.detection`). With ``looks``
    (and P < 1) each photo looks at every piece of ground its footprint covers
    (:mod:`lmpath.planning.footprint_looks`), else at its own cell only.
    """
    cells, when = [], []
    end = 0.0
    for s, d0 in zip(starts, routes, strict=True):
        d = [o for o in d0 if len(o)]  # an emptied sortie is not flown
        for o in d:
            if len(o) > 1 and (o[1:] == o[:-1]).any():
                return float("inf")  # two looks in a row at one cell are one photo
        _, dur, arrive = sortie_times(t, int(s), d, swap_s)
        if battery_s is not None and len(dur) and dur.max() > battery_s * (1 + 1e-12):
            return float("inf")
        cells += list(d)
        when += arrive
        if len(dur):
            end = max(end, float(np.sum(dur)) + swap_s * (len(dur) - 1))
    if not cells:
        return 0.0 if objective == "horizon" or not (p > 0).any() else float("inf")
    c, w = np.concatenate(cells), np.concatenate(when)
    if looks is not None and p_detect < 1:
        p = looks.weights(p)
        c, w = looks.looks(c, w)
    if objective == "cyclic":
        return expected_time_cyclic(c, w, p, p_detect, end + swap_s)
    return expected_time_looks(c, w, p, p_detect)


def _solve(
    t: np.ndarray,
    w: np.ndarray,
    starts: np.ndarray,
    battery_s: float | None,
    swap_s: float,
    time_limit_s: float,
    seed: int,
    restarts: int,
    miss: float = 0.0,
) -> list[list[np.ndarray]]:
    """Routes minimising sum w t + miss * (the search's end), the end taken as the drones' mean."""
    end_weight = miss / len(starts)
    if battery_s is None:
        res = solve_multi_latency(
            t, w, starts, time_limit_s=time_limit_s, seed=seed, restarts=restarts,
            end_weight=end_weight,
        )  # fmt: skip
        return [[r] if len(r) else [] for r in res.routes]
    plans = solve_sorties(
        t, w, starts, battery_s=battery_s, swap_s=swap_s, time_limit_s=time_limit_s,
        seed=seed, restarts=restarts, end_weight=end_weight,
    )  # fmt: skip
    return [list(sp.sorties) for sp in plans]


def plan_fleet(
    times: np.ndarray,
    weights: np.ndarray,
    starts: Sequence[int] | np.ndarray,
    *,
    battery_s: float | None = None,
    swap_s: float = 120.0,
    p_detect: float = 1.0,
    max_looks: int = 3,
    time_limit_s: float = 30.0,
    seed: int = 0,
    restarts: int = 10,
    candidates: Sequence[Sequence[Sequence[np.ndarray]]] = (),
    objective: Literal["cyclic", "horizon"] = "cyclic",
    looks: LookModel | None = None,
    repeats: Literal["anywhere", "after"] = "anywhere",
    base: Sequence[Sequence[np.ndarray]] | None = None,
) -> FleetPlan:
    """Plan N drones (``starts``), optionally in sorties of ``battery_s``, for detection P.

    With ``p_detect < 1`` three plans are made, each on a quarter of the time limit: the plan
    for P = 1, the one with every cell looked at once and the miss charged at the end, and the
    one with further looks (:mod:`lmpath.planning.detection`; not above ``EXPAND_MAX`` nodes); the one with the lower objective
    is kept, so planning for P never makes the plan worse than planning for P = 1 (same search).
    ``candidates`` (``[drone][sortie] -> nodes``, e.g. the split coverage tour or a P-unaware
    plan) are priced by the same objective and taken instead when cheaper (``source ==
    "candidate"``); one that breaks the battery is ignored. With ``objective="cyclic"`` and
    P < 1 the best of them is then improved by inserting and removing repeat looks
    (:func:`~lmpath.planning.detection.improve_looks`) on the rest of the time limit, each
    change kept only when it lowers J_inf. ``looks`` (a
    :class:`~lmpath.planning.footprint_looks.LookModel` on the same nodes): with P < 1 every plan
    is priced, pruned and improved under the footprint model (a photo sees every piece of ground
    its footprint covers); None: the one-cell model. With P = 1 it is not used.

    ``repeats="after"`` (P < 1): the plan is the P-unaware plan (``base``, ``[drone][sortie] ->
    nodes``; default the best by sum p_i t_i of the P = 1 search, on 3/4 of the time limit, and
    the candidates) with repeat looks added only after each drone's last photo
    (:func:`~lmpath.planning.detection.append_looks`): no photo of the P-unaware plan is moved
    or delayed, so flown once it finds every target no later than that plan does.
    """
    if objective not in ("cyclic", "horizon"):
        raise ConfigError(f"objective must be 'cyclic' or 'horizon', got {objective!r}")
    if repeats not in ("anywhere", "after"):
        raise ConfigError(f"repeats must be 'anywhere' or 'after', got {repeats!r}")
    t_start = time.perf_counter()
    t, p, st = _check(times, weights, starts)
    p = p.copy()
    p[st] = 0.0
    pd = check_p_detect(p_detect)
    if looks is not None and looks.n_nodes != len(t):
        raise ConfigError(f"the look model has {looks.n_nodes} nodes, the time matrix {len(t)}")

    def cost(routes: list[list[np.ndarray]]) -> float:
        return _evaluate(t, p, st, routes, pd, battery_s, swap_s, objective, looks)

    if pd < 1 and repeats == "after":
        return _plan_after(
            t, p, st, cost, base, candidates, battery_s=battery_s, swap_s=swap_s, p_detect=pd,
            time_limit_s=time_limit_s, seed=seed, restarts=restarts, objective=objective,
            t_start=t_start,
        )  # fmt: skip
    share = time_limit_s if pd >= 1 else time_limit_s / 4
    # one look per cell: weights p P, the miss sum p (1 - P) charged at the end (scaling all
    # weights by P does not change the P = 1 problem)
    miss1 = float(p.sum()) * (1.0 - pd)
    best = _solve(t, p * pd, st, battery_s, swap_s, share, seed, restarts, miss1)
    best_cost = cost(best)
    if pd < 1:
        # the plan for P = 1 (no miss term), priced by the same J: the search above may miss it
        plain = _solve(t, p, st, battery_s, swap_s, share, seed, restarts)
        if (val := cost(plain)) < best_cost:
            best, best_cost = plain, val
        if len(t) <= EXPAND_MAX:
            best, best_cost = _expanded(
                t, p, st, cost, best, best_cost, pd, max_looks, battery_s, swap_s, share, seed,
                restarts, t_start + time_limit_s,
            )  # fmt: skip
    source = "search"
    for cand in candidates:
        c = [[np.asarray(o, dtype=np.int64) for o in d] for d in cand]
        if len(c) == len(st) and (val := cost(c)) < best_cost:
            best, best_cost, source = c, val, "candidate"
    if pd < 1 and objective == "cyclic":
        deadline = t_start + time_limit_s
        better, val = improve_looks(best, cost, p, deadline=max(deadline, time.perf_counter()))
        if val < best_cost:
            best, best_cost = better, val
    best = [[o for o in d if len(o)] for d in best]
    return timed_plan(
        t, st, best, float(best_cost), p_detect=pd, battery_s=battery_s, swap_s=swap_s,
        source=source, objective=objective,
    )  # fmt: skip


def _plan_after(
    t: np.ndarray,
    p: np.ndarray,
    st: np.ndarray,
    cost: Callable[[list[list[np.ndarray]]], float],
    base: Sequence[Sequence[np.ndarray]] | None,
    candidates: Sequence[Sequence[Sequence[np.ndarray]]],
    *,
    battery_s: float | None,
    swap_s: float,
    p_detect: float,
    time_limit_s: float,
    seed: int,
    restarts: int,
    objective: str,
    t_start: float,
) -> FleetPlan:
    """``repeats="after"`` of :func:`plan_fleet`: the P-unaware plan, repeat looks appended."""
    source = "candidate"
    if base is None:

        def cost1(routes: list[list[np.ndarray]]) -> float:  # sum p_i t_i
            return _evaluate(t, p, st, routes, 1.0, battery_s, swap_s, objective)

        source = "search"
        plan = _solve(t, p, st, battery_s, swap_s, 0.75 * time_limit_s, seed, restarts)
        best_cost = cost1(plan)
        for cand in candidates:
            c = [[np.asarray(o, dtype=np.int64) for o in d] for d in cand]
            if len(c) == len(st) and (val := cost1(c)) < best_cost:
                plan, best_cost, source = c, val, "candidate"
    else:
        plan = [[np.asarray(o, dtype=np.int64) for o in d] for d in base]
        if len(plan) != len(st):
            raise ConfigError(f"base plan has {len(plan)} drones, starts {len(st)}")
    deadline = max(t_start + time_limit_s, time.perf_counter())
    plan = [[o for o in d if len(o)] for d in plan]
    best, val = append_looks(plan, cost, p, deadline=deadline)
    return timed_plan(
        t, st, best, float(val), p_detect=p_detect, battery_s=battery_s, swap_s=swap_s,
        source=source, objective=objective,
    )  # fmt: skip


def _expanded(
    t: np.ndarray,
    p: np.ndarray,
    st: np.ndarray,
    cost: Callable[[list[list[np.ndarray]]], float],
    best: list[list[np.ndarray]],
    best_cost: float,
    pd: float,
    max_looks: int,
    battery_s: float | None,
    swap_s: float,
    share: float,
    seed: int,
    restarts: int,
    deadline: float,
) -> tuple[list[list[np.ndarray]], float]:
    """The search over node copies (further looks), pruned; kept when cheaper than ``best``."""
    tx, wx, cell_of = expand_looks(t, p, pd, st, max_looks=max_looks, extra=len(t) // 2)
    miss = float(p.sum()) - float(wx.sum())  # with every further look taken
    raw = _solve(tx, wx, st, battery_s, swap_s, share, seed, restarts, miss)

    def cost_x(routes: list[list[np.ndarray]]) -> float:
        return cost([[cell_of[o] for o in d] for d in routes])

    pruned, val = prune_looks(raw, cost_x, cell_of, deadline=deadline)
    if val < best_cost:
        return [[cell_of[o] for o in d] for d in pruned], val
    return best, best_cost


def timed_plan(
    t: np.ndarray,
    starts: Sequence[int] | np.ndarray,
    sorties: Sequence[Sequence[np.ndarray]],
    expected_time_s: float,
    *,
    p_detect: float,
    battery_s: float | None,
    swap_s: float,
    source: str = "search",
    objective: str = "cyclic",
) -> FleetPlan:
    """The :class:`FleetPlan` of ``sorties[k][j]`` flown from ``starts[k]``, with each sortie's
    take-off and flight time on the leg times ``t`` (swaps of ``swap_s`` between sorties)."""
    take, dur = [], []
    for s, d in zip(starts, sorties, strict=True):
        a, b, _ = sortie_times(t, int(s), d, swap_s)
        take.append(a)
        dur.append(b)
    return FleetPlan(
        starts=tuple(int(s) for s in starts),
        sorties=tuple(tuple(np.asarray(o, dtype=np.int64) for o in d) for d in sorties),
        takeoff_s=tuple(take),
        duration_s=tuple(dur),
        expected_time_s=float(expected_time_s),
        p_detect=p_detect,
        battery_s=battery_s,
        swap_s=float(swap_s),
        source=source,
        objective=objective,
    )
