"""Fly a fleet's missions over targets on one clock: all drones and all sorties together.

Each mission is a :class:`~lmpath.types.Route` flown from its take-off time (wall-clock seconds
from the first take-off), with the camera and look model of :func:`~lmpath.simulation.simulate`.
A target's looks from every mission are merged in time order; with ``p_detect < 1`` it is found at
its ``need``-th look, ``need`` drawn per target exactly as :func:`simulate` draws it (same seed,
same draws), so a fleet and a single route are compared on common random numbers.

``distance_m`` is the distance the detecting sortie had flown at the detection.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely

from lmpath.errors import SimulationError
from lmpath.simulation.simulate import (
    YAWS,
    SimResult,
    _check_inputs,
    _headings,
    _look_boxes,
    _Looks,
    _timeline,
    _to_line_frame,
    nth_look,
    seen_looks,
)
from lmpath.types import Route


def simulate_fleet(
    missions: Sequence[tuple[Route, float]],
    targets_xy: np.ndarray,
    *,
    speed_m_s: float,
    footprint_m: tuple[float, float],
    dwell_s: float = 0.0,
    mode: str = "waypoint",
    p_detect: float = 1.0,
    rng: np.random.Generator | int = 0,
    line_angle_rad: float = 0.0,
    yaw: str = "fixed",
    planner: str = "fleet",
) -> SimResult:
    """When each target is first detected by any of the ``(route, takeoff_s)`` missions.

    Examples
    --------
    >>> r = Route("a", np.array([0]), np.array([[0.0, 0], [10, 0], [0, 0]]),
    ...           np.array([False, True, False]), np.array([1.0]), 1.0, 20.0)
    >>> s = Route("b", np.array([1]), np.array([[0.0, 0], [0, 30], [0, 0]]),
    ...           np.array([False, True, False]), np.array([3.0]), 3.0, 60.0)
    >>> res = simulate_fleet([(r, 0.0), (s, 100.0)], np.array([[10.0, 0], [0, 30]]),
    ...                      speed_m_s=10, footprint_m=(4, 4))
    >>> res.times_s.tolist(), res.mission_s
    ([1.0, 103.0], 106.0)
    """
    if not missions:
        raise SimulationError("no missions to fly")
    targets = np.asarray(targets_xy, dtype=np.float64)
    if yaw not in YAWS:
        raise SimulationError(f"unknown yaw model {yaw!r}; choose one of: {', '.join(YAWS)}")
    gen = np.random.default_rng(rng)
    n = len(targets)
    need = np.ones(n, np.int64) if p_detect >= 1.0 else gen.geometric(p_detect, size=n)
    angle0 = line_angle_rad if yaw == "fixed" else 0.0
    q = _to_line_frame(targets, angle0)
    half = (footprint_m[1] / 2.0, footprint_m[0] / 2.0)
    tis, ts, ds = [], [], []
    end = 0.0
    for route, takeoff in missions:
        _check_inputs(route, targets, speed_m_s, footprint_m, dwell_s, mode, p_detect)
        tl = _timeline(route, speed_m_s, dwell_s)
        path = _to_line_frame(route.path_xy, angle0)
        heading = _headings(path) if yaw == "heading" else np.zeros(len(path))
        look_id, boxes = _look_boxes(path, route.path_is_waypoint, half, mode, heading)
        if len(look_id):
            looks = _Looks(look_id, shapely.STRtree(boxes), heading)
            ti, t, d = seen_looks(path, tl, looks, q, half, speed_m_s)
            tis.append(ti)
            ts.append(t + float(takeoff))
            ds.append(d)
        end = max(end, float(takeoff) + float(tl.depart_s[-1]))
    if tis:
        ti, t, d = np.concatenate(tis), np.concatenate(ts), np.concatenate(ds)
        order = np.lexsort((t, ti))
        times, dists = nth_look(ti[order], t[order], d[order], need)
    else:
        times, dists = np.full(n, np.inf), np.full(n, np.inf)
    return SimResult(planner, times, dists, end, mode, p_detect)
