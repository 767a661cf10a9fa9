"""Several launch points: one drone (or a few) per launch, every sortie home to its own launch.

The pipeline's :class:`~lmpath.planning.problem.PlanningProblem` has its launch at node 0;
:func:`with_launches` appends the further launch points after the waypoints (nodes ``m + 1 ..``,
weight 0, no photo), with the same clear-path travel model from and to each of them, so the
matrix solvers of :mod:`lmpath.planning.fleet` get one start node per drone and every route, and
every sortie of :mod:`lmpath.planning.sorties`, starts and ends at its drone's own launch.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from lmpath.errors import ConfigError, LmpathError, PlanningError
from lmpath.mission.model import PlanFile
from lmpath.planning.problem import PlanningProblem, _via_launch
from lmpath.types import SearchArea


def launch_points(
    plan: PlanFile, area: SearchArea, launches_latlon: Sequence[Sequence[float]]
) -> np.ndarray:
    """The launch points (lat, lon) in ``area``'s frame, (L, 2), each checked as ``--launch`` is.

    Raises
    ------
    ConfigError
        A launch outside the fence or inside a no-fly zone, naming which launch (1-based).
    """
    from lmpath.geo.area import build_search_area

    out = []
    n = len(launches_latlon)
    for k, (lat, lon) in enumerate(launches_latlon):
        ll = np.array([float(lon), float(lat)])
        try:
            build_search_area(plan, launch_lonlat=ll, frame=area.frame)
        except LmpathError as exc:
            raise ConfigError(f"launch {k + 1} of {n}: {exc.message}") from None
        out.append(area.frame.to_local(ll.reshape(1, 2))[0])
    return np.array(out, dtype=float).reshape(-1, 2)


def with_launches(problem: PlanningProblem, extra_xy: np.ndarray) -> PlanningProblem:
    """``problem`` with the launch points ``extra_xy`` (k, 2) added as nodes ``m + 1 .. m + k``.

    Raises
    ------
    PlanningError
        A launch from which some waypoint cannot be reached on a clear path (not even over the
        first launch), naming the launch.
    """
    extra = np.asarray(extra_xy, dtype=float).reshape(-1, 2)
    if not len(extra):
        return problem
    if problem.n_launches != 1:
        raise ConfigError("with_launches takes a problem with one launch")
    nodes = np.vstack([problem.nodes_xy, extra])
    blocked = problem.graph.blocked_legs(nodes)
    via = _via_launch(blocked, nodes)
    first = problem.m + 1
    bad = ~np.isfinite(blocked.length) & ((blocked.i >= first) | (blocked.j >= first))
    if bad.any():
        k = int(max(blocked.i[bad][0], blocked.j[bad][0]))
        lon, lat = problem.area.frame.to_wgs84(nodes[k : k + 1])[0]
        raise PlanningError(
            f"launch {k - problem.m + 1} (lat {lat:.7f}, lon {lon:.7f}) cannot reach every "
            f"waypoint on a clear path (it lies in a part of the fence the first launch's "
            f"waypoints cannot be flown to from): move it"
        )
    return dataclasses.replace(
        problem, nodes_xy=nodes, blocked=blocked, _via_launch=via, n_launches=1 + len(extra)
    )


def drone_starts(launch_nodes: np.ndarray, uavs: int) -> np.ndarray:
    """Each drone's start node: ``uavs`` drones at one launch, else ``uavs / L`` at each of L.

    >>> drone_starts(np.array([0]), 3).tolist(), drone_starts(np.array([0, 9]), 1).tolist()
    ([0, 0, 0], [0, 9])
    >>> drone_starts(np.array([0, 9]), 4).tolist()
    [0, 0, 9, 9]
    """
    nodes = np.asarray(launch_nodes, dtype=np.int64)
    n = len(nodes)
    if n == 1:
        return np.repeat(nodes, uavs)
    if uavs == 1:
        return nodes.copy()
    if uavs % n:
        raise ConfigError(
            f"uavs = {uavs} with {n} launch points: give a multiple of {n} (that many drones "
            f"at each launch) or leave uavs at 1 (one drone per launch)"
        )
    return np.repeat(nodes, uavs // n)
