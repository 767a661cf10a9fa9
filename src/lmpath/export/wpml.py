"""DJI WPML 1.0.2 wayline files (``.kmz``): ``wpmz/template.kml`` and ``wpmz/waylines.wpml``.

Element names, values and rules are those of DJI's Cloud API "DJI WPML" pages (template.kml,
waylines.wpml, common elements; see :mod:`lmpath.export.drones` for the addresses):

- ``wpml:missionConfig``: ``flyToWaylineMode`` ``safely`` (climb first, then fly to the first
  point), ``finishAction`` ``goHome``, ``exitOnRCLost`` ``executeLostAction`` with
  ``executeRCLostAction`` ``goBack`` by default, ``takeOffSecurityHeight`` and
  ``globalRTHHeight`` from the mission height, ``globalTransitionalSpeed`` the mission speed, and
  the preset's ``droneInfo`` / ``payloadInfo``.
- One waypoint template / one wayline (``templateId`` 0, ``waylineId`` 0), heights relative to
  the take-off point (``heightMode`` / ``executeHeightMode`` ``relativeToStartPoint``): a ``.plan``
  mission flies heights above home, and converting to ellipsoid heights would need the geoid.
- Every point is ``toPointAndStopWithDiscontinuityCurvature`` (straight legs, stop at the point),
  heading ``followWayline``; ``wpml:index`` runs 0, 1, 2, ... in flight order.
- Actions (``actionGroupId`` 0, 1, ... over the file, ``actionId`` 0, 1, ... in each group, trigger
  ``reachPoint``): at the first point ``gimbalRotate`` to the mission's pitch (-90: nadir); at each
  search point ``hover`` for the hold time (when > 0), then ``takePhoto``; routing corners get
  none. With a distance trigger, a ``multipleDistance`` ``takePhoto`` group spans each run of
  points flown with the trigger on.

Limits (refused with an :class:`~lmpath.errors.ExportError` that names the value, never clipped):
speed outside the preset's range, a height outside its range, more points than ``wpml:index`` can
number (65 536). Nothing is split: a search mission that breaks a limit is re-planned, not cut.
"""

from __future__ import annotations

import io
import zipfile
from xml.etree import ElementTree as ET

import numpy as np

from lmpath.errors import ExportError
from lmpath.export.base import EXPORTERS, ExportOptions
from lmpath.export.drones import SPEC_TAKEOFF_HEIGHT_RANGE_M, DronePreset, get_drone
from lmpath.export.model import FlightMission
from lmpath.params import RC_LOST_ACTIONS  # waylines.wpml: executeRCLostAction

KML_NS = "http://www.opengis.net/kml/2.2"
WPML_NS = "http://www.dji.com/wpmz/1.0.2"
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)  # fixed entry dates: same mission, same bytes

ET.register_namespace("", KML_NS)
ET.register_namespace("wpml", WPML_NS)


def _w(parent: ET.Element, tag: str, text: object | None = None) -> ET.Element:
    el = ET.SubElement(parent, f"{{{WPML_NS}}}{tag}")
    if text is not None:
        el.text = _fmt(text)
    return el


def _k(parent: ET.Element, tag: str) -> ET.Element:
    return ET.SubElement(parent, f"{{{KML_NS}}}{tag}")


def _fmt(v: object) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return f"{v:.10g}"
    return str(v)


def check_limits(mission: FlightMission, drone: DronePreset) -> None:
    """Raise :class:`ExportError` when the mission breaks one of the drone's WPML limits."""
    mission.require_points("DJI WPML")
    lo, hi = drone.speed_range_m_s
    if not lo <= mission.speed_m_s <= hi:
        raise ExportError(
            f"speed {mission.speed_m_s:g} m/s is outside [{lo:g}, {hi:g}] m/s, the range DJI WPML "
            f"allows for {drone.title}: re-plan with --speed in that range (refused, not clipped)"
        )
    lo, hi = drone.height_range_m
    bad = ~((mission.heights_m >= lo) & (mission.heights_m <= hi))
    if bad.any():
        k = int(np.argmax(bad))
        raise ExportError(
            f"waypoint {k + 1} is {mission.heights_m[k]:g} m above take-off, outside "
            f"[{lo:g}, {hi:g}] m for {drone.title}: re-plan with --altitude in that range"
        )
    if len(mission.points_lonlat) > drone.max_waypoints:
        raise ExportError(
            f"{len(mission.points_lonlat)} waypoints, more than the {drone.max_waypoints} one "
            "DJI wayline can number (wpml:index 0..65535): plan a smaller area or fewer "
            "waypoints (refused, not split)"
        )


def build_wpml(mission: FlightMission, options: ExportOptions) -> tuple[bytes, bytes]:
    """The UTF-8 bytes of ``template.kml`` and ``waylines.wpml``.

    Raises
    ------
    ExportError
        Unknown drone or RC-lost action, a mission lmpath cannot express, or a limit broken.
    """
    drone = get_drone(options.drone)
    if options.rc_lost_action not in RC_LOST_ACTIONS:
        raise ExportError(
            f"unknown RC-lost action {options.rc_lost_action!r}; choose one of {RC_LOST_ACTIONS}"
        )
    check_limits(mission, drone)
    template = _document(mission, options, drone, template=True)
    waylines = _document(mission, options, drone, template=False)
    return _xml(template), _xml(waylines)


def _xml(root: ET.Element) -> bytes:
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


def _document(
    mission: FlightMission, options: ExportOptions, drone: DronePreset, *, template: bool
) -> ET.Element:
    root = ET.Element(f"{{{KML_NS}}}kml")
    doc = _k(root, "Document")
    if template:
        _w(doc, "author", "lmpath")
        if options.created_ms:  # optional elements; left out by default so exports are repeatable
            _w(doc, "createTime", options.created_ms)
            _w(doc, "updateTime", options.created_ms)
    _mission_config(doc, mission, options, drone)
    folder = _k(doc, "Folder")
    if template:
        _w(folder, "templateType", "waypoint")
    _w(folder, "templateId", 0)
    if template:
        sys_param = _w(folder, "waylineCoordinateSysParam")
        _w(sys_param, "coordinateMode", "WGS84")
        _w(sys_param, "heightMode", "relativeToStartPoint")
        _w(folder, "autoFlightSpeed", mission.speed_m_s)
        _w(folder, "globalHeight", float(mission.heights_m[0]))
        _w(folder, "gimbalPitchMode", "usePointSetting")
        _heading(folder, "globalWaypointHeadingParam")
        _w(folder, "globalWaypointTurnMode", "toPointAndStopWithDiscontinuityCurvature")
        payload = _w(folder, "payloadParam")
        _w(payload, "payloadPositionIndex", drone.payload_position)
        _w(payload, "imageFormat", drone.lenses)
    else:
        _w(folder, "executeHeightMode", "relativeToStartPoint")
        _w(folder, "waylineId", 0)
        _w(folder, "autoFlightSpeed", mission.speed_m_s)
    groups = _ActionGroups(drone)
    for i, (lon, lat) in enumerate(mission.points_lonlat):
        pm = _placemark(folder, mission, i, float(lon), float(lat), template=template)
        groups.at_point(pm, mission, i)
    return root


def _mission_config(
    doc: ET.Element, mission: FlightMission, options: ExportOptions, drone: DronePreset
) -> None:
    cfg = _w(doc, "missionConfig")
    _w(cfg, "flyToWaylineMode", "safely")
    _w(cfg, "finishAction", "goHome")
    _w(cfg, "exitOnRCLost", "executeLostAction")
    _w(cfg, "executeRCLostAction", options.rc_lost_action)
    lo, hi = SPEC_TAKEOFF_HEIGHT_RANGE_M
    _w(cfg, "takeOffSecurityHeight", float(np.clip(mission.heights_m[0], lo, hi)))
    _w(cfg, "globalTransitionalSpeed", mission.speed_m_s)
    _w(cfg, "globalRTHHeight", float(mission.heights_m.max()))
    info = _w(cfg, "droneInfo")
    _w(info, "droneEnumValue", drone.drone_enum)
    _w(info, "droneSubEnumValue", drone.drone_sub_enum)
    payload = _w(cfg, "payloadInfo")
    _w(payload, "payloadEnumValue", drone.payload_enum)
    _w(payload, "payloadPositionIndex", drone.payload_position)


def _heading(parent: ET.Element, tag: str) -> None:
    param = _w(parent, tag)
    _w(param, "waypointHeadingMode", "followWayline")
    _w(param, "waypointHeadingPathMode", "followBadArc")


def _placemark(
    folder: ET.Element, mission: FlightMission, i: int, lon: float, lat: float, *, template: bool
) -> ET.Element:
    pm = _k(folder, "Placemark")
    coords = _k(_k(pm, "Point"), "coordinates")
    coords.text = f"{lon:.9f},{lat:.9f}"
    _w(pm, "index", i)
    h = float(mission.heights_m[i])
    if template:
        # relativeToStartPoint: the spec has ellipsoidHeight equal to height.
        _w(pm, "ellipsoidHeight", h)
        _w(pm, "height", h)
        _w(pm, "useGlobalHeight", 0)
        _w(pm, "useGlobalSpeed", 1)
        _w(pm, "useGlobalHeadingParam", 1)
        _w(pm, "useGlobalTurnParam", 1)
        _w(pm, "gimbalPitchAngle", mission.gimbal_pitch_deg)
    else:
        _w(pm, "executeHeight", h)
        _w(pm, "waypointSpeed", mission.speed_m_s)
        _heading(pm, "waypointHeadingParam")
        turn = _w(pm, "waypointTurnParam")
        _w(turn, "waypointTurnMode", "toPointAndStopWithDiscontinuityCurvature")
        _w(turn, "waypointTurnDampingDist", 0)
    return pm


class _ActionGroups:
    """Numbers action groups 0, 1, ... across the document and actions 0, 1, ... per group."""

    def __init__(self, drone: DronePreset) -> None:
        self.drone = drone
        self.next_id = 0

    def at_point(self, pm: ET.Element, mission: FlightMission, i: int) -> None:
        photo = mission.is_photo
        if i == 0:
            self._group(pm, 0, 0, [("gimbalRotate", {"pitch": mission.gimbal_pitch_deg})])
        spacing = mission.trigger_distance_m
        if spacing is not None:
            if photo[i] and (i == 0 or not photo[i - 1]):  # a run of triggered points starts
                end = i
                while end + 1 < len(photo) and photo[end + 1]:
                    end += 1
                self._group(pm, i, end, [("takePhoto", {"suffix": f"run{i}"})], spacing=spacing)
        elif photo[i]:
            acts: list[tuple[str, dict[str, float | str]]] = []
            if mission.hold_s[i] > 0:
                acts.append(("hover", {"time": float(mission.hold_s[i])}))
            acts.append(("takePhoto", {"suffix": f"wp{i}"}))
            self._group(pm, i, i, acts)

    def _group(
        self,
        pm: ET.Element,
        start: int,
        end: int,
        actions: list[tuple[str, dict[str, float | str]]],
        spacing: float | None = None,
    ) -> None:
        g = _w(pm, "actionGroup")
        _w(g, "actionGroupId", self.next_id)
        self.next_id += 1
        _w(g, "actionGroupStartIndex", start)
        _w(g, "actionGroupEndIndex", end)
        _w(g, "actionGroupMode", "sequence")
        trig = _w(g, "actionTrigger")
        if spacing is None:
            _w(trig, "actionTriggerType", "reachPoint")
        else:
            _w(trig, "actionTriggerType", "multipleDistance")
            _w(trig, "actionTriggerParam", float(spacing))
        for k, (func, args) in enumerate(actions):
            a = _w(g, "action")
            _w(a, "actionId", k)
            _w(a, "actionActuatorFunc", func)
            self._params(_w(a, "actionActuatorFuncParam"), func, args)

    def _params(self, p: ET.Element, func: str, args: dict[str, float | str]) -> None:
        pos = self.drone.payload_position
        if func == "hover":
            _w(p, "hoverTime", args["time"])
        elif func == "gimbalRotate":
            _w(p, "gimbalHeadingYawBase", "north")
            _w(p, "gimbalRotateMode", "absoluteAngle")
            _w(p, "gimbalPitchRotateEnable", 1)
            _w(p, "gimbalPitchRotateAngle", float(args["pitch"]))
            for axis in ("Roll", "Yaw"):
                _w(p, f"gimbal{axis}RotateEnable", 0)
                _w(p, f"gimbal{axis}RotateAngle", 0)
            _w(p, "gimbalRotateTimeEnable", 0)
            _w(p, "gimbalRotateTime", 0)
            _w(p, "payloadPositionIndex", pos)
        else:  # takePhoto
            _w(p, "payloadPositionIndex", pos)
            _w(p, "fileSuffix", args["suffix"])
            if self.drone.per_photo_lenses:
                _w(p, "payloadLensIndex", self.drone.lenses)
            _w(p, "useGlobalPayloadLensIndex", 0 if self.drone.per_photo_lenses else 1)


@EXPORTERS.register("kmz")
class KmzExporter:
    """DJI WPML wayline file for DJI Pilot 2 / FlightHub 2."""

    name = "kmz"
    suffix = ".kmz"

    def render(self, mission: FlightMission, options: ExportOptions) -> bytes:
        """A ZIP holding ``wpmz/template.kml`` and ``wpmz/waylines.wpml``."""
        template, waylines = build_wpml(mission, options)
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            for name, data in (("wpmz/template.kml", template), ("wpmz/waylines.wpml", waylines)):
                info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
                info.compress_type = zipfile.ZIP_DEFLATED
                zf.writestr(info, data)
        return buf.getvalue()
