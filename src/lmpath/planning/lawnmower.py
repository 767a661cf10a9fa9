"""The QGC-Survey-style baseline: boustrophedon lines over the area, routed round the no-fly zones.

The camera keeps its yaw along the lattice lines (``lattice_angle`` of the area, as the simulator
and the photo points assume), so the lines run along that direction (``line_spacing_m`` apart,
photos at most one along-track footprint apart) or across it (one along-track footprint apart,
photos at most one across-track footprint apart), whichever gives the fewer line pieces, i.e.
the fewer turns. Lines are clipped to the region the travel graph can reach (the fence shrunk by
the safety margin minus the buffered no-fly zones, the parts connected to the launch), so a line
cut by a no-fly zone resumes on its far side after a clear transit. Pieces are flown nearest end
first, alternating direction as a lawnmower does, with transits through the visibility graph.

A waypoint counts as searched when the photos taken so far cover its *ground* (the part of its
cell its probability is the mass of, ``Waypoints.ground``) by area; waypoints without ground
count when their photo point falls in a photo. The waypoints the line photos do not cover are
flown to afterwards, so every waypoint's ground is photographed.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import LineString

from lmpath.errors import PlanningError
from lmpath.planning.check import path_times
from lmpath.planning.problem import PlanningProblem
from lmpath.types import Route
from lmpath.waypoints.cover import cover_times
from lmpath.waypoints.lattice import lattice_angle

log = logging.getLogger("lmpath")


def _flyable(problem: PlanningProblem) -> shapely.Geometry:
    """Where survey lines may run: the graph's reachable region, a little inside it, so every
    leg along a line is clear and every line can be reached from the launch."""
    region = problem.graph.reachable_region()
    inner = region.buffer(-0.1)
    return inner if not inner.is_empty else region


def _pieces(region: shapely.Geometry, angle: float, spacing: float) -> list[np.ndarray]:
    """Line pieces (2, 2) at ``angle`` degrees, in sweep order, in the local frame."""
    rot = affinity.rotate(region, -angle, origin=(0, 0))
    x0, y0, x1, y1 = rot.bounds
    out = []
    n_lines = max(1, int(np.ceil((y1 - y0) / spacing)))
    first = y0 + ((y1 - y0) - (n_lines - 1) * spacing) / 2
    for k in range(n_lines):
        y = first + k * spacing
        cut = rot.intersection(LineString([(x0 - 1, y), (x1 + 1, y)]))
        for g in shapely.get_parts(cut):
            if isinstance(g, LineString) and g.length > 1e-6:
                c = np.asarray(g.coords)[[0, -1]]
                c = c[np.argsort(c[:, 0])]
                back = affinity.rotate(LineString(c), angle, origin=(0, 0))
                out.append(np.asarray(back.coords))
    return out


def _photos(seg: np.ndarray, front: float) -> np.ndarray:
    """Photo points from end to end of a line, at most ``front`` apart.

    A photo at each end reaches half a footprint beyond the line's ends, where a slanted fence
    edge leaves ground that photos centred inside the line would miss.
    """
    length = float(np.hypot(*(seg[1] - seg[0])))
    k = int(np.ceil(length / front - 1e-9))
    if k == 0:
        return (seg[0] + seg[1])[None] / 2
    f = np.arange(k + 1) / k
    return seg[0] + f[:, None] * (seg[1] - seg[0])


def lawnmower_route(problem: PlanningProblem, *, name: str = "lawnmower") -> Route:
    """The boustrophedon coverage route of ``problem`` (see the module docstring)."""
    t0 = time.perf_counter()
    region = _flyable(problem)
    if region.is_empty:
        raise PlanningError("the safety margin leaves no flyable area for survey lines")
    (across, along) = problem.footprint_m
    yaw = lattice_angle(problem.area.area)  # the camera's: footprints along the lattice lines
    best: tuple[int, float, list[np.ndarray], float] | None = None
    # (line direction, spacing between lines, photo step along a line)
    for ang, spacing, step in (
        (yaw, problem.line_spacing_m, along),
        (yaw + np.pi / 2, along * problem.line_spacing_m / across, across),
    ):
        pcs = _pieces(region, float(np.degrees(ang)), spacing)
        if pcs and (best is None or len(pcs) < best[0]):
            best = (len(pcs), float(ang), pcs, step)
    if best is None:
        raise PlanningError("no survey line fits inside the flyable area")
    _, _, pieces, step = best
    pts, flags = _fly(problem, pieces, step)
    # Ground the lines do not cover (corners by slanted fence edges, rings round no-fly zones,
    # the extra photo points of cells) is photographed afterwards, at the waypoints there,
    # nearest first, as a pilot would.
    order0 = np.arange(int(flags.sum()), dtype=float)  # any increasing stamps will do
    missed = np.flatnonzero(~np.isfinite(_coverage_times(problem, pts[flags], order0, yaw)))
    if len(missed):
        pts, flags = _visit_missed(problem, pts, flags, missed)
    route = Route(
        planner=name,
        order=np.empty(0, np.int64),
        path_xy=pts,
        path_is_waypoint=flags,
        visit_times_s=np.full(problem.m, np.inf),
        expected_time_s=0.0,
        path_length_m=float(np.sum(np.hypot(*np.diff(pts, axis=0).T))),
    )
    times = path_times(route, problem)
    visit = _coverage_times(problem, pts[flags], times[flags], yaw)
    seen = np.flatnonzero(np.isfinite(visit))
    order = seen[np.argsort(visit[seen], kind="stable")]
    expected = float(np.dot(problem.waypoints.p[seen], visit[seen]))
    return Route(
        planner=name,
        order=order,
        path_xy=pts,
        path_is_waypoint=flags,
        visit_times_s=visit,
        expected_time_s=expected,
        path_length_m=route.path_length_m,
        objective=expected,
        solver_seconds=time.perf_counter() - t0,
    )


def _fly(
    problem: PlanningProblem, pieces: list[np.ndarray], along: float
) -> tuple[np.ndarray, np.ndarray]:
    """Path and photo flags: pieces nearest end first, transits through the visibility graph."""
    launch = problem.area.launch_xy
    left = list(range(len(pieces)))
    ends = np.array([[p[0], p[1]] for p in pieces])  # (k, 2 ends, 2)
    cur = launch
    pts: list[np.ndarray] = [launch[None]]
    flags: list[bool] = [False]
    while left:
        e = ends[left]
        d = np.hypot(*(e - cur).transpose(2, 0, 1))
        k, side = np.unravel_index(int(np.argmin(d)), d.shape)
        seg = pieces[left.pop(int(k))]
        seg = seg if side == 0 else seg[::-1]
        photos = _photos(seg, along)
        length, corners = problem.graph.path(cur, photos[0])
        if not np.isfinite(length):
            log.warning("survey line at %s cannot be reached on a clear path; skipped", photos[0])
            continue
        pts += [corners, photos]
        flags += [False] * len(corners) + [True] * len(photos)
        cur = photos[-1]
    _, corners = problem.graph.path(cur, launch)
    pts += [corners, launch[None]]
    flags += [False] * len(corners) + [False]
    return np.vstack(pts), np.array(flags)


def _coverage_times(
    problem: PlanningProblem, photos: np.ndarray, times: np.ndarray, yaw: float
) -> np.ndarray:
    """First time each waypoint counts as searched (module docstring), ``inf`` if never."""
    wp = problem.waypoints
    if len(wp.ground) == len(wp):
        return cover_times(wp.ground, photos, times, yaw, problem.footprint_m)
    across, along = problem.footprint_m
    u = np.array([np.cos(yaw), np.sin(yaw)])  # along track
    v = np.array([-u[1], u[0]])
    visit = np.full(len(wp), np.inf)
    step = max(1, 2_000_000 // max(len(photos), 1))
    for s in range(0, len(wp), step):
        rel = wp.xy[s : s + step, None, :] - photos[None, :, :]
        inside = (np.abs(rel @ u) <= along / 2 + 1e-9) & (np.abs(rel @ v) <= across / 2 + 1e-9)
        t = np.where(inside, times[None, :], np.inf)
        visit[s : s + step] = t.min(axis=1)
    return visit


def _visit_missed(
    problem: PlanningProblem, pts: np.ndarray, flags: np.ndarray, missed: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Insert photos at the ``missed`` waypoints before the return leg, nearest neighbour first."""
    last = int(np.flatnonzero(flags)[-1]) if flags.any() else 0
    cur = pts[last]
    head_pts, head_flags = [pts[: last + 1]], [flags[: last + 1]]
    wp = problem.waypoints.xy
    left = list(missed)
    prev: int | None = None  # node index (waypoint + 1) of the previous clean-up photo
    while left:
        if prev is None:
            d = np.hypot(*(wp[left] - cur).T)
            k = int(np.argmin(d))
            length, corners = problem.graph.path(cur, wp[left[k]])
        else:
            k = int(np.argmin(problem.dist_m[prev, np.asarray(left) + 1]))
            length, corners = (
                float(problem.dist_m[prev, left[k] + 1]),
                problem.leg_points(prev, left[k] + 1),
            )
        i = left.pop(k)
        if not np.isfinite(length):
            log.warning("waypoint %d cannot be reached on a clear path; left unseen", i)
            continue
        head_pts += [corners, wp[i][None]]
        head_flags += [np.zeros(len(corners), bool), np.ones(1, bool)]
        prev, cur = i + 1, wp[i]
    home = problem.leg_points(prev, 0) if prev is not None else problem.graph.path(cur, pts[-1])[1]
    head_pts += [home, pts[-1][None]]
    head_flags += [np.zeros(len(home), bool), np.zeros(1, bool)]
    return np.vstack(head_pts), np.concatenate(head_flags)
