"""The demo town's own map: its blueprint as OpenStreetMap features with real tags.

What the town draws is what its map says, as a mapper would tag it: streets as ``highway`` ways
(``residential``, ``secondary`` with four lanes) with ``lanes`` and ``width``; paved PARKING
surfaces as ``amenity=parking``, those holding a driveway spot as ``highway=service`` +
``service=driveway`` areas; garden pools ``leisure=swimming_pool``, other water ``natural=water``;
bare ground ``landuse=construction``; grass surfaces (sports fields) ``leisure=pitch``; roofs
``building`` (round ones ``man_made=storage_tank``); tree crowns ``natural=tree`` nodes. Geometry
is converted from town metres to lon/lat; the map is written by :func:`lmpath.demo.osm_writer.write_osm`.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry

from lmpath.demo.blueprint import Blueprint
from lmpath.demo.osm_writer import Feature
from lmpath.geo.frame import LocalFrame
from lmpath.vocabulary import SurfaceClass


def _surface_tags(geom: BaseGeometry, cls: SurfaceClass, bp: Blueprint) -> dict[str, str] | None:
    if cls == SurfaceClass.PARKING:
        spots = [Point(x, y) for x, y, _ in bp.driveways]
        if any(geom.intersects(s) for s in spots):
            return {"highway": "service", "service": "driveway", "area": "yes"}
        return {"amenity": "parking", "parking": "surface"}
    if cls == SurfaceClass.WATER:
        if any(geom.equals(p) for p in bp.pools):
            return {"leisure": "swimming_pool"}
        return {"natural": "water"}
    if cls == SurfaceClass.BARE:
        return {"landuse": "construction"}
    if cls == SurfaceClass.GRASS:
        return {"leisure": "pitch"}
    return None


def town_map(bp: Blueprint, frame: LocalFrame, origin: tuple[float, float]) -> list[Feature]:
    """The blueprint's features in lon/lat with their OSM tags (see the module docstring)."""
    ox, oy = origin

    def ll(g: BaseGeometry) -> BaseGeometry:
        return shapely.transform(g, lambda xy: frame.to_wgs84(xy + np.array([ox, oy])))

    out: list[Feature] = []
    for geom, cls in bp.surfaces:
        tags = _surface_tags(geom, cls, bp)
        if tags is not None and not geom.is_empty:
            out.append((ll(shapely.make_valid(geom)), tags))
    for road in bp.roads:
        tags = {
            "highway": "secondary" if road.lanes >= 4 else "residential",
            "lanes": str(road.lanes),
            "width": f"{road.width:g}",
        }
        out.append((ll(road.centre), tags))
    for roof in bp.roofs:
        tags = {"building": "yes"}
        if roof.kind == "round":
            tags = {"building": "yes", "man_made": "storage_tank"}
        out.append((ll(roof.footprint()), tags))
    for x, y, _r in bp.trees:
        out.append((ll(Point(x, y)), {"natural": "tree"}))
    return [(g, t) for g, t in out if g.geom_type in _WRITABLE]


_WRITABLE = ("Point", "LineString", "MultiLineString", "Polygon", "MultiPolygon")
