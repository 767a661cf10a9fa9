"""Read a QGroundControl ``.plan`` file into a :class:`~lmpath.mission.model.PlanFile`.

What is read (QGC's own format: ``PlanMasterController``, ``GeoFenceController``,
``QGCFencePolygon``, ``QGCFenceCircle``, ``RallyPointController`` in mavlink/qgroundcontrol):

- top level ``fileType`` must be ``"Plan"``; ``version`` 1 (another version is read with a warning);
- ``mission``: ``plannedHomePosition`` ``[lat, lon, alt]`` (the launch point), ``firmwareType``,
  ``vehicleType``, ``cruiseSpeed``, ``hoverSpeed``; the ``items`` list may be empty and is not
  interpreted (lmpath writes a new one);
- ``geoFence`` version 2: ``polygons`` ``[{"polygon": [[lat, lon], ...], "inclusion": bool}]``,
  ``circles`` ``[{"circle": {"center": [lat, lon], "radius": m}, "inclusion": bool}]`` and an
  optional ``breachReturn`` ``[lat, lon, alt]``; ``inclusion`` true is the searchable area, false a
  no-fly zone. geoFence version 1 (QGC 3.2: one ``polygon`` list, the vehicle's inclusion fence) is
  read as one inclusion polygon, with a warning, although QGC itself now ignores version 1 fences.
  A missing ``geoFence`` means no zones;
- ``rallyPoints`` version 1 or 2 (``points`` of ``[lat, lon, alt]``) are checked and copied through.

QGC stores ``[lat, lon]``; a :class:`PlanFile` holds ``(lon, lat)``. Every problem is a
:class:`~lmpath.errors.PlanFileError` that names the file and the JSON location at fault. Geometry
checks that need a metric frame (self-intersection, launch outside the fence, ...) are made by
:func:`lmpath.geo.area.build_search_area`.

Examples
--------
>>> plan = parse_plan({
...     "fileType": "Plan", "version": 1,
...     "mission": {"plannedHomePosition": [47.0, 8.0, 400.0], "items": [], "version": 2},
...     "geoFence": {"version": 2, "circles": [], "polygons": [
...         {"inclusion": True, "polygon": [[47.0, 8.0], [47.0, 8.01], [47.01, 8.01]]}]},
... })
>>> plan.home_lonlat.tolist(), len(plan.inclusion_zones)
([8.0, 47.0], 1)
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from lmpath.errors import PlanFileError
from lmpath.mission.model import PlanFile, Zone

logger = logging.getLogger("lmpath")

PLAN_FILE_VERSION = 1
GEOFENCE_VERSION = 2


def read_plan(path: str | Path) -> PlanFile:
    """Read and check a QGroundControl ``.plan`` file.

    Parameters
    ----------
    path
        The ``.plan`` file (JSON).

    Returns
    -------
    PlanFile
        Its zones, home position and vehicle, with ``path`` set.

    Raises
    ------
    PlanFileError
        The file cannot be read, is not JSON, or is not a valid ``.plan`` (the message says where).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise PlanFileError("no such file", path=p) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PlanFileError(f"cannot read the file: {exc}", path=p) from exc
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PlanFileError(
            f"not a JSON file: {exc.msg} at line {exc.lineno}, column {exc.colno}", path=p
        ) from None
    plan = parse_plan(obj, source=str(p))
    return dataclasses.replace(plan, path=p)


def parse_plan(obj: object, *, source: str = "<plan>") -> PlanFile:
    """Check a decoded ``.plan`` JSON object and build a :class:`PlanFile`.

    Parameters
    ----------
    obj
        The result of ``json.load`` on a ``.plan`` file.
    source
        Name used in error messages (the file name).

    Raises
    ------
    PlanFileError
        Anything that is not a valid ``.plan``.
    """
    return _Reader(source).plan(obj)


class _Reader:
    """Checks one decoded plan; ``fail`` raises a PlanFileError naming the source and location."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, problem: str) -> NoReturn:
        raise PlanFileError(f"{where}: {problem}" if where else problem, path=self.source)

    # -- scalars -----------------------------------------------------------------------------

    def obj(self, value: object, where: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            self.fail(where, f"must be a JSON object, got {_kind(value)}")
        return value

    def array(self, value: object, where: str) -> list[Any]:
        if not isinstance(value, list):
            self.fail(where, f"must be a JSON array, got {_kind(value)}")
        return value

    def number(self, value: object, where: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.fail(where, f"must be a number, got {_kind(value)}")
        if not math.isfinite(value):
            self.fail(where, f"must be a finite number, got {value}")
        return float(value)

    def integer(self, value: object, where: str) -> int:
        v = self.number(value, where)
        if not v.is_integer():
            self.fail(where, f"must be an integer, got {value!r}")
        return int(v)

    def positive(self, value: object, where: str) -> float:
        v = self.number(value, where)
        if v <= 0:
            self.fail(where, f"must be positive, got {v}")
        return v

    def boolean(self, value: object, where: str) -> bool:
        if not isinstance(value, bool):
            self.fail(where, f"must be true or false, got {_kind(value)} {value!r}")
        return value

    def coordinate(
        self, value: object, where: str, *, altitude: bool
    ) -> tuple[float, float, float]:
        """``[lat, lon]`` or ``[lat, lon, alt]`` -> (lon, lat, alt); alt may be null (0)."""
        arr = self.array(value, where)
        sizes = (2, 3) if altitude else (2,)
        if len(arr) not in sizes:
            want = "[lat, lon] or [lat, lon, alt]" if altitude else "[lat, lon]"
            self.fail(where, f"must be {want}, got {len(arr)} values")
        lat = self.number(arr[0], f"{where} latitude")
        lon = self.number(arr[1], f"{where} longitude")
        if not -90.0 <= lat <= 90.0:
            self.fail(where, f"latitude {lat} is outside [-90, 90]")
        if not -180.0 <= lon <= 180.0:
            self.fail(where, f"longitude {lon} is outside [-180, 180]")
        alt = 0.0 if len(arr) < 3 or arr[2] is None else self.number(arr[2], f"{where} altitude")
        return lon, lat, alt

    def lonlat_array(self, value: list[Any], where: str) -> np.ndarray:
        pts = [self.coordinate(v, f"{where}[{i}]", altitude=False)[:2] for i, v in enumerate(value)]
        a = np.array(pts, dtype=np.float64).reshape(-1, 2)
        if len(a) > 1 and np.array_equal(a[0], a[-1]):
            a = a[:-1]  # a closed ring: QGC does not repeat the first vertex
        if len(a) < 3:
            self.fail(where, f"a polygon needs at least 3 vertices, got {len(a)}")
        a.setflags(write=False)
        return a

    # -- sections ----------------------------------------------------------------------------

    def plan(self, obj: object) -> PlanFile:
        if not isinstance(obj, dict):
            self.fail("", f"the top level must be a JSON object (a QGC .plan), got {_kind(obj)}")
        file_type = obj.get("fileType")
        if file_type != "Plan":
            self.fail(
                "fileType",
                f"is {file_type!r}, expected 'Plan' (a QGroundControl plan file; "
                "save it from QGC's Plan view with File > Save)",
            )
        if "version" in obj and self.integer(obj["version"], "version") != PLAN_FILE_VERSION:
            logger.warning(
                "%s: plan file version %s, expected %d; reading it anyway",
                self.source,
                obj["version"],
                PLAN_FILE_VERSION,
            )
        if "mission" not in obj:
            self.fail("mission", "missing: the plan has no mission object (and so no home)")
        mission = self.obj(obj["mission"], "mission")
        if "items" in mission:
            self.array(mission["items"], "mission.items")  # not interpreted: lmpath writes anew
        home = self.home(mission)
        zones, breach, fence_raw = self.geofence(obj.get("geoFence"))
        return PlanFile(
            zones=zones,
            home_lonlat=np.array(home[:2]),
            home_alt_m=home[2],
            firmware_type=self.integer(mission.get("firmwareType", 12), "mission.firmwareType"),
            vehicle_type=self.integer(mission.get("vehicleType", 2), "mission.vehicleType"),
            cruise_speed=self.positive(mission.get("cruiseSpeed", 15.0), "mission.cruiseSpeed"),
            hover_speed=self.positive(mission.get("hoverSpeed", 5.0), "mission.hoverSpeed"),
            geofence_raw=fence_raw,
            rally_raw=self.rally(obj.get("rallyPoints")),
            breach_return_lonlat=breach,
        )

    def home(self, mission: dict[str, Any]) -> tuple[float, float, float]:
        if mission.get("plannedHomePosition") is None:
            self.fail(
                "mission.plannedHomePosition",
                "missing: the launch point is unknown (set the vehicle's home in QGC's Plan view)",
            )
        return self.coordinate(
            mission["plannedHomePosition"], "mission.plannedHomePosition", altitude=True
        )

    def geofence(self, value: object) -> tuple[tuple[Zone, ...], np.ndarray | None, dict[str, Any]]:
        if value is None:
            return (), None, {}
        fence = self.obj(value, "geoFence")
        version = self.integer(fence.get("version", 1), "geoFence.version")
        breach = None
        if fence.get("breachReturn") is not None:
            lon, lat, _ = self.coordinate(
                fence["breachReturn"], "geoFence.breachReturn", altitude=True
            )
            breach = np.array([lon, lat])
        if version == 1:
            return self.geofence_v1(fence), breach, fence
        if version != GEOFENCE_VERSION:
            self.fail("geoFence.version", f"is {version}; lmpath reads geoFence versions 1 and 2")
        zones: list[Zone] = []
        polygons = self.array(fence.get("polygons", []), "geoFence.polygons")
        for i, item in enumerate(polygons):
            where = f"geoFence.polygons[{i}]"
            poly = self.obj(item, where)
            if "polygon" not in poly:
                self.fail(where, "has no 'polygon' vertex list")
            verts = self.array(poly["polygon"], f"{where}.polygon")
            ring = self.lonlat_array(verts, f"{where}.polygon")
            zones.append(Zone(self.inclusion(poly, where), polygon_lonlat=ring))
        circles = self.array(fence.get("circles", []), "geoFence.circles")
        for i, item in enumerate(circles):
            zones.append(self.circle(item, f"geoFence.circles[{i}]"))
        return tuple(zones), breach, fence

    def geofence_v1(self, fence: dict[str, Any]) -> tuple[Zone, ...]:
        verts = self.array(fence.get("polygon", []), "geoFence.polygon")
        if not verts:
            return ()
        logger.warning(
            "%s: geoFence version 1 (QGC 3.2 format): its polygon is read as the inclusion "
            "fence; current QGC ignores version 1 fences, re-save the plan to upgrade it",
            self.source,
        )
        return (Zone(True, polygon_lonlat=self.lonlat_array(verts, "geoFence.polygon")),)

    def inclusion(self, zone: dict[str, Any], where: str) -> bool:
        if "inclusion" not in zone:
            self.fail(where, "has no 'inclusion' flag: is it a searchable area or a no-fly zone?")
        return self.boolean(zone["inclusion"], f"{where}.inclusion")

    def circle(self, item: object, where: str) -> Zone:
        zone = self.obj(item, where)
        circle = self.obj(zone.get("circle"), f"{where}.circle")
        if "center" not in circle or "radius" not in circle:
            self.fail(f"{where}.circle", "needs 'center' [lat, lon] and 'radius' (metres)")
        lon, lat, _ = self.coordinate(circle["center"], f"{where}.circle.center", altitude=False)
        radius = self.number(circle["radius"], f"{where}.circle.radius")
        if radius <= 0:
            self.fail(f"{where}.circle.radius", f"must be positive (metres), got {radius}")
        center = np.array([lon, lat])
        center.setflags(write=False)
        return Zone(self.inclusion(zone, where), center_lonlat=center, radius_m=radius)

    def rally(self, value: object) -> dict[str, Any]:
        if value is None:
            return {"points": [], "version": 2}
        rally = self.obj(value, "rallyPoints")
        points = self.array(rally.get("points", []), "rallyPoints.points")
        for i, pt in enumerate(points):
            self.coordinate(pt, f"rallyPoints.points[{i}]", altitude=True)
        return rally


def _kind(value: object) -> str:
    """The JSON name of a decoded value's type, for error messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__
