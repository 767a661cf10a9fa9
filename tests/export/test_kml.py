"""KML read back by fastkml: fence, no-fly zones, route and waypoints with p and visit order."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from lmpath.export import FlightMission, load_mission, render
from lmpath.export.kml import zone_ring
from lmpath.mission.model import Zone
from tests.export.helpers import metres, plan_waypoints

kml = pytest.importorskip("fastkml.kml", reason="fastkml is a [test] dependency")


def _folders(data: bytes) -> dict[str, Any]:
    doc = kml.KML.from_string(data).features[0]
    return {f.name: f for f in doc.features}


def _data(placemark: Any) -> dict[str, str]:
    return {d.name: d.value for d in placemark.extended_data.elements}


def test_fastkml_reads_every_layer(
    field_mission: FlightMission, plan_items: list[dict[str, object]]
) -> None:
    folders = _folders(render(field_mission, "kml"))
    assert list(folders) == [
        "Search area",
        "No-fly zones",
        "Route",
        "Waypoints",
        "Unvisited waypoints",
    ]
    assert len(folders["Search area"].features) == 1
    assert len(folders["No-fly zones"].features) == 2  # the square and the circle
    expected = plan_waypoints(plan_items)
    marks = folders["Waypoints"].features
    assert len(marks) == len(expected)
    for k, (pm, (lon, lat, alt)) in enumerate(zip(marks, expected, strict=True)):
        (got,) = pm.geometry.coords
        assert metres(got[:2], (lon, lat)) < 0.1  # round trip, same order as mission.plan
        d = _data(pm)
        assert d["visit"] == str(k + 1) and float(d["height_m"]) == alt
        assert d["photo"] == ("1" if field_mission.is_photo[k] else "0")
    route = folders["Route"].features[0].geometry.coords
    assert len(route) == len(expected) + 2
    assert metres(route[0][:2], tuple(field_mission.home_lonlat)) < 0.1


def test_p_and_lattice_index_in_extended_data(field_mission: FlightMission) -> None:
    folders = _folders(render(field_mission, "kml"))
    info = field_mission.waypoints
    assert info is not None
    seen = set()
    for k, pm in enumerate(folders["Waypoints"].features):
        d = _data(pm)
        if not field_mission.is_photo[k]:
            assert "p" not in d  # routing corners have no cell
            continue
        j = int(d["waypoint"])
        assert float(d["p"]) == pytest.approx(info.p[j], rel=1e-7)
        assert info.visit[j] == len(seen)  # visit order agrees with waypoints.geojson
        seen.add(j)
    skipped = {int(_data(pm)["waypoint"]) for pm in folders["Unvisited waypoints"].features}
    assert skipped == set(np.flatnonzero(info.visit < 0).tolist())
    assert seen.isdisjoint(skipped) and len(seen) + len(skipped) == len(info.p)


def test_without_waypoints_the_kml_says_p_is_unknown(field_dir: Path, tmp_path: Path) -> None:
    (tmp_path / "mission.plan").write_text((field_dir / "mission.plan").read_text())
    data = render(load_mission(tmp_path / "mission.plan"), "kml")
    doc = kml.KML.from_string(data).features[0]
    assert "probabilities (p) are not known" in doc.description
    folders = {f.name: f for f in doc.features}
    assert "Unvisited waypoints" not in folders
    assert all("p" not in _data(pm) for pm in folders["Waypoints"].features)


def test_circle_zone_ring_keeps_its_radius() -> None:
    zone = Zone(False, center_lonlat=np.array([8.5, 47.4]), radius_m=20.0)
    ring = zone_ring(zone)
    assert np.array_equal(ring[0], ring[-1]) and len(ring) == 73
    d = [metres(tuple(p), (8.5, 47.4)) for p in ring]
    assert min(d) == pytest.approx(20.0, rel=1e-3) and max(d) == pytest.approx(20.0, rel=1e-3)
