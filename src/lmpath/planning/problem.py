"""The travel model every planner shares: one distance and one time matrix over launch + waypoints.

Node 0 is the launch point, node ``i + 1`` is waypoint ``i``. The time of the leg i -> j is

    T[i, j] = d[i, j] / v + (dwell_s + turn_penalty_s) * [i is a waypoint] + turn_penalty_s * corners(i, j)

so the dwell (the photo) and the turn at a waypoint are paid when leaving it, and a waypoint's
visit time is its arrival time. The turn penalty is charged at every interior vertex of the flown
path (a stop-and-turn multirotor model). Distances are shortest clear paths of
:class:`~lmpath.planning.visibility.TravelGraph`: inside the fence, outside every no-fly zone,
keeping ``safety_margin_m`` from both except near an end point that itself lies inside the margin.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lmpath.errors import ConfigError, PlanningError
from lmpath.params import PlannerParams
from lmpath.planning.visibility import TravelGraph
from lmpath.types import SearchArea, Waypoints


@dataclass(frozen=True, eq=False)
class PlanningProblem:
    """Launch, waypoints and the shared travel model of one mission.

    Attributes
    ----------
    area
        The search area the distances were computed in.
    waypoints
        The search waypoints (``m`` of them) and their probabilities.
    nodes_xy
        (m + 1, 2): launch first, then the waypoints.
    dist_m, time_s
        (m + 1, m + 1) shortest clear path lengths and leg times (index 0 = launch).
    speed_m_s, dwell_s, turn_penalty_s, safety_margin_m
        The travel model.
    line_spacing_m, footprint_m
        Camera geometry for the coverage baselines: spacing of survey lines and the (across-track,
        along-track) size of one photo on the ground.
    graph
        The visibility graph, for routing points that are not nodes (lawnmower lines).
    dropped
        Indices (into the waypoints given to :func:`build_problem`) of those no clear path
        reaches from the launch point; they are not in ``waypoints``.
    """

    area: SearchArea
    waypoints: Waypoints
    nodes_xy: np.ndarray
    dist_m: np.ndarray
    time_s: np.ndarray
    speed_m_s: float
    dwell_s: float
    turn_penalty_s: float
    safety_margin_m: float
    line_spacing_m: float
    footprint_m: tuple[float, float]
    graph: TravelGraph
    _last: np.ndarray
    _first: np.ndarray
    dropped: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    _via_launch: np.ndarray | None = None

    @property
    def m(self) -> int:
        """Number of waypoints."""
        return len(self.waypoints)

    @property
    def weights(self) -> np.ndarray:
        """(m + 1,) node weights for the matrix solvers: 0 for the launch, then p."""
        return np.r_[0.0, self.waypoints.p]

    def leg_points(self, i: int, j: int) -> np.ndarray:
        """Corner points (k, 2) flown between nodes ``i`` and ``j`` (ends excluded)."""
        if self._via_launch is not None and self._via_launch[i, j]:
            return np.vstack([self.leg_points(i, 0), self.nodes_xy[:1], self.leg_points(0, j)])
        return self.graph.leg_corners(i, j, self.nodes_xy, self._last, self._first)

    def leg_time(self, i: int, j: int) -> float:
        """Time of the leg between nodes ``i`` and ``j``."""
        return float(self.time_s[i, j])


def build_problem(
    waypoints: Waypoints,
    area: SearchArea,
    params: PlannerParams,
    *,
    speed_m_s: float,
    line_spacing_m: float,
    footprint_m: tuple[float, float],
    graph: TravelGraph | None = None,
) -> PlanningProblem:
    """Compute the travel model for ``waypoints`` in ``area``.

    ``graph`` is the area's :class:`TravelGraph` at ``params.safety_margin_m`` when already built.

    Raises
    ------
    ConfigError
        A non-positive speed, line spacing or footprint.
    PlanningError
        No waypoint can be reached on a clear path from the launch point. Waypoints that cannot
        are left out (``dropped``), their probability spread over the others by normalisation.
    """
    if not speed_m_s > 0:
        raise ConfigError(f"speed_m_s must be positive, got {speed_m_s}")
    if not line_spacing_m > 0:
        raise ConfigError(f"line_spacing_m must be positive, got {line_spacing_m}")
    if len(footprint_m) != 2 or not min(footprint_m) > 0:
        raise ConfigError(f"footprint_m must be two positive sizes, got {footprint_m}")
    if graph is None or graph.margin != params.safety_margin_m:
        graph = TravelGraph(area, params.safety_margin_m)
    nodes = (
        np.vstack([area.launch_xy.reshape(1, 2), waypoints.xy])
        if len(waypoints)
        else (area.launch_xy.reshape(1, 2))
    )
    dist, last, first, ncorn = graph.node_distances(nodes)
    bad = np.flatnonzero(~np.isfinite(dist[0]))
    dropped = bad - 1
    if len(bad):
        if len(bad) == len(waypoints):
            x, y = nodes[int(bad[0])]
            raise PlanningError(
                f"none of the {len(bad)} waypoint(s) can be reached from the launch point without "
                f"entering a no-fly zone or leaving the fence (safety margin "
                f"{params.safety_margin_m} m), first: waypoint 0 at local ({x:.1f}, {y:.1f})"
            )
        keep = np.setdiff1d(np.arange(len(nodes)), bad)
        sub = np.ix_(keep, keep)
        dist, last, first, ncorn = dist[sub], last[sub], first[keep], ncorn[sub]
        nodes = nodes[keep]
        kw = keep[1:] - 1
        p = waypoints.p[kw]
        waypoints = Waypoints(
            xy=waypoints.xy[kw],
            p=p / p.sum() if p.sum() > 0 else np.full(len(kw), 1.0 / len(kw)),
            crs=waypoints.crs,
            cell_area_m2=waypoints.cell_area_m2[kw]
            if len(waypoints.cell_area_m2) == len(waypoints)
            else waypoints.cell_area_m2,
        )
    # A launch inside the margin may join free regions that no corner path joins: legs between
    # them fly back over the launch point.
    via = _via_launch(dist, ncorn)
    leave = np.full(len(nodes), params.dwell_s + params.turn_penalty_s)
    leave[0] = 0.0
    time = dist / speed_m_s + leave[:, None] + params.turn_penalty_s * ncorn
    np.fill_diagonal(time, 0.0)
    for a in (dist, time):
        a.setflags(write=False)
    return PlanningProblem(
        area=area,
        waypoints=waypoints,
        nodes_xy=nodes,
        dist_m=dist,
        time_s=time,
        speed_m_s=float(speed_m_s),
        dwell_s=params.dwell_s,
        turn_penalty_s=params.turn_penalty_s,
        safety_margin_m=params.safety_margin_m,
        line_spacing_m=float(line_spacing_m),
        footprint_m=(float(footprint_m[0]), float(footprint_m[1])),
        graph=graph,
        _last=last,
        _first=first,
        dropped=dropped,
        _via_launch=via,
    )


def _via_launch(dist: np.ndarray, ncorn: np.ndarray) -> np.ndarray | None:
    """Route the node pairs no clear path joins over the launch (node 0), in place; the mask of
    those pairs, or None when every pair has a path of its own."""
    blocked = ~np.isfinite(dist)
    if not blocked.any():
        return None
    via = dist[:, :1] + dist[:1, :]
    dist[blocked] = via[blocked]
    ncorn[blocked] = (ncorn[:, :1] + ncorn[:1, :] + 1)[blocked]
    return blocked
