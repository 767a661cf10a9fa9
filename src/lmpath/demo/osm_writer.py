"""Write map features as an OpenStreetMap XML file (``.osm``, API 0.6), for the demo scenes' maps.

Each feature is a shapely geometry in WGS84 (lon, lat) with its OSM tags:

- a ``Point`` becomes a tagged node;
- a ``LineString`` a tagged way (a ``MultiLineString`` one way per part, each with the tags);
- a ``Polygon`` without holes a closed tagged way; a ``Polygon`` with holes or a ``MultiPolygon`` a
  ``type=multipolygon`` relation (the tags on the relation) over untagged outer and inner ways.

Ids are positive and consecutive (nodes, ways and relations each from 1); vertices shared by
features are not merged (the demo maps need no topology). Readers such as osmium and pyrosm
build the polygons back from the closed ways and multipolygon relations.

Examples
--------
>>> from shapely.geometry import LineString, Point, box
>>> text = osm_xml([(box(13.0, 52.0, 13.001, 52.001), {"amenity": "parking"}),
...                 (LineString([(13.0, 52.0), (13.002, 52.0)]), {"highway": "residential"}),
...                 (Point(13.0005, 52.0005), {"amenity": "bench"})])
>>> text.count("<node "), text.count("<way "), text.count("<relation ")
(7, 2, 0)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
from shapely.geometry import LinearRing, LineString, MultiLineString, MultiPolygon, Point, Polygon
from shapely.geometry.base import BaseGeometry

from lmpath import __version__
from lmpath.atomic import write_text
from lmpath.errors import LmpathError

Feature = tuple[BaseGeometry, Mapping[str, str]]


class _Doc:
    """Accumulates nodes, ways and relations with consecutive ids."""

    def __init__(self) -> None:
        self.nodes: list[str] = []
        self.ways: list[str] = []
        self.relations: list[str] = []

    @staticmethod
    def _tags(tags: Mapping[str, str]) -> str:
        return "".join(
            f"\n    <tag k={quoteattr(str(k))} v={quoteattr(str(v))}/>" for k, v in tags.items()
        )

    def node(self, lon: float, lat: float, tags: Mapping[str, str] | None = None) -> int:
        nid = len(self.nodes) + 1
        body = self._tags(tags or {})
        attrs = f'id="{nid}" version="1" visible="true" lat="{lat:.8f}" lon="{lon:.8f}"'
        self.nodes.append(f"  <node {attrs}>{body}\n  </node>" if body else f"  <node {attrs}/>")
        return nid

    def way(
        self, coords: np.ndarray, tags: Mapping[str, str] | None = None, *, closed: bool
    ) -> int:
        pts = np.asarray(coords, dtype=np.float64)[:, :2]
        if closed and len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
            pts = pts[:-1]
        ids = [self.node(float(x), float(y)) for x, y in pts]
        if closed:
            ids.append(ids[0])
        wid = len(self.ways) + 1
        refs = "".join(f'\n    <nd ref="{i}"/>' for i in ids)
        self.ways.append(
            f'  <way id="{wid}" version="1" visible="true">{refs}{self._tags(tags or {})}\n  </way>'
        )
        return wid

    def relation(self, members: list[tuple[int, str]], tags: Mapping[str, str]) -> int:
        rid = len(self.relations) + 1
        body = "".join(f'\n    <member type="way" ref="{w}" role="{role}"/>' for w, role in members)
        all_tags = {"type": "multipolygon", **tags}
        self.relations.append(
            f'  <relation id="{rid}" version="1" visible="true">{body}{self._tags(all_tags)}\n  </relation>'
        )
        return rid

    def text(self) -> str:
        head = f'<?xml version="1.0" encoding="UTF-8"?>\n<osm version="0.6" generator="lmpath {__version__}">'
        return "\n".join([head, *self.nodes, *self.ways, *self.relations, "</osm>"]) + "\n"


def _ring(ring: LinearRing) -> np.ndarray:
    return np.asarray(ring.coords)


def _add(doc: _Doc, geom: BaseGeometry, tags: Mapping[str, str]) -> None:
    if isinstance(geom, Point):
        doc.node(geom.x, geom.y, tags)
    elif isinstance(geom, LineString):
        doc.way(np.asarray(geom.coords), tags, closed=False)
    elif isinstance(geom, MultiLineString):
        for part in geom.geoms:
            doc.way(np.asarray(part.coords), tags, closed=False)
    elif isinstance(geom, Polygon) and not geom.interiors:
        doc.way(_ring(geom.exterior), tags, closed=True)
    elif isinstance(geom, Polygon | MultiPolygon):
        polys = [geom] if isinstance(geom, Polygon) else list(geom.geoms)
        members: list[tuple[int, str]] = []
        for poly in polys:
            members.append((doc.way(_ring(poly.exterior), closed=True), "outer"))
            members += [(doc.way(_ring(r), closed=True), "inner") for r in poly.interiors]
        doc.relation(members, tags)
    else:
        raise LmpathError(f"cannot write a {geom.geom_type} as OSM data")


def osm_xml(features: Iterable[Feature]) -> str:
    """The OSM XML text of ``features`` (geometries in lon/lat with their tags)."""
    doc = _Doc()
    for geom, tags in features:
        if not geom.is_empty:
            _add(doc, geom, tags)
    return doc.text()


def write_osm(path: str | Path, features: Iterable[Feature]) -> Path:
    """Write ``features`` to ``path`` as OSM XML (atomically); returns the path."""
    return write_text(path, osm_xml(features))
