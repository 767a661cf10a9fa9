"""An independent checker of DJI WPML 1.0.2 files, written from the spec's tables (not from the writer).

Source: DJI Cloud API, "DJI WPML" (template.kml, waylines.wpml, common elements) and "Product
Support" (enumeration values), developer.dji.com/doc/cloud-api-tutorial/{en,cn}/... Each table row
marked "required" (必需元素) for the waypoint template is a rule below, with its value range or
enumeration; conditional rows carry their condition. :func:`check_kmz` returns every problem
found (an empty list for a valid file) so that a test can show them all at once.
"""

from __future__ import annotations

import io
import re
import zipfile
from xml.etree import ElementTree as ET

W = "{http://www.dji.com/wpmz/1.0.2}"
K = "{http://www.opengis.net/kml/2.2}"

# Product Support: aircraft (type, sub_type) and camera types (type of type-subtype-gimbalindex).
DRONE_TYPES = {
    (103, 0), (89, 0), (60, 0), (67, 0), (67, 1), (77, 0), (77, 1), (77, 3),
    (91, 0), (91, 1), (100, 0), (100, 1), (99, 0), (99, 1),
}  # fmt: skip
PAYLOAD_TYPES = {
    20, 26, 41, 42, 43, 61, 82, 83, 52, 53, 88, 89, 66, 67, 129, 80, 81, 98, 99, 39, 165, 176
}  # fmt: skip

FLY_TO = {"safely", "pointToPoint"}
FINISH = {"goHome", "noAction", "autoLand", "gotoFirstWaypoint"}
EXIT_ON_RC_LOST = {"goContinue", "executeLostAction"}
RC_LOST = {"goBack", "landing", "hover"}
TEMPLATE_TYPES = {"waypoint", "mapping2d", "mapping3d", "mappingStrip"}
HEIGHT_MODES = {"EGM96", "relativeToStartPoint", "aboveGroundLevel", "realTimeFollowSurface"}
EXECUTE_HEIGHT_MODES = {"WGS84", "relativeToStartPoint", "realTimeFollowSurface"}
TURN_MODES = {
    "coordinateTurn", "toPointAndStopWithDiscontinuityCurvature",
    "toPointAndStopWithContinuityCurvature", "toPointAndPassWithContinuityCurvature",
}  # fmt: skip
CURVED = {"toPointAndStopWithContinuityCurvature", "toPointAndPassWithContinuityCurvature"}
HEADING_MODES = {"followWayline", "manually", "fixed", "smoothTransition", "towardPOI"}
HEADING_PATH_MODES = {"clockwise", "counterClockwise", "followBadArc"}
GIMBAL_PITCH_MODES = {"manual", "usePointSetting"}
LENSES = {"wide", "zoom", "ir", "narrow_band", "visable"}
TRIGGERS = {"reachPoint", "betweenAdjacentPoints", "multipleTiming", "multipleDistance"}
ACTUATORS = {
    "takePhoto", "startRecord", "stopRecord", "focus", "zoom", "customDirName", "gimbalRotate",
    "rotateYaw", "hover", "gimbalEvenlyRotate", "accurateShoot", "orientedShoot", "panoShot",
    "recordPointCloud",
}  # fmt: skip
# Required action parameters for the actions the checker knows (common elements, per action).
ACTION_PARAMS = {
    "takePhoto": ("payloadPositionIndex", "fileSuffix", "useGlobalPayloadLensIndex"),
    "hover": ("hoverTime",),
    "gimbalRotate": (
        "payloadPositionIndex", "gimbalHeadingYawBase", "gimbalRotateMode",
        "gimbalPitchRotateEnable", "gimbalPitchRotateAngle", "gimbalRollRotateEnable",
        "gimbalRollRotateAngle", "gimbalYawRotateEnable", "gimbalYawRotateAngle",
        "gimbalRotateTimeEnable", "gimbalRotateTime",
    ),
}  # fmt: skip
# takePhoto's payloadLensIndex is required on these aircraft (droneEnumValue): M30, M3D, M4D, M4.
LENS_INDEX_REQUIRED = {67, 91, 100, 99}
MAX_ID = 65535


class _Check:
    def __init__(self, name: str) -> None:
        self.name = name
        self.problems: list[str] = []

    def fail(self, where: str, msg: str) -> None:
        self.problems.append(f"{self.name}: {where}: {msg}")

    def get(self, parent: ET.Element, tag: str, where: str) -> ET.Element | None:
        el = parent.find(W + tag)
        if el is None:
            self.fail(where, f"required wpml:{tag} is missing")
        return el

    def text(self, parent: ET.Element, tag: str, where: str) -> str | None:
        el = self.get(parent, tag, where)
        if el is None:
            return None
        if not (el.text or "").strip():
            self.fail(where, f"wpml:{tag} is empty")
            return None
        return (el.text or "").strip()

    def enum(self, parent: ET.Element, tag: str, where: str, allowed: set[str]) -> str | None:
        v = self.text(parent, tag, where)
        if v is not None and v not in allowed:
            self.fail(where, f"wpml:{tag} {v!r} is not one of {sorted(allowed)}")
        return v

    def num(
        self,
        parent: ET.Element,
        tag: str,
        where: str,
        lo: float | None = None,
        hi: float | None = None,
        *,
        integer: bool = False,
        positive: bool = False,
    ) -> float | None:
        v = self.text(parent, tag, where)
        if v is None:
            return None
        try:
            x = int(v) if integer else float(v)
        except ValueError:
            self.fail(where, f"wpml:{tag} {v!r} is not {'an integer' if integer else 'a number'}")
            return None
        if (lo is not None and x < lo) or (hi is not None and x > hi) or (positive and x <= 0):
            self.fail(
                where, f"wpml:{tag} {x} is outside [{lo}, {hi}]" + (" (> 0)" if positive else "")
            )
        return float(x)

    def flag(self, parent: ET.Element, tag: str, where: str) -> str | None:
        return self.enum(parent, tag, where, {"0", "1"})

    def lenses(self, parent: ET.Element, tag: str, where: str) -> None:
        v = self.text(parent, tag, where)
        if v is not None and not set(v.split(",")) <= LENSES:
            self.fail(where, f"wpml:{tag} {v!r} holds a lens not in {sorted(LENSES)}")


def _mission_config(c: _Check, doc: ET.Element) -> int | None:
    cfg = c.get(doc, "missionConfig", "Document")
    if cfg is None:
        return None
    w = "missionConfig"
    c.enum(cfg, "flyToWaylineMode", w, FLY_TO)
    c.enum(cfg, "finishAction", w, FINISH)
    if c.enum(cfg, "exitOnRCLost", w, EXIT_ON_RC_LOST) == "executeLostAction":
        c.enum(cfg, "executeRCLostAction", w, RC_LOST)
    c.num(cfg, "takeOffSecurityHeight", w, 1.2, 1500)
    c.num(cfg, "globalTransitionalSpeed", w, 1, 15)
    c.num(cfg, "globalRTHHeight", w, 2, 1500)
    drone = c.get(cfg, "droneInfo", w)
    enum = None
    if drone is not None:
        t = c.num(drone, "droneEnumValue", "droneInfo", integer=True)
        s = c.num(drone, "droneSubEnumValue", "droneInfo", integer=True)
        if t is not None and s is not None:
            enum = int(t)
            if (int(t), int(s)) not in DRONE_TYPES:
                c.fail("droneInfo", f"({int(t)}, {int(s)}) is not in the Product Support table")
    payload = c.get(cfg, "payloadInfo", w)
    if payload is not None:
        p = c.num(payload, "payloadEnumValue", "payloadInfo", integer=True)
        if p is not None and int(p) not in PAYLOAD_TYPES:
            c.fail("payloadInfo", f"payloadEnumValue {int(p)} is not a camera type of the table")
        c.num(payload, "payloadPositionIndex", "payloadInfo", 0, 7, integer=True)
    return enum


def _heading(c: _Check, parent: ET.Element, tag: str, where: str) -> None:
    h = c.get(parent, tag, where)
    if h is None:
        return
    mode = c.enum(h, "waypointHeadingMode", tag, HEADING_MODES)
    if mode == "smoothTransition":
        c.num(h, "waypointHeadingAngle", tag, -180, 180)
    if mode == "towardPOI":
        c.text(h, "waypointPoiPoint", tag)
    c.enum(h, "waypointHeadingPathMode", tag, HEADING_PATH_MODES)


def _point(c: _Check, pm: ET.Element, where: str) -> tuple[float, float] | None:
    coords = pm.find(f"{K}Point/{K}coordinates")
    if coords is None or not (coords.text or "").strip():
        c.fail(where, "Point/coordinates is missing")
        return None
    try:
        lon, lat = (float(v) for v in (coords.text or "").strip().split(",")[:2])
    except ValueError:
        c.fail(where, f"coordinates {coords.text!r} are not 'longitude,latitude'")
        return None
    if not (-180 <= lon <= 180 and -90 <= lat <= 90):
        c.fail(where, f"coordinates {lon},{lat} out of range")
    return lon, lat


class _Actions:
    """Action groups: ids unique and consecutive from 0 in the file, actions 0, 1, ... per group."""

    def __init__(self, c: _Check, drone_enum: int | None, n_points: int) -> None:
        self.c, self.drone_enum, self.n_points = c, drone_enum, n_points
        self.group_ids: list[int] = []
        self.photos: set[int] = set()  # point indexes with a reachPoint takePhoto
        self.funcs: dict[int, list[str]] = {}

    def check(self, pm: ET.Element, index: int) -> None:
        c = self.c
        for g in pm.findall(W + "actionGroup"):
            where = f"actionGroup at point {index}"
            gid = c.num(g, "actionGroupId", where, 0, MAX_ID, integer=True)
            start = c.num(g, "actionGroupStartIndex", where, 0, MAX_ID, integer=True)
            end = c.num(g, "actionGroupEndIndex", where, 0, MAX_ID, integer=True)
            if gid is not None:
                self.group_ids.append(int(gid))
            if start is not None and end is not None and end < start:
                c.fail(where, "actionGroupEndIndex < actionGroupStartIndex")
            if end is not None and end >= self.n_points:
                c.fail(where, f"actionGroupEndIndex {int(end)} is past the last waypoint")
            c.enum(g, "actionGroupMode", where, {"sequence"})
            trig = c.get(g, "actionTrigger", where)
            kind = None if trig is None else c.enum(trig, "actionTriggerType", where, TRIGGERS)
            if kind in ("multipleTiming", "multipleDistance") and trig is not None:
                c.num(trig, "actionTriggerParam", where, positive=True)
            actions = g.findall(W + "action")
            if not actions:
                c.fail(where, "an action group without actions")
            for k, a in enumerate(actions):
                aid = c.num(a, "actionId", where, 0, MAX_ID, integer=True)
                if aid is not None and int(aid) != k:
                    c.fail(where, f"actionId {int(aid)} at position {k}: not consecutive from 0")
                func = c.enum(a, "actionActuatorFunc", where, ACTUATORS)
                params = c.get(a, "actionActuatorFuncParam", where)
                if func is None or params is None:
                    continue
                self.funcs.setdefault(index, []).append(func)
                for tag in ACTION_PARAMS.get(func, ()):
                    c.text(params, tag, f"{where} {func}")
                if func == "hover":
                    c.num(params, "hoverTime", f"{where} hover", positive=True)
                if func == "takePhoto":
                    if self.drone_enum in LENS_INDEX_REQUIRED:
                        c.lenses(params, "payloadLensIndex", f"{where} takePhoto")
                    elif params.find(W + "payloadLensIndex") is not None:
                        c.fail(where, "payloadLensIndex on a model whose table does not list it")
                    if kind == "reachPoint":
                        self.photos.add(index)

    def finish(self) -> None:
        if self.group_ids != list(range(len(self.group_ids))):
            self.c.fail("actionGroupId", f"not unique and consecutive from 0: {self.group_ids}")


def _folder(
    c: _Check, doc: ET.Element, *, template: bool, drone_enum: int | None
) -> dict[str, object]:
    folders = doc.findall(K + "Folder")
    if len(folders) != 1:
        c.fail("Document", f"{len(folders)} Folder elements; a waypoint template has one")
        return {}
    f = folders[0]
    w = "Folder"
    c.num(f, "templateId", w, 0, MAX_ID, integer=True)
    c.num(f, "autoFlightSpeed", w, 1, 15)
    turn_global = None
    pitch_mode = None
    if template:
        c.enum(f, "templateType", w, TEMPLATE_TYPES)
        sys_param = c.get(f, "waylineCoordinateSysParam", w)
        if sys_param is not None:
            c.enum(sys_param, "coordinateMode", "waylineCoordinateSysParam", {"WGS84"})
            c.enum(sys_param, "heightMode", "waylineCoordinateSysParam", HEIGHT_MODES)
        payload = c.get(f, "payloadParam", w)
        if payload is not None:
            c.num(payload, "payloadPositionIndex", "payloadParam", 0, 7, integer=True)
            c.lenses(payload, "imageFormat", "payloadParam")
        turn_global = c.enum(f, "globalWaypointTurnMode", w, TURN_MODES)
        if turn_global in CURVED:
            c.flag(f, "globalUseStraightLine", w)
        pitch_mode = c.enum(f, "gimbalPitchMode", w, GIMBAL_PITCH_MODES)
        c.num(f, "globalHeight", w)
        _heading(c, f, "globalWaypointHeadingParam", w)
    else:
        c.num(f, "waylineId", w, 0, MAX_ID, integer=True)
        c.enum(f, "executeHeightMode", w, EXECUTE_HEIGHT_MODES)
    marks = f.findall(K + "Placemark")
    actions = _Actions(c, drone_enum, len(marks))
    points: list[tuple[float, float]] = []
    heights: list[float] = []
    for k, pm in enumerate(marks):
        where = f"Placemark {k}"
        ll = _point(c, pm, where)
        if ll is not None:
            points.append(ll)
        idx = c.num(pm, "index", where, 0, MAX_ID, integer=True)
        if idx is not None and int(idx) != k:
            c.fail(where, f"wpml:index {int(idx)}: not consecutive from 0")
        if template:
            if c.flag(pm, "useGlobalHeight", where) == "0":
                h = c.num(pm, "height", where)
                c.num(pm, "ellipsoidHeight", where)
                if h is not None:
                    heights.append(h)
            if c.flag(pm, "useGlobalSpeed", where) == "0":
                c.num(pm, "waypointSpeed", where, 1, 15)
            if c.flag(pm, "useGlobalHeadingParam", where) == "0":
                _heading(c, pm, "waypointHeadingParam", where)
            if c.flag(pm, "useGlobalTurnParam", where) == "0":
                _turn(c, pm, where)
            if pitch_mode == "usePointSetting":
                c.num(pm, "gimbalPitchAngle", where)
        else:
            h = c.num(pm, "executeHeight", where)
            if h is not None:
                heights.append(h)
            c.num(pm, "waypointSpeed", where, 1, 15)
            _heading(c, pm, "waypointHeadingParam", where)
            _turn(c, pm, where)
        actions.check(pm, k)
    actions.finish()
    return {"points": points, "heights": heights, "photos": actions.photos, "funcs": actions.funcs}


def _turn(c: _Check, pm: ET.Element, where: str) -> None:
    t = c.get(pm, "waypointTurnParam", where)
    if t is None:
        return
    mode = c.enum(t, "waypointTurnMode", "waypointTurnParam", TURN_MODES)
    straight = pm.find(W + "useStraightLine")
    if mode in CURVED:
        c.flag(pm, "useStraightLine", where)
    needs_damping = mode == "coordinateTurn" or (
        mode == "toPointAndPassWithContinuityCurvature"
        and straight is not None
        and (straight.text or "").strip() == "1"
    )
    if needs_damping:
        c.num(t, "waypointTurnDampingDist", "waypointTurnParam", positive=True)


def _document(c: _Check, data: bytes, *, template: bool) -> dict[str, object]:
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        c.fail("XML", str(exc))
        return {}
    if root.tag != K + "kml":
        c.fail("root", f"{root.tag} is not a KML 2.2 <kml>")
    if not re.search(rb'xmlns:wpml="http://www\.dji\.com/wpmz/1\.0\.\d"', data):
        c.fail("root", "the wpml namespace is not http://www.dji.com/wpmz/1.0.x")
    doc = root.find(K + "Document")
    if doc is None:
        c.fail("root", "no Document")
        return {}
    if template:
        for tag in ("createTime", "updateTime"):  # optional, but integers (ms) when present
            el = doc.find(W + tag)
            if el is not None and not (el.text or "").strip().isdigit():
                c.fail("Document", f"wpml:{tag} is not a Unix time in ms")
    drone_enum = _mission_config(c, doc)
    return _folder(c, doc, template=template, drone_enum=drone_enum)


def check_kmz(data: bytes) -> tuple[list[str], dict[str, dict[str, object]]]:
    """(problems, what was read per file) of a WPML ``.kmz``; no problems for a valid file."""
    problems: list[str] = []
    read: dict[str, dict[str, object]] = {}
    try:
        zf = zipfile.ZipFile(io.BytesIO(data))
    except zipfile.BadZipFile as exc:
        return [f"kmz: not a ZIP file: {exc}"], read
    names = set(zf.namelist())
    for name, template in (("wpmz/template.kml", True), ("wpmz/waylines.wpml", False)):
        if name not in names:
            problems.append(f"kmz: {name} is missing (names must be exactly wpmz/...)")
            continue
        c = _Check(name)
        read[name] = _document(c, zf.read(name), template=template)
        problems += c.problems
    if len(read) == 2:
        counts = [len(r.get("points", [])) for r in read.values()]  # type: ignore[arg-type]
        if counts[0] != counts[1]:
            problems.append(f"kmz: template has {counts[0]} points, waylines {counts[1]}")
    return problems, read
