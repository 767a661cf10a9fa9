"""Build the search mission as a QGroundControl ``.plan`` object and write it atomically.

The item sequence, all QGC ``SimpleItem`` objects with 7 params and ``doJumpId`` 1, 2, ...:

1. **Take-off** to the search altitude (frame 3). ArduCopter will not leave the ground in AUTO
   without a ``NAV_TAKEOFF`` (22); PX4 accepts one and otherwise inserts its own or refuses the
   mission (``MIS_TKO_LAND_REQ``), so it is always written for aircraft: 22 for multirotors (at
   the launch point) and planes, ``NAV_VTOL_TAKEOFF`` (84) for VTOLs. Planes and VTOLs get the
   first path vertex as the take-off position, because PX4 takes the climb-out course from
   launch towards it (ArduPilot ignores it), and planes a 15 deg minimum pitch (param 1, the value
   QGC-made plans carry). Rovers and boats get no take-off.
2. **Speed**, ``DO_CHANGE_SPEED`` (178): ground speed (type 1) for multirotors, airspeed (type 0)
   for planes and VTOLs, throttle -1 (unchanged).
3. **Gimbal nadir**, ``DO_MOUNT_CONTROL`` (205) with pitch -90 deg and mount mode
   MAVLINK_TARGETING. Both PX4 (``mavlink_mission.cpp`` accepts 205 and 1000) and ArduPilot
   (``AP_Mission``) run 205 in missions, and ArduPilot's mission code knew 205 long before it
   learned ``DO_GIMBAL_MANAGER_PITCHYAW`` (1000): 205 works on the older firmware still flown.
4. In ``"distance"`` trigger mode, ``DO_SET_CAM_TRIGG_DIST`` (206) with the distance and
   "trigger once now" set.
5. One ``NAV_WAYPOINT`` (16) per path vertex between the launch and the return, in frame 3
   (relative altitude) with ``AltitudeMode`` 1. In ``"photo"`` mode a search waypoint has the dwell
   as its hold time (param 1) and is followed by ``IMAGE_START_CAPTURE`` (2000, one image). Both
   autopilots run a DO item once the waypoint before it has completed, i.e. after its hold: the
   vehicle first stops and settles over the cell centre, then the photo is taken. Routing corners
   (around no-fly zones) have hold 0 and no photo. Yaw (param 4) is NaN, written as ``null`` as
   QGC does, so the vehicle keeps its own heading mode.
6. In ``"distance"`` mode, ``DO_SET_CAM_TRIGG_DIST`` 0 stops the trigger after the last waypoint.
7. ``NAV_RETURN_TO_LAUNCH`` (20).

The input's ``geoFence`` and ``rallyPoints`` are deep-copied unchanged when they are version 2.
Older version 1 sections are rewritten as version 2 with the same vertices and points (the v1
polygon becoming the inclusion polygon): QGC silently drops version 1 sections on load and MAVSDK's
importer refuses the whole file over them, so copying them verbatim would lose the fence.

Planes cannot hold over a point (the hold time is ignored by fixed-wing firmware), so for them the
``"distance"`` trigger is the one that images the cells; a warning says so.
"""

from __future__ import annotations

import copy
import logging
import math
import numbers
import os
from enum import StrEnum
from pathlib import Path
from typing import Any

import numpy as np

from lmpath.atomic import write_json
from lmpath.errors import ConfigError, PlanFileError
from lmpath.mission.commands import (
    MAV_MOUNT_MODE_MAVLINK_TARGETING,
    QGC_ALTITUDE_MODE_RELATIVE,
    MavCmd,
    MavFrame,
    VehicleKind,
    vehicle_kind,
)
from lmpath.mission.model import PlanFile
from lmpath.mission.reader import parse_plan

logger = logging.getLogger("lmpath")

_NAN = float("nan")
_SAME_POINT_M = 0.5  # launch this close to the plan's home is the plan's home
_MANY_ITEMS = 700  # above this, small autopilot storage may refuse the upload
_FIXED_WING_TAKEOFF_PITCH_DEG = 15.0  # minimum climb-out pitch, as in QGC-made plans


class Trigger(StrEnum):
    """How the camera is triggered."""

    PHOTO = "photo"
    """Stop at each search waypoint for the dwell, then take one photo."""
    DISTANCE = "distance"
    """Fly through the waypoints; the camera fires every ``trigger_distance_m``."""


def build_mission(
    plan: PlanFile,
    path_lonlat: np.ndarray,
    is_waypoint: np.ndarray,
    *,
    altitude_m: float,
    speed_m_s: float,
    trigger: str = "photo",
    photo_dwell_s: float = 1.0,
    trigger_distance_m: float | None = None,
) -> dict[str, Any]:
    """The search mission as a complete QGC ``.plan`` JSON object.

    Parameters
    ----------
    plan
        The input plan: its home, vehicle, geofence and rally points are carried over.
    path_lonlat
        (k, 2) the flown path in WGS84 (lon, lat), k >= 2: launch first and last.
    is_waypoint
        (k,) True at search photo points, False at routing corners and at the launch.
    altitude_m
        Flight height above home (m).
    speed_m_s
        Flight speed (m/s).
    trigger
        ``"photo"`` (a photo at each search waypoint) or ``"distance"`` (distance trigger).
    photo_dwell_s
        Hold time at each search waypoint in photo mode (s).
    trigger_distance_m
        Distance between photos in distance mode (m); required there.

    Returns
    -------
    dict
        The ``.plan`` object, ready for :func:`write_plan`.

    Raises
    ------
    ConfigError
        A bad path, flag array, altitude, speed, dwell, trigger or trigger distance.

    Examples
    --------
    >>> from lmpath.mission import parse_plan
    >>> plan = parse_plan({"fileType": "Plan",
    ...                    "mission": {"plannedHomePosition": [47.0, 8.0, 400.0]}})
    >>> path = np.array([[8.0, 47.0], [8.001, 47.0], [8.0, 47.0]])
    >>> m = build_mission(plan, path, np.array([False, True, False]),
    ...                   altitude_m=50.0, speed_m_s=8.0)
    >>> [item["command"] for item in m["mission"]["items"]]
    [22, 178, 205, 16, 2000, 20]
    """
    mode = _trigger(trigger)
    path, flags = _check_path(path_lonlat, is_waypoint)
    altitude = _positive("altitude_m", altitude_m)
    speed = _positive("speed_m_s", speed_m_s)
    dwell = _positive("photo_dwell_s", photo_dwell_s, zero_ok=True)
    spacing = None
    if mode is Trigger.DISTANCE:
        if trigger_distance_m is None:
            raise ConfigError("trigger 'distance' needs trigger_distance_m (metres between photos)")
        spacing = _positive("trigger_distance_m", trigger_distance_m)
    kind = vehicle_kind(plan.vehicle_type)
    _warn_oddities(kind, mode, altitude)
    items = _mission_items(
        kind, path, flags, altitude=altitude, speed=speed, dwell=dwell, spacing=spacing
    )
    return {
        "fileType": "Plan",
        "geoFence": _geofence_v2(plan.geofence_raw),
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": plan.cruise_speed if kind is VehicleKind.MULTIROTOR else speed,
            "firmwareType": plan.firmware_type,
            "globalPlanAltitudeMode": QGC_ALTITUDE_MODE_RELATIVE,
            "hoverSpeed": speed if kind is not VehicleKind.FIXED_WING else plan.hover_speed,
            "items": items,
            "plannedHomePosition": _home(plan, path[0]),
            "vehicleType": plan.vehicle_type,
            "version": 2,
        },
        "rallyPoints": _rally_v2(plan.rally_raw),
        "version": 1,
    }


def _mission_items(
    kind: VehicleKind,
    path: np.ndarray,
    flags: np.ndarray,
    *,
    altitude: float,
    speed: float,
    dwell: float,
    spacing: float | None,
) -> list[dict[str, Any]]:
    """The item sequence of the module docstring; ``spacing`` None means photo mode."""
    items = _Items(altitude)
    if kind is not VehicleKind.SURFACE:
        # Planes and VTOLs take off towards the first leg; PX4 takes the course from it.
        ahead = path[1] if kind is not VehicleKind.MULTIROTOR and len(path) > 2 else path[0]
        items.takeoff(kind, ahead)
    speed_type = 1.0 if kind in (VehicleKind.MULTIROTOR, VehicleKind.SURFACE) else 0.0
    items.command(MavCmd.DO_CHANGE_SPEED, [speed_type, speed, -1.0, 0.0])
    nadir = [-90.0, 0.0, 0.0, 0.0, 0.0, 0.0, MAV_MOUNT_MODE_MAVLINK_TARGETING]
    items.command(MavCmd.DO_MOUNT_CONTROL, nadir)
    if spacing is not None:
        items.command(MavCmd.DO_SET_CAM_TRIGG_DIST, [spacing, 0.0, 1.0])
    for lonlat, search in zip(path[1:-1], flags[1:-1], strict=True):
        photo = bool(search) and spacing is None
        items.waypoint(lonlat, hold_s=dwell if photo else 0.0)
        if photo:
            items.command(MavCmd.IMAGE_START_CAPTURE, [0.0, 0.0, 1.0, 0.0])
    if spacing is not None:
        items.command(MavCmd.DO_SET_CAM_TRIGG_DIST, [0.0, 0.0, 0.0])
    items.command(MavCmd.NAV_RETURN_TO_LAUNCH, [])
    if len(items.items) > _MANY_ITEMS:
        logger.warning(
            "the mission has %d items: check that the autopilot can store that many "
            "(ArduPilot's limit depends on the board's storage)",
            len(items.items),
        )
    return items.items


def _warn_oddities(kind: VehicleKind, mode: Trigger, altitude: float) -> None:
    if altitude > 120.0:
        logger.warning(
            "flight altitude %.0f m is above the 120 m limit of many countries", altitude
        )
    if kind is VehicleKind.FIXED_WING and mode is Trigger.PHOTO:
        logger.warning(
            "photo trigger on a fixed-wing plan: planes cannot hold over a waypoint, so photos "
            "are taken in passing; the 'distance' trigger is the usual choice for planes"
        )


def write_plan(
    path: str | Path, mission: dict[str, Any], *, input_path: str | Path | None = None
) -> Path:
    """Write ``mission`` (from :func:`build_mission`) as a ``.plan`` file, atomically.

    Parameters
    ----------
    path
        Output file; its folder is created.
    mission
        The ``.plan`` object. It is checked with :func:`~lmpath.mission.parse_plan` first, so
        what is written can be read back.
    input_path
        The plan the mission was made from: writing onto it (also through a symlink or hard
        link) is refused.

    Raises
    ------
    PlanFileError
        ``path`` is the input plan, ``mission`` is not a valid plan, or the file cannot be written.
    """
    target = Path(path)
    if input_path is not None and same_file(target, Path(input_path)):
        raise PlanFileError(
            f"refusing to overwrite the input plan {input_path}; choose another output path",
            path=target,
        )
    parse_plan(mission, source=str(target))
    try:
        return write_json(target, mission)
    except ValueError as exc:  # NaN or infinity somewhere: not JSON
        raise PlanFileError(
            f"the mission holds a value JSON cannot store: {exc}", path=target
        ) from exc
    except OSError as exc:
        raise PlanFileError(f"cannot write the plan: {exc.strerror or exc}", path=target) from exc


class _Items:
    """Accumulates QGC SimpleItems with sequential ``doJumpId``."""

    def __init__(self, altitude_m: float) -> None:
        self.altitude_m = float(altitude_m)
        self.items: list[dict[str, Any]] = []

    def _add(self, cmd: MavCmd, frame: MavFrame, params: list[float], *, positioned: bool) -> None:
        full = [*map(float, params), *([0.0] * (7 - len(params)))]
        item: dict[str, Any] = {
            "autoContinue": True,
            "command": int(cmd),
            "doJumpId": len(self.items) + 1,
            "frame": int(frame),
            "params": [None if math.isnan(v) else v for v in full],
            "type": "SimpleItem",
        }
        if positioned:
            item["AMSLAltAboveTerrain"] = None
            item["Altitude"] = self.altitude_m
            item["AltitudeMode"] = QGC_ALTITUDE_MODE_RELATIVE
        self.items.append(dict(sorted(item.items())))

    def command(self, cmd: MavCmd, params: list[float]) -> None:
        self._add(cmd, MavFrame.MISSION, params, positioned=False)

    def _at(self, cmd: MavCmd, p1: float, lonlat: np.ndarray) -> None:
        lon, lat = float(lonlat[0]), float(lonlat[1])
        params = [p1, 0.0, 0.0, _NAN, lat, lon, self.altitude_m]
        self._add(cmd, MavFrame.GLOBAL_RELATIVE_ALT, params, positioned=True)

    def waypoint(self, lonlat: np.ndarray, *, hold_s: float) -> None:
        self._at(MavCmd.NAV_WAYPOINT, hold_s, lonlat)

    def takeoff(self, kind: VehicleKind, lonlat: np.ndarray) -> None:
        if kind is VehicleKind.VTOL:
            self._at(MavCmd.NAV_VTOL_TAKEOFF, 0.0, lonlat)
        else:
            pitch = _FIXED_WING_TAKEOFF_PITCH_DEG if kind is VehicleKind.FIXED_WING else 0.0
            self._at(MavCmd.NAV_TAKEOFF, pitch, lonlat)


def _trigger(value: str) -> Trigger:
    try:
        return Trigger(value)
    except ValueError:
        choices = ", ".join(repr(t.value) for t in Trigger)
        raise ConfigError(f"unknown trigger {value!r}; choose one of {choices}") from None


def _positive(name: str, value: object, *, zero_ok: bool = False) -> float:
    """``value`` as a float, if it is a finite number > 0 (>= 0 with ``zero_ok``)."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    v = float(value) if ok else math.nan  # type: ignore[arg-type]
    if not (math.isfinite(v) and (v > 0 or (zero_ok and v == 0))):
        bound = ">= 0" if zero_ok else "> 0"
        raise ConfigError(f"{name} must be a finite number {bound}, got {value!r}")
    return v


def _check_path(path_lonlat: np.ndarray, is_waypoint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    try:
        path = np.asarray(path_lonlat, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"path_lonlat must be an (k, 2) array of numbers: {exc}") from None
    if path.ndim != 2 or path.shape[1] != 2 or len(path) < 2:
        raise ConfigError(f"path_lonlat must have shape (k, 2) with k >= 2, got {path.shape}")
    if not np.isfinite(path).all():
        raise ConfigError("path_lonlat holds NaN or infinite coordinates")
    if np.any(np.abs(path[:, 0]) > 180) or np.any(np.abs(path[:, 1]) > 90):
        raise ConfigError("path_lonlat is not WGS84 (lon, lat): a value is out of range")
    flags = np.asarray(is_waypoint)
    if flags.shape != (len(path),) or flags.dtype != np.bool_:
        raise ConfigError(
            f"is_waypoint must be a bool array of shape ({len(path)},), got {flags.dtype} {flags.shape}"
        )
    if _distance_m(path[0], path[-1]) > _SAME_POINT_M:
        raise ConfigError("the path must end where it starts (the launch point)")
    return path, flags


def _distance_m(a: np.ndarray, b: np.ndarray) -> float:
    """Equirectangular distance in metres: exact enough below a kilometre."""
    lat = math.radians((a[1] + b[1]) / 2)
    dx = math.radians(b[0] - a[0]) * math.cos(lat)
    dy = math.radians(b[1] - a[1])
    return 6_371_008.8 * math.hypot(dx, dy)


def _geofence_v2(raw: dict[str, Any]) -> dict[str, Any]:
    """The input's geoFence, deep-copied; a version 1 (or missing) fence is rewritten as version 2."""
    if raw.get("version") == 2:
        return copy.deepcopy(raw)
    polygon = copy.deepcopy(raw.get("polygon", []))
    fence: dict[str, Any] = {
        "circles": [],
        "polygons": [{"inclusion": True, "polygon": polygon, "version": 1}] if polygon else [],
        "version": 2,
    }
    if raw.get("breachReturn") is not None:
        fence["breachReturn"] = copy.deepcopy(raw["breachReturn"])
    if raw:
        logger.info("geoFence version 1 written as version 2 (QGC and MAVSDK ignore or refuse v1)")
    return fence


def _rally_v2(raw: dict[str, Any]) -> dict[str, Any]:
    """The input's rallyPoints, deep-copied; version 1 is rewritten as version 2, same points."""
    if raw.get("version") == 2:
        return copy.deepcopy(raw)
    return {"points": copy.deepcopy(raw.get("points", [])), "version": 2}


def _home(plan: PlanFile, launch: np.ndarray) -> list[float]:
    """``plannedHomePosition`` [lat, lon, alt]: the plan's, unless the launch was overridden."""
    if _distance_m(plan.home_lonlat, launch) <= _SAME_POINT_M:
        lon, lat = float(plan.home_lonlat[0]), float(plan.home_lonlat[1])
    else:
        logger.info("launch point differs from the plan's home: writing it as the home position")
        lon, lat = float(launch[0]), float(launch[1])
    return [lat, lon, float(plan.home_alt_m)]


def same_file(a: Path, b: Path) -> bool:
    """True when ``a`` and ``b`` name one file: same resolved path, or the same inode."""
    if a.resolve() == b.resolve():
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist yet
        return False
