"""The in-memory mission every exporter reads: a ``.plan``'s items, interpreted once.

:func:`flight_mission` turns the plan (fence, home) and its items into a :class:`FlightMission`:
the waypoints flown in order, which of them are photo points (a ``NAV_WAYPOINT`` followed by
``IMAGE_START_CAPTURE`` as :mod:`lmpath.mission.writer` writes them, or by ``DO_DIGICAM_CONTROL``;
every waypoint while a ``DO_SET_CAM_TRIGG_DIST`` trigger runs), the hold, speed and gimbal pitch. Formats that copy the
items (Mission Planner ``.waypoints``) read :attr:`FlightMission.items`; formats that redraw the
flight (DJI WPML, KML, GeoJSON) read the points and refuse a mission holding a command they
cannot express (:attr:`FlightMission.unsupported`).

:class:`WaypointInfo` carries what a ``.plan`` cannot: the probability ``p`` of each lattice
waypoint and its visit order, for the KML and GeoJSON layers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lmpath.errors import ExportError
from lmpath.mission.commands import MavCmd
from lmpath.mission.items import MissionItem
from lmpath.mission.model import PlanFile, Zone

# MAV_CMD values read here: the writer's (lmpath.mission.commands) and two QGC camera items.
NAV_WAYPOINT = MavCmd.NAV_WAYPOINT
IMAGE_START_CAPTURE = MavCmd.IMAGE_START_CAPTURE
DO_SET_CAM_TRIGG_DIST = MavCmd.DO_SET_CAM_TRIGG_DIST
DO_DIGICAM_CONTROL = 203
SET_CAMERA_MODE = 530
# Take-off and return are the exporters' own start and end; a camera-mode item only selects photo
# mode, which is what the exports do anyway.
_IGNORED = frozenset(
    {MavCmd.NAV_TAKEOFF, MavCmd.NAV_VTOL_TAKEOFF, MavCmd.NAV_RETURN_TO_LAUNCH, SET_CAMERA_MODE}
)

# MAV_FRAME values: heights above home, or above mean sea level.
_RELATIVE_FRAMES = frozenset({3, 6})  # GLOBAL_RELATIVE_ALT(_INT)
_AMSL_FRAMES = frozenset({0, 5})  # GLOBAL(_INT)
SAME_POINT_M = 0.5  # a lattice waypoint this close to a mission point is that point


@dataclass(frozen=True, eq=False)
class WaypointInfo:
    """Lattice waypoints with their probability and visit order (from ``waypoints.geojson``).

    Attributes
    ----------
    lonlat
        (n, 2) WGS84 positions.
    p
        (n,) probability of each waypoint's cell.
    visit
        (n,) 0-based visit position in the route, -1 for waypoints the route skips.
    """

    lonlat: np.ndarray
    p: np.ndarray
    visit: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.lonlat)
        if np.shape(self.lonlat) != (n, 2) or len(self.p) != n or len(self.visit) != n:
            raise ExportError("waypoint info: lonlat (n, 2), p (n,) and visit (n,) must agree")

    @classmethod
    def from_geojson(cls, obj: Any, *, source: str = "<waypoints>") -> WaypointInfo:
        """Read a ``waypoints.geojson`` object as lmpath writes it (Point features, ``p``, ``visit``)."""
        feats = obj.get("features") if isinstance(obj, dict) else None
        if not isinstance(feats, list):
            raise ExportError("not a GeoJSON FeatureCollection", path=source)
        ll, p, visit = [], [], []
        for i, f in enumerate(feats):
            try:
                lon, lat = f["geometry"]["coordinates"][:2]
                props = f["properties"]
                ll.append((float(lon), float(lat)))
                p.append(float(props["p"]))
                visit.append(-1 if props.get("visit") is None else int(props["visit"]))
            except (KeyError, TypeError, ValueError, IndexError):
                raise ExportError(
                    f"features[{i}]: not an lmpath waypoint (Point with 'p' and 'visit')",
                    path=source,
                ) from None
        return cls(np.array(ll, float).reshape(-1, 2), np.array(p, float), np.array(visit, int))


@dataclass(frozen=True, eq=False)
class FlightMission:
    """One vehicle's mission, as every exporter needs it.

    Attributes
    ----------
    name
        Shown in the exported files (the plan's file name without suffix).
    home_lonlat, home_alt_m
        Launch point (WGS84) and its altitude (AMSL) from ``plannedHomePosition``.
    items
        The mission items, unchanged.
    points_lonlat
        (k, 2) the ``NAV_WAYPOINT`` positions in flight order.
    heights_m
        (k,) height above home of each point.
    is_photo
        (k,) True where the camera is triggered (search points), False at routing corners.
    hold_s
        (k,) hold time at each point.
    speed_m_s
        Flight speed: the first ``DO_CHANGE_SPEED``, else the plan's hover (multirotor) speed.
    trigger_distance_m
        Distance-trigger spacing when the mission uses one (then every point is a photo point).
    zones
        The plan's fence and no-fly zones.
    unsupported
        Reasons the points do not describe the whole mission (a landing, a loop, terrain
        heights...); empty for lmpath's own missions.
    waypoints
        Probability and visit order of the lattice waypoints, when known.
    """

    name: str
    home_lonlat: np.ndarray
    home_alt_m: float
    items: tuple[MissionItem, ...]
    points_lonlat: np.ndarray
    heights_m: np.ndarray
    is_photo: np.ndarray
    hold_s: np.ndarray
    speed_m_s: float
    trigger_distance_m: float | None = None
    gimbal_pitch_deg: float = -90.0
    zones: tuple[Zone, ...] = ()
    unsupported: tuple[str, ...] = ()
    waypoints: WaypointInfo | None = field(default=None)

    def require_points(self, fmt: str) -> None:
        """Raise :class:`ExportError` unless the points describe the whole mission."""
        if self.unsupported:
            raise ExportError(
                f"{fmt} cannot express this mission: "
                + "; ".join(self.unsupported)
                + " (export it as .waypoints, which copies every item)"
            )
        if len(self.points_lonlat) == 0:
            raise ExportError(f"{fmt}: the mission has no waypoints (NAV_WAYPOINT items)")

    def point_info(self) -> tuple[np.ndarray, np.ndarray]:
        """(p, lattice index) of each mission point; NaN and -1 where unknown (corners, no info)."""
        k = len(self.points_lonlat)
        p, index = np.full(k, np.nan), np.full(k, -1, dtype=int)
        info = self.waypoints
        if info is None or len(info.lonlat) == 0 or k == 0:
            return p, index
        d = _metres(self.points_lonlat[:, None, :], info.lonlat[None, :, :])
        nearest = d.argmin(axis=1)
        hit = d[np.arange(k), nearest] <= SAME_POINT_M
        p[hit] = info.p[nearest[hit]]
        index[hit] = nearest[hit]
        return p, index


def flight_mission(
    plan: PlanFile,
    items: tuple[MissionItem, ...],
    *,
    name: str = "lmpath mission",
    waypoints: WaypointInfo | None = None,
) -> FlightMission:
    """Interpret ``items`` (from :func:`~lmpath.mission.items.read_mission_items`) over ``plan``.

    Raises
    ------
    ExportError
        The plan has no mission items.
    """
    if not items:
        raise ExportError(
            "the plan has no mission items (a fence-only plan?): plan a mission first",
            path=plan.path,
        )
    pts: list[tuple[float, float]] = []
    heights: list[float] = []
    photo: list[bool] = []
    hold: list[float] = []
    unsupported: list[str] = []
    speed: float | None = None
    spacing: float | None = None
    pitch = -90.0
    for n, it in enumerate(items, start=1):
        cmd = it.command
        if cmd == NAV_WAYPOINT:
            h = _height(it, plan.home_alt_m)
            if h is None:
                unsupported.append(f"item {n}: waypoint in MAV_FRAME {it.frame} (terrain heights)")
                h = math.nan
            pts.append((it.lon, it.lat))
            heights.append(h)
            photo.append(spacing is not None)
            hold.append(0.0 if math.isnan(it.params[0]) else it.params[0])
        elif cmd in (IMAGE_START_CAPTURE, DO_DIGICAM_CONTROL) and photo:
            photo[-1] = True  # a photo at the waypoint before
        elif cmd == MavCmd.DO_CHANGE_SPEED and speed is None and it.params[1] > 0:
            speed = it.params[1]
        elif cmd == MavCmd.DO_MOUNT_CONTROL and not math.isnan(it.params[0]):
            pitch = it.params[0]
        elif cmd == DO_SET_CAM_TRIGG_DIST:
            spacing = it.params[0] if it.params[0] > 0 else None
            if spacing is not None and photo:
                photo[-1] = True  # "trigger once now" fires at the point before
        elif cmd not in _IGNORED:
            unsupported.append(f"item {n}: MAV_CMD {cmd} is not a waypoint, photo or speed item")
    spacings = sorted({it.params[0] for it in items if it.command == DO_SET_CAM_TRIGG_DIST} - {0.0})
    if len(spacings) > 1:
        unsupported.append(f"several camera trigger distances {spacings} m")
    trigger = spacings[0] if spacings else None
    return FlightMission(
        name=name,
        home_lonlat=np.asarray(plan.home_lonlat, float),
        home_alt_m=float(plan.home_alt_m),
        items=items,
        points_lonlat=np.array(pts, float).reshape(-1, 2),
        heights_m=np.array(heights, float),
        is_photo=np.array(photo, bool),
        hold_s=np.array(hold, float),
        speed_m_s=float(speed if speed is not None else plan.hover_speed),
        trigger_distance_m=trigger if trigger is not None and trigger > 0 else None,
        gimbal_pitch_deg=pitch,
        zones=plan.zones,
        unsupported=tuple(unsupported),
        waypoints=waypoints,
    )


def _height(item: MissionItem, home_alt_m: float) -> float | None:
    """Height above home of a positioned item, None for frames lmpath cannot convert."""
    if item.frame in _RELATIVE_FRAMES:
        return item.alt
    if item.frame in _AMSL_FRAMES:
        return item.alt - home_alt_m
    return None


def _metres(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Equirectangular distance in metres between (.., 2) lon/lat arrays (exact below a km)."""
    lat = np.radians((a[..., 1] + b[..., 1]) / 2)
    dx = np.radians(b[..., 0] - a[..., 0]) * np.cos(lat)
    dy = np.radians(b[..., 1] - a[..., 1])
    return np.asarray(6_371_008.8 * np.hypot(dx, dy))
