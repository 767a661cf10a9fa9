"""GeoJSON export: the route and the waypoints in .plan order, with p where known."""

from __future__ import annotations

import json

import numpy as np

from lmpath.export import FlightMission, render
from tests.export.helpers import metres, plan_waypoints


def test_route_and_points_round_trip(
    field_mission: FlightMission, plan_items: list[dict[str, object]]
) -> None:
    obj = json.loads(render(field_mission, "geojson"))
    route, *points = obj["features"]
    assert route["geometry"]["type"] == "LineString" and route["properties"]["kind"] == "route"
    expected = plan_waypoints(plan_items)
    assert (
        len(points) == len(expected) and len(route["geometry"]["coordinates"]) == len(expected) + 2
    )
    for k, (f, (lon, lat, alt)) in enumerate(zip(points, expected, strict=True)):
        assert metres(tuple(f["geometry"]["coordinates"]), (lon, lat)) < 0.1
        props = f["properties"]
        assert props["visit"] == k and props["height_m"] == alt
        assert props["photo"] == bool(field_mission.is_photo[k])
        assert (props["p"] is None) == (not field_mission.is_photo[k])
    info = field_mission.waypoints
    assert info is not None
    ps = [f["properties"]["p"] for f in points if f["properties"]["p"] is not None]
    idx = [f["properties"]["index"] for f in points if f["properties"]["index"] is not None]
    np.testing.assert_allclose(ps, info.p[idx])
