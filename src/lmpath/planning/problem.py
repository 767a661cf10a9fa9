"""The travel model every planner shares: a distance and a time matrix over launch + waypoints.

Node 0 is the launch point, node ``i + 1`` is waypoint ``i``; a fleet with several launch points
(:func:`lmpath.planning.fleet_launch.with_launches`) has its further launches after the waypoints,
nodes ``m + 1 .. m + n_launches - 1``, with weight 0 and no dwell. The time of the leg i -> j is

    T[i, j] = d[i, j] / v + (dwell_s + turn_penalty_s) * [i is a waypoint] + turn_penalty_s * corners(i, j)

so the dwell (the photo) and the turn at a waypoint are paid when leaving it, and a waypoint's
visit time is its arrival time. The turn penalty is charged at every interior vertex of the flown
path (a stop-and-turn multirotor model). Distances are shortest clear paths of
:class:`~lmpath.planning.visibility.TravelGraph`: inside the fence, outside every no-fly zone,
keeping ``safety_margin_m`` from both except near an end point that itself lies inside the margin.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from lmpath.errors import ConfigError, PlanningError
from lmpath.params import PlannerParams
from lmpath.planning.estimate import FLOAT32_ABOVE, LAZY_ABOVE, check_memory, every_pair_tested
from lmpath.planning.legs import LegTimes
from lmpath.planning.visibility import BlockedLegs, TravelGraph
from lmpath.types import SearchArea, Waypoints

_ROWS = 256  # matrix rows computed at once


@dataclass(frozen=True, eq=False)
class PlanningProblem:
    """Launch, waypoints and the shared travel model of one mission.

    The dense matrices are built on first use, in row blocks, from the node coordinates and the
    few legs that are not straight (:class:`~lmpath.planning.visibility.BlockedLegs`): a planner
    that only needs leg times never holds the distance matrix, and vice versa.

    Attributes
    ----------
    area
        The search area the distances were computed in.
    waypoints
        The search waypoints (``m`` of them) and their probabilities.
    nodes_xy
        (m + 1, 2): launch first, then the waypoints.
    speed_m_s, dwell_s, turn_penalty_s, safety_margin_m
        The travel model.
    line_spacing_m, footprint_m
        Camera geometry for the coverage baselines: spacing of survey lines and the (across-track,
        along-track) size of one photo on the ground.
    graph
        The visibility graph, for routing points that are not nodes (lawnmower lines).
    blocked
        The legs that go round the corners.
    dropped
        Indices (into the waypoints given to :func:`build_problem`) of those no clear path
        reaches from the launch point; they are not in ``waypoints``.
    n_launches
        Launch nodes: node 0, then the last ``n_launches - 1`` nodes (after the waypoints).
    """

    area: SearchArea
    waypoints: Waypoints
    nodes_xy: np.ndarray
    speed_m_s: float
    dwell_s: float
    turn_penalty_s: float
    safety_margin_m: float
    line_spacing_m: float
    footprint_m: tuple[float, float]
    graph: TravelGraph
    blocked: BlockedLegs
    dropped: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    _via_launch: np.ndarray | None = None  # (len(blocked.i),) legs flown over the launch
    n_launches: int = 1

    @property
    def m(self) -> int:
        """Number of waypoints."""
        return len(self.waypoints)

    @property
    def dtype(self) -> type:
        """float32 above :data:`FLOAT32_ABOVE` waypoints, else float64."""
        return np.float32 if self.m > FLOAT32_ABOVE else np.float64

    @property
    def lazy(self) -> bool:
        """True above :data:`LAZY_ABOVE` waypoints: min-time searches :meth:`leg_model`, no matrix."""
        return self.m > LAZY_ABOVE

    @cached_property
    def leg_model(self) -> LegTimes:
        """The time matrix's entries on demand, with the solvers' end node (O(m) memory)."""
        return LegTimes(self)

    @property
    def weights(self) -> np.ndarray:
        """(m + n_launches,) node weights for the matrix solvers: 0 for a launch, else p."""
        return np.r_[0.0, self.waypoints.p, np.zeros(self.n_launches - 1)]

    @property
    def launch_nodes(self) -> np.ndarray:
        """The launch node indices: 0, then ``m + 1 .. m + n_launches - 1``."""
        return np.r_[0, np.arange(self.m + 1, self.m + self.n_launches)].astype(np.int64)

    @cached_property
    def dist_m(self) -> np.ndarray:
        """(m + 1, m + 1) shortest clear path lengths (index 0 = launch), read-only."""
        return self._matrix(time=False)

    @cached_property
    def time_s(self) -> np.ndarray:
        """(m + 1, m + 1) leg times (index 0 = launch), read-only."""
        return self._matrix(time=True)

    def _leave(self, i: np.ndarray) -> np.ndarray:
        launch = (i == 0) | (i > self.m)  # no photo at a launch node
        return np.where(launch, 0.0, self.dwell_s + self.turn_penalty_s)

    def _matrix(self, *, time: bool) -> np.ndarray:
        xy, n = self.nodes_xy, len(self.nodes_xy)
        # the time matrix sits in a buffer one larger whose last row and column are zero: the
        # solvers' zero-time end node (latency.extend) then needs no copy of it
        buf: np.ndarray = np.zeros((n + 1, n + 1) if time else (n, n), dtype=self.dtype)
        out: np.ndarray = buf[:n, :n]
        leave = self._leave(np.arange(n))
        for s in range(0, n, _ROWS):
            rows = slice(s, min(s + _ROWS, n))
            d = _straight(xy[rows, None, :], xy[None, :, :], self.dtype)
            if time:
                d /= self.speed_m_s
                d += leave[rows, None]
            out[rows] = d
        b = self.blocked
        if time:
            tp = self.turn_penalty_s
            fwd = b.length / self.speed_m_s + leave[b.i] + tp * b.n_ij
            rev = b.length / self.speed_m_s + leave[b.j] + tp * b.n_ji
        else:
            fwd = rev = b.length
        out[b.i, b.j] = fwd
        out[b.j, b.i] = rev
        np.fill_diagonal(out, 0.0)
        out.setflags(write=False)
        buf.setflags(write=False)
        return out

    def leg_lengths(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """Lengths of the legs i[k] -> j[k] without building the matrix (float64)."""
        i, j = np.asarray(i, dtype=np.int64), np.asarray(j, dtype=np.int64)
        if "dist_m" in self.__dict__:
            return np.asarray(self.dist_m[i, j], dtype=np.float64)
        xy = self.nodes_xy
        out = _straight(xy[i], xy[j], self.dtype).astype(np.float64)
        idx, hit, _ = self.blocked.find(i, j)
        out[hit] = self.blocked.length[idx[hit]].astype(self.dtype)
        out[i == j] = 0.0
        return out

    def leg_times(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """Times of the legs i[k] -> j[k] (float64 values of the matrix entries).

        From the matrix when it is built, else computed (:attr:`leg_model`, the same values).
        """
        i, j = np.asarray(i, dtype=np.int64), np.asarray(j, dtype=np.int64)
        if "time_s" in self.__dict__ or not self.lazy:
            return np.asarray(self.time_s[i, j], dtype=np.float64)
        return np.asarray(self.leg_model[i, j], dtype=np.float64)

    def leg_points(self, i: int, j: int) -> np.ndarray:
        """Corner points (k, 2) flown between nodes ``i`` and ``j`` (ends excluded)."""
        idx, hit, rev = self.blocked.find(np.array([i]), np.array([j]))
        if not hit[0]:
            return np.empty((0, 2))
        if self._via_launch is not None and self._via_launch[idx[0]]:
            return np.vstack([self.leg_points(i, 0), self.nodes_xy[:1], self.leg_points(0, j)])
        b = self.blocked
        c = int(b.back[idx[0]] if rev[0] else b.last[idx[0]])
        if c < 0:
            return np.empty((0, 2))
        g = self.graph
        return g.corners_xy[g.corner_path(int(b.first[i, c]), c)]

    def leg_time(self, i: int, j: int) -> float:
        """Time of the leg between nodes ``i`` and ``j``."""
        return float(self.leg_times(np.array([i]), np.array([j]))[0])


def _straight(a: np.ndarray, b: np.ndarray, dtype: type) -> np.ndarray:
    """Euclidean lengths a -> b (broadcast), computed in ``dtype`` (the matrices' type)."""
    dx = (a[..., 0] - b[..., 0]).astype(dtype)
    dy = (a[..., 1] - b[..., 1]).astype(dtype)
    out: np.ndarray = np.hypot(dx, dy)
    return out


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
    ResourceLimitError
        The matrices the planner needs would not fit the memory limit (see
        :mod:`lmpath.planning.estimate`).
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
    check_memory(len(waypoints), params, every_pair=every_pair_tested(area))
    if graph is None or graph.margin != params.safety_margin_m:
        graph = TravelGraph(area, params.safety_margin_m)
    nodes = (
        np.vstack([area.launch_xy.reshape(1, 2), waypoints.xy])
        if len(waypoints)
        else (area.launch_xy.reshape(1, 2))
    )
    blocked = graph.blocked_legs(nodes)
    bad = blocked.j[(blocked.i == 0) & ~np.isfinite(blocked.length)]
    dropped = np.sort(bad).astype(np.int64) - 1
    if len(bad):
        if len(bad) == len(waypoints):
            i = int(bad[0])
            lon, lat = area.frame.to_wgs84(nodes[i : i + 1])[0]
            raise PlanningError(
                f"none of the {len(bad)} waypoint(s) can be reached from the launch point without "
                f"entering a no-fly zone or leaving the fence (safety margin "
                f"{params.safety_margin_m} m), first: waypoint {i - 1} at lat {lat:.7f}, "
                f"lon {lon:.7f}"
            )
        kw = np.setdiff1d(np.arange(len(waypoints)), dropped)
        p = waypoints.p[kw]
        waypoints = Waypoints(
            xy=waypoints.xy[kw],
            p=p / p.sum() if p.sum() > 0 else np.full(len(kw), 1.0 / len(kw)),
            crs=waypoints.crs,
            cell_area_m2=waypoints.cell_area_m2[kw]
            if len(waypoints.cell_area_m2) == len(nodes) - 1
            else waypoints.cell_area_m2,
            ground=waypoints.ground[kw]
            if len(waypoints.ground) == len(nodes) - 1
            else waypoints.ground,
        )
        nodes = np.vstack([nodes[:1], waypoints.xy])
        blocked = graph.blocked_legs(nodes)
    via = _via_launch(blocked, nodes)
    return PlanningProblem(
        area=area,
        waypoints=waypoints,
        nodes_xy=nodes,
        speed_m_s=float(speed_m_s),
        dwell_s=params.dwell_s,
        turn_penalty_s=params.turn_penalty_s,
        safety_margin_m=params.safety_margin_m,
        line_spacing_m=float(line_spacing_m),
        footprint_m=(float(footprint_m[0]), float(footprint_m[1])),
        graph=graph,
        blocked=blocked,
        dropped=dropped,
        _via_launch=via,
    )


def _via_launch(b: BlockedLegs, nodes: np.ndarray) -> np.ndarray | None:
    """Route the legs no clear path joins over the launch (node 0), in place: a launch inside
    the margin can join free regions that no corner path joins. The mask of those legs, or None."""
    inf = ~np.isfinite(b.length)
    if not inf.any():
        return None
    ii, jj = b.i[inf].astype(np.int64), b.j[inf].astype(np.int64)

    def to_launch(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        idx, hit, _ = b.find(np.zeros_like(x), x)
        straight = np.hypot(*(nodes[x] - nodes[0]).T)
        length = np.where(hit, b.length[np.maximum(idx, 0)], straight)
        n_out = np.where(hit, b.n_ij[np.maximum(idx, 0)], 0)  # 0 -> x
        n_back = np.where(hit, b.n_ji[np.maximum(idx, 0)], 0)  # x -> 0
        return length, n_out, n_back

    li, out_i, back_i = to_launch(ii)
    lj, out_j, back_j = to_launch(jj)
    b.length[inf] = li + lj
    b.n_ij[inf] = back_i + out_j + 1
    b.n_ji[inf] = back_j + out_i + 1
    return inf
