"""The demo's OSM XML writer, read back by osmium (libosmium's own parser)."""

from __future__ import annotations

from pathlib import Path

import pytest
from shapely.geometry import LineString, MultiPolygon, Point, Polygon, box

from lmpath.demo.osm_writer import osm_xml, write_osm
from lmpath.errors import LmpathError

osmium = pytest.importorskip("osmium", reason="osmium (pyosmium) reads the file back")


def _features() -> list:
    lot = box(13.0, 52.0, 13.001, 52.001)
    court = Polygon(
        box(13.002, 52.0, 13.004, 52.002).exterior.coords,
        [box(13.0025, 52.0005, 13.0035, 52.0015).exterior.coords],
    )
    return [
        (lot, {"amenity": "parking"}),
        (court, {"building": "yes"}),
        (
            MultiPolygon([box(13.01, 52.0, 13.011, 52.001), box(13.012, 52.0, 13.013, 52.001)]),
            {"natural": "water"},
        ),
        (
            LineString([(13.0, 52.0), (13.002, 52.0), (13.002, 52.003)]),
            {"highway": "residential", "name": 'A & "B" <street>'},
        ),
        (Point(13.0005, 52.0005), {"amenity": "bench"}),
    ]


def test_osmium_reads_back_every_feature(tmp_path: Path) -> None:
    path = write_osm(tmp_path / "town.osm", _features())
    areas: dict[str, float] = {}
    lines, points = [], []

    class Handler(osmium.SimpleHandler):  # type: ignore[misc]
        def area(self, a: object) -> None:
            tags = dict(a.tags)  # type: ignore[attr-defined]
            key = next(iter(tags))
            outers = sum(1 for _ in a.outer_rings())  # type: ignore[attr-defined]
            areas[f"{key}={tags[key]}"] = outers

        def way(self, w: object) -> None:
            if "highway" in w.tags:  # type: ignore[attr-defined]
                lines.append((w.tags["name"], len(w.nodes)))  # type: ignore[attr-defined]

        def node(self, n: object) -> None:
            if "amenity" in n.tags:  # type: ignore[attr-defined]
                points.append((round(n.location.lon, 6), round(n.location.lat, 6)))  # type: ignore[attr-defined]

    Handler().apply_file(str(path), locations=True)
    assert areas == {"amenity=parking": 1, "building=yes": 1, "natural=water": 2}
    assert lines == [('A & "B" <street>', 3)]
    assert points == [(13.0005, 52.0005)]


def test_empty_geometries_are_skipped_and_bad_types_refused() -> None:
    assert "<node" not in osm_xml([(Point(), {"amenity": "bench"})])
    from shapely.geometry import GeometryCollection

    with pytest.raises(LmpathError, match="GeometryCollection"):
        osm_xml([(GeometryCollection([Point(0, 0), Point(1, 1)]), {"x": "y"})])
