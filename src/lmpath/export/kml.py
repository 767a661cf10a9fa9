"""KML 2.2 for Google Earth: the fence, the no-fly zones, the route and the waypoints.

One ``Document`` with four folders:

- ``Search area`` and ``No-fly zones``: one ``Polygon`` per fence zone (a circle is drawn as a
  72-gon; the ``.plan`` keeps the exact circle).
- ``Route``: one ``LineString`` from the launch point through every waypoint and back, heights
  above the launch point written as ``relativeToGround`` (Google Earth has no "above take-off").
- ``Waypoints``: one ``Point`` per mission waypoint in flight order, named by its visit number,
  with ``ExtendedData``: ``visit`` (1, 2, ...), ``photo`` (1 at search points, 0 at routing
  corners), ``height_m``, and, when the lattice is known (``waypoints.geojson`` or the run),
  ``p`` (the cell's probability) and ``waypoint`` (the lattice index). Without it ``p`` is left
  out and the document's description says so.
- ``Unvisited waypoints`` (when the lattice is known): the waypoints the route skips, with ``p``.
"""

from __future__ import annotations

import math
from xml.etree import ElementTree as ET

import numpy as np

from lmpath.export.base import EXPORTERS, ExportOptions
from lmpath.export.model import FlightMission
from lmpath.mission.model import Zone

KML_NS = "http://www.opengis.net/kml/2.2"
_CIRCLE_VERTICES = 72
_EARTH_M = 6_371_008.8

ET.register_namespace("", KML_NS)


def _k(parent: ET.Element, tag: str, text: str | None = None) -> ET.Element:
    el = ET.SubElement(parent, f"{{{KML_NS}}}{tag}")
    if text is not None:
        el.text = text
    return el


def _coords(lonlat: np.ndarray, heights: np.ndarray | None = None) -> str:
    if heights is None:
        return " ".join(f"{lon:.9f},{lat:.9f}" for lon, lat in lonlat)
    return " ".join(
        f"{lon:.9f},{lat:.9f},{h:.3f}" for (lon, lat), h in zip(lonlat, heights, strict=True)
    )


def zone_ring(zone: Zone) -> np.ndarray:
    """(n, 2) closed lon/lat ring of a fence zone (circles as a 72-gon)."""
    if zone.polygon_lonlat is not None:
        ring = np.asarray(zone.polygon_lonlat, float)
    else:
        assert zone.center_lonlat is not None and zone.radius_m is not None
        lon0, lat0 = (float(v) for v in zone.center_lonlat)
        a = np.linspace(0.0, 2 * math.pi, _CIRCLE_VERTICES, endpoint=False)
        dlat = np.degrees(zone.radius_m * np.cos(a) / _EARTH_M)
        dlon = np.degrees(zone.radius_m * np.sin(a) / (_EARTH_M * math.cos(math.radians(lat0))))
        ring = np.column_stack([lon0 + dlon, lat0 + dlat])
    return np.vstack([ring, ring[:1]])


def _zones(doc: ET.Element, title: str, zones: tuple[Zone, ...], colour: str) -> None:
    folder = _k(doc, "Folder")
    _k(folder, "name", title)
    for i, z in enumerate(zones, start=1):
        pm = _k(folder, "Placemark")
        _k(pm, "name", f"{title} {i}")
        style = _k(_k(pm, "Style"), "PolyStyle")
        _k(style, "color", colour)
        poly = _k(pm, "Polygon")
        ring = _k(_k(poly, "outerBoundaryIs"), "LinearRing")
        _k(ring, "coordinates", _coords(zone_ring(z)))


def _data(pm: ET.Element, values: dict[str, str]) -> None:
    ext = _k(pm, "ExtendedData")
    for key, value in values.items():
        d = _k(ext, "Data")
        d.set("name", key)
        _k(d, "value", value)


def _point(folder: ET.Element, name: str, lonlat: np.ndarray, data: dict[str, str]) -> None:
    pm = _k(folder, "Placemark")
    _k(pm, "name", name)
    _data(pm, data)
    _k(_k(pm, "Point"), "coordinates", _coords(lonlat[None, :]))


def kml_document(mission: FlightMission) -> ET.Element:
    """The KML element tree of ``mission`` (see the module docstring)."""
    mission.require_points("KML")
    root = ET.Element(f"{{{KML_NS}}}kml")
    doc = _k(root, "Document")
    _k(doc, "name", mission.name)
    p, index = mission.point_info()
    known = mission.waypoints is not None
    _k(
        doc,
        "description",
        (
            f"{len(mission.points_lonlat)} waypoints, {int(mission.is_photo.sum())} photo points; "
            + (
                "p: probability of each waypoint's cell"
                if known
                else "no waypoints.geojson was given: probabilities (p) are not known"
            )
        ),
    )
    _zones(doc, "Search area", tuple(z for z in mission.zones if z.inclusion), "4000ff00")
    _zones(doc, "No-fly zones", tuple(z for z in mission.zones if not z.inclusion), "800000ff")
    route = _k(doc, "Folder")
    _k(route, "name", "Route")
    pm = _k(route, "Placemark")
    _k(pm, "name", "Route")
    line = _k(pm, "LineString")
    _k(line, "altitudeMode", "relativeToGround")
    home = mission.home_lonlat[None, :]
    path = np.vstack([home, mission.points_lonlat, home])
    heights = np.concatenate([[0.0], mission.heights_m, [0.0]])
    _k(line, "coordinates", _coords(path, heights))
    wps = _k(doc, "Folder")
    _k(wps, "name", "Waypoints")
    for k, ll in enumerate(mission.points_lonlat):
        data = {
            "visit": str(k + 1),
            "photo": "1" if mission.is_photo[k] else "0",
            "height_m": f"{mission.heights_m[k]:.3f}",
        }
        if known and index[k] >= 0:
            data["p"] = f"{p[k]:.8g}"
            data["waypoint"] = str(int(index[k]))
        _point(wps, str(k + 1), ll, data)
    if mission.waypoints is not None:
        skipped = _k(doc, "Folder")
        _k(skipped, "name", "Unvisited waypoints")
        info = mission.waypoints
        flown = set(int(i) for i in index if i >= 0)
        for j in range(len(info.lonlat)):
            if j not in flown:
                data = {"p": f"{info.p[j]:.8g}", "waypoint": str(j)}
                _point(skipped, f"waypoint {j}", info.lonlat[j], data)
    return root


@EXPORTERS.register("kml")
class KmlExporter:
    """KML 2.2 (Google Earth): fence, no-fly zones, route and waypoints with ``p``."""

    name = "kml"
    suffix = ".kml"

    def render(self, mission: FlightMission, options: ExportOptions) -> bytes:
        """The UTF-8 KML document."""
        root = kml_document(mission)
        ET.indent(root)
        return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"
