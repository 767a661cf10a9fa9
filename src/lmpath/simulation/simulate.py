"""Fly a route over targets and record when each is found: pure and vectorised.

Camera model
------------
The camera looks straight down (gimbal nadir) and keeps its yaw along the survey lines, whose
direction is ``line_angle_rad`` (radians counter-clockwise from the local x/east axis; 0 by
default, i.e. lines running east). Its ground footprint is the rectangle ``footprint_m = (across,
along)`` centred below the drone: ``along`` metres along the lines, ``across`` metres across
them. This matches the waypoint lattice (cells of the trigger distance along the lines by the
line spacing across), so pass the lattice's angle (``lmpath.waypoints.lattice.lattice_angle``) for
an area that is not aligned with the axes. This is ``yaw="fixed"``, the default.

``yaw="heading"`` models a vehicle that turns to face where it flies (PX4's and ArduPilot's default
when a mission item leaves the yaw unset): each photo's footprint is aligned with the leg that
arrived at it, and each leg sweeps a footprint aligned with itself. On a lattice flown diagonally
the rotated photos leave gaps, which is the real cost of not fixing the yaw.

Looks
-----
``waypoint`` mode
    One look (a photo) at each search waypoint (``route.path_is_waypoint``), taken on arrival.
``sweep`` mode
    Those photos, plus one look per leg while flying: a leg sees every target the footprint sweeps
    over, at the moment the footprint first reaches it. A target in view on a leg and again at the
    photo at the leg's end thus gets two looks (the video look and the photo).

Each look detects a target in view with probability ``p_detect``, independently. Instead of one
draw per (target, look) the simulator draws, per target, the number of looks it takes to detect
it (a geometric variable), so results do not depend on how the work is chunked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from lmpath.errors import SimulationError
from lmpath.types import Route

MODES = ("waypoint", "sweep")
YAWS = ("fixed", "heading")

#: Targets per chunk (bounds the memory of the candidate pairs).
_CHUNK_TARGETS = 4096


@dataclass(frozen=True, eq=False)
class SimResult:
    """When (and after how much flying) each target was found.

    Attributes
    ----------
    planner
        Name of the planner whose route was flown.
    times_s
        (n,) time from take-off to detection, ``inf`` for targets never found.
    distance_m
        (n,) distance flown at detection, ``inf`` for targets never found.
    mission_s
        Duration of the whole flight, return to launch included.
    mode, p_detect
        The look model used.
    """

    planner: str
    times_s: np.ndarray
    distance_m: np.ndarray
    mission_s: float
    mode: str = "waypoint"
    p_detect: float = 1.0

    def __post_init__(self) -> None:
        for arr in (self.times_s, self.distance_m):
            arr.setflags(write=False)

    @property
    def found(self) -> np.ndarray:
        """(n,) bool, True for targets that were found."""
        return np.isfinite(self.times_s)

    @property
    def n_targets(self) -> int:
        """Number of targets simulated."""
        return int(self.times_s.shape[0])


@dataclass(frozen=True)
class _Timeline:
    """Arrival/departure times and distances along a route's path vertices."""

    arrive_s: np.ndarray  # (k,)
    depart_s: np.ndarray  # (k,)
    dist_m: np.ndarray  # (k,) cumulative distance at each vertex
    leg_len_m: np.ndarray  # (k-1,)


def _timeline(route: Route, speed_m_s: float, dwell_s: float) -> _Timeline:
    path = route.path_xy
    leg = np.hypot(*np.diff(path, axis=0).T) if len(path) > 1 else np.zeros(0)
    dist = np.concatenate([[0.0], np.cumsum(leg)])
    dwell = np.where(route.path_is_waypoint, dwell_s, 0.0)
    # Arrival at vertex j: flying time so far plus the dwell at every earlier waypoint.
    arrive = dist / speed_m_s + np.concatenate([[0.0], np.cumsum(dwell)[:-1]])
    return _Timeline(arrive, arrive + dwell, dist, leg)


def _check_inputs(
    route: Route,
    targets: np.ndarray,
    speed_m_s: float,
    footprint_m: tuple[float, float],
    dwell_s: float,
    mode: str,
    p_detect: float,
) -> None:
    if mode not in MODES:
        raise SimulationError(
            f"unknown simulation mode {mode!r}; choose one of: {', '.join(MODES)}"
        )
    if not (np.isfinite(speed_m_s) and speed_m_s > 0):
        raise SimulationError(f"speed must be positive, got {speed_m_s} m/s")
    if len(footprint_m) != 2 or not all(np.isfinite(f) and f > 0 for f in footprint_m):
        raise SimulationError(f"footprint must be two positive sizes in metres, got {footprint_m}")
    if not (np.isfinite(dwell_s) and dwell_s >= 0):
        raise SimulationError(f"dwell must be >= 0 s, got {dwell_s}")
    if not 0.0 < p_detect <= 1.0:
        raise SimulationError(f"p_detect must be in (0, 1], got {p_detect}")
    if targets.ndim != 2 or targets.shape[1] != 2:
        raise SimulationError(f"targets must have shape (n, 2), got {targets.shape}")
    if not np.isfinite(targets).all():
        raise SimulationError("targets hold NaN or infinite coordinates")
    if len(route.path_xy) == 0:
        raise SimulationError(f"route of planner {route.planner!r} has an empty path")


def simulate(
    route: Route,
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
) -> SimResult:
    """Fly ``route`` at ``speed_m_s`` and record when each target first gets detected.

    Parameters
    ----------
    route
        The route; its ``path_xy`` is flown in order, dwelling ``dwell_s`` at each search waypoint.
    targets_xy
        (n, 2) target positions in the route's frame.
    speed_m_s, dwell_s
        Cruise speed and the hold at each photo point (the photo is taken on arrival).
    footprint_m
        (across, along): the footprint's size across and along the survey lines (module notes).
    mode
        ``"waypoint"``: look only at photo points; ``"sweep"``: also along the legs.
    p_detect
        Probability that one look at a target in view detects it, in (0, 1].
    rng
        Seed or generator for the detection draws (unused when ``p_detect`` is 1).
    line_angle_rad
        Direction of the survey lines (the camera's fixed yaw), from the x axis.
    yaw
        ``"fixed"`` (along ``line_angle_rad``) or ``"heading"`` (along each leg flown).

    Returns
    -------
    SimResult
        Times and distances at detection; ``inf`` for targets never found (they are kept).

    Examples
    --------
    >>> from lmpath.types import Route
    >>> r = Route("hand", np.array([0]), np.array([[0.0, 0], [10, 0], [0, 0]]),
    ...           np.array([False, True, False]), np.array([1.0]), 1.0, 20.0)
    >>> res = simulate(r, np.array([[10.0, 1.0], [50.0, 0.0]]), speed_m_s=10, footprint_m=(4, 4))
    >>> res.times_s.tolist()
    [1.0, inf]
    >>> simulate(r, np.array([[5.0, 0.0]]), speed_m_s=10, footprint_m=(4, 4), mode="sweep").times_s
    array([0.3])
    """
    targets = np.asarray(targets_xy, dtype=np.float64)
    _check_inputs(route, targets, speed_m_s, footprint_m, dwell_s, mode, p_detect)
    if yaw not in YAWS:
        raise SimulationError(f"unknown yaw model {yaw!r}; choose one of: {', '.join(YAWS)}")
    gen = np.random.default_rng(rng)
    n = len(targets)
    # Looks needed before detection: 1 when p_detect is 1, else geometric.
    need = np.ones(n, np.int64) if p_detect >= 1.0 else gen.geometric(p_detect, size=n)
    tl = _timeline(route, speed_m_s, dwell_s)
    # Fixed yaw: in the frame of the lines (u along, v across) the footprint is axis-aligned.
    angle0 = line_angle_rad if yaw == "fixed" else 0.0
    path, targets = _to_line_frame(route.path_xy, angle0), _to_line_frame(targets, angle0)
    half = (footprint_m[1] / 2.0, footprint_m[0] / 2.0)
    heading = _headings(path) if yaw == "heading" else np.zeros(len(path))
    times = np.full(n, np.inf)
    dists = np.full(n, np.inf)
    look_id, boxes = _look_boxes(path, route.path_is_waypoint, half, mode, heading)
    looks = _Looks(look_id, shapely.STRtree(boxes), heading)
    for lo in range(0, n, _CHUNK_TARGETS):
        sl = slice(lo, min(lo + _CHUNK_TARGETS, n))
        t, d = _first_detection(path, tl, looks, targets[sl], need[sl], half, speed_m_s)
        times[sl], dists[sl] = t, d
    return SimResult(route.planner, times, dists, float(tl.depart_s[-1]), mode, p_detect)


def _to_line_frame(xy: np.ndarray, angle: float) -> np.ndarray:
    """Coordinates in the frame whose first axis runs along the survey lines."""
    if angle == 0.0:
        return xy
    c, s = np.cos(angle), np.sin(angle)
    return xy @ np.array([[c, -s], [s, c]])


def _headings(path: np.ndarray) -> np.ndarray:
    """(k,) direction of the leg arriving at each vertex (then leg j flies heading[j + 1]).

    A zero-length leg keeps the previous heading; the launch takes the first leg's.
    """
    d = np.diff(path, axis=0)
    ang = np.arctan2(d[:, 1], d[:, 0]) if len(d) else np.zeros(0)
    moving = np.hypot(d[:, 0], d[:, 1]) > 0 if len(d) else np.zeros(0, bool)
    if not moving.any():
        return np.zeros(len(path))
    idx = np.maximum.accumulate(np.where(moving, np.arange(len(d)), -1))
    idx[idx < 0] = int(np.flatnonzero(moving)[0])
    return np.r_[ang[idx[0]], ang[idx]]


def _half_box(half: tuple[float, float], angle: np.ndarray) -> np.ndarray:
    """(n, 2) half-extents along x and y of the footprint turned by ``angle``."""
    c, s = np.abs(np.cos(angle)), np.abs(np.sin(angle))
    return np.column_stack([c * half[0] + s * half[1], s * half[0] + c * half[1]])


def _look_boxes(
    path: np.ndarray,
    photo: np.ndarray,
    half: tuple[float, float],
    mode: str,
    heading: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Look ids (2j: photo at vertex j, 2j+1: leg j) and the boxes within which each can see."""
    vid = np.flatnonzero(photo)
    hv = _half_box(half, heading[vid])
    boxes = [np.column_stack([path[vid] - hv, path[vid] + hv])]
    ids = [2 * vid]
    if mode == "sweep" and len(path) > 1:
        hl = _half_box(half, heading[1:])
        lo = np.minimum(path[:-1], path[1:]) - hl
        hi = np.maximum(path[:-1], path[1:]) + hl
        boxes.append(np.column_stack([lo, hi]))
        ids.append(2 * np.arange(len(path) - 1) + 1)
    b = np.vstack(boxes)
    return np.concatenate(ids), shapely.box(b[:, 0], b[:, 1], b[:, 2], b[:, 3])


@dataclass(frozen=True)
class _Looks:
    """Every look of a flight: its id (2j: photo at vertex j, 2j+1: leg j) and an R-tree of boxes."""

    ids: np.ndarray
    tree: shapely.STRtree
    heading: np.ndarray  # (k,) footprint angle per vertex (leg j uses heading[j + 1])


def _first_detection(
    path: np.ndarray,
    tl: _Timeline,
    looks: _Looks,
    q: np.ndarray,
    need: np.ndarray,
    half: tuple[float, float],
    speed: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Time and distance of the ``need``-th look that sees each target."""
    ti, t, d = seen_looks(path, tl, looks, q, half, speed)
    return nth_look(ti, t, d, need)


def nth_look(
    ti: np.ndarray, t: np.ndarray, d: np.ndarray, need: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Time and distance of target i's ``need[i]``-th look, given looks sorted by (target, time)."""
    n = len(need)
    first = np.searchsorted(ti, np.arange(n))
    n_seen = np.bincount(ti, minlength=n)
    found = n_seen >= need
    pick = first[found] + need[found] - 1
    times = np.full(n, np.inf)
    dists = np.full(n, np.inf)
    times[found], dists[found] = t[pick], d[pick]
    return times, dists


def seen_looks(
    path: np.ndarray,
    tl: _Timeline,
    looks: _Looks,
    q: np.ndarray,
    half: tuple[float, float],
    speed: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(target, time, distance) of every look that sees a target, sorted by target then time.

    Candidate (target, look) pairs come from an R-tree over the looks' boxes, so the work grows
    with the pairs that can see each other, not with targets x looks.
    """
    ti, bi = looks.tree.query(shapely.points(q), predicate="intersects")
    look = looks.ids[bi]
    vert = look // 2
    is_leg = (look % 2) == 1
    t = tl.arrive_s[vert].copy()
    d = tl.dist_m[vert].copy()
    # Exact test in each look's footprint frame (the R-tree boxes only bound it).
    ang = looks.heading[vert + is_leg]
    c, s = np.cos(ang), np.sin(ang)
    rel = q[ti] - path[vert]
    u, v = c * rel[:, 0] + s * rel[:, 1], c * rel[:, 1] - s * rel[:, 0]
    seen = (np.abs(u) <= half[0]) & (np.abs(v) <= half[1])
    if is_leg.any():
        li, lj = ti[is_leg], vert[is_leg]
        rot = np.stack([np.column_stack([c, -s]), np.column_stack([s, c])], axis=1)[is_leg]
        a, b, qq = (np.einsum("ni,nij->nj", x, rot) for x in (path[lj], path[lj + 1], q[li]))
        s_in = _leg_entry(a, b, qq, half)
        seen[is_leg] = np.isfinite(s_in)
        s0 = np.where(np.isfinite(s_in), s_in, 0.0)
        t[is_leg] = tl.depart_s[lj] + s0 * tl.leg_len_m[lj] / speed
        d[is_leg] = tl.dist_m[lj] + s0 * tl.leg_len_m[lj]
    ti, look, t, d = ti[seen], look[seen], t[seen], d[seen]
    # Looks in path order (vertex j, leg j, vertex j+1, ...) are chronological for every target.
    order = np.lexsort((look, ti))
    return ti[order], t[order], d[order]


def _leg_entry(
    a: np.ndarray, b: np.ndarray, q: np.ndarray, half: tuple[float, float]
) -> np.ndarray:
    """Fraction s in [0, 1] along legs a -> b where the footprint first covers q, else nan (all (p, 2)).

    The footprint centre moves as ``a + s (b - a)``; per axis the covering ``s`` form an interval
    (slab test), and the target is seen where both intervals overlap within [0, 1].
    """
    dvec = b - a
    lo = np.zeros(len(q))
    hi = np.ones(len(q))
    for ax in (0, 1):
        rel = q[:, ax] - a[:, ax]
        dax = dvec[:, ax]
        moving = dax != 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            s1 = (rel - half[ax]) / dax
            s2 = (rel + half[ax]) / dax
        still_ok = np.abs(rel) <= half[ax]
        lo = np.maximum(lo, np.where(moving, np.minimum(s1, s2), np.where(still_ok, 0.0, np.inf)))
        hi = np.minimum(hi, np.where(moving, np.maximum(s1, s2), np.where(still_ok, 1.0, -np.inf)))
    return np.where(lo <= hi, lo, np.nan)
