"""Reading a mission back from its .plan: points, photo points and corners as the pipeline made them."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from lmpath.errors import ExportError
from lmpath.export import FlightMission, WaypointInfo, flight_mission, load_mission
from lmpath.mission import parse_plan
from lmpath.mission.items import MissionItem, parse_mission_items
from lmpath.pipeline import PlanOutcome
from tests.export.helpers import metres
from tests.scenes import field_plan


def test_points_and_photo_flags_match_the_route(
    field_run: tuple[Path, PlanOutcome], field_mission: FlightMission
) -> None:
    _, outcome = field_run
    route = outcome.route
    inner = route.path_is_waypoint[1:-1]
    assert len(field_mission.points_lonlat) == len(inner)
    np.testing.assert_array_equal(field_mission.is_photo, inner)
    assert (~inner).any(), "the field's no-fly zones should force routing corners"
    path = outcome.area.frame.to_wgs84(route.path_xy)[1:-1]
    assert (
        max(
            metres(tuple(a), tuple(b))
            for a, b in zip(path, field_mission.points_lonlat, strict=True)
        )
        < 0.01
    )
    assert np.all(field_mission.heights_m == 30.0)
    assert field_mission.speed_m_s == outcome.params.survey.speed_m_s
    dwell = outcome.params.planner.dwell_s
    np.testing.assert_array_equal(field_mission.hold_s, np.where(inner, dwell, 0.0))
    assert field_mission.unsupported == () and field_mission.gimbal_pitch_deg == -90.0


def test_p_and_lattice_index_come_from_waypoints_geojson(
    field_run: tuple[Path, PlanOutcome], field_mission: FlightMission
) -> None:
    _, outcome = field_run
    p, index = field_mission.point_info()
    photo = field_mission.is_photo
    np.testing.assert_array_equal(index[photo], outcome.route.order)
    np.testing.assert_allclose(p[photo], outcome.waypoints.p[outcome.route.order])
    assert np.all(index[~photo] == -1) and np.isnan(p[~photo]).all()


def test_without_waypoints_geojson_p_is_unknown(field_dir: Path, tmp_path: Path) -> None:
    (tmp_path / "mission.plan").write_text((field_dir / "mission.plan").read_text())
    mission = load_mission(tmp_path / "mission.plan")
    assert mission.waypoints is None
    p, index = mission.point_info()
    assert np.isnan(p).all() and (index == -1).all()
    explicit = load_mission(
        tmp_path / "mission.plan", waypoints_path=field_dir / "waypoints.geojson"
    )
    assert explicit.waypoints is not None


def test_a_plan_without_items_is_refused() -> None:
    plan = parse_plan(field_plan())
    with pytest.raises(ExportError, match="no mission items"):
        flight_mission(plan, ())


def test_commands_the_points_cannot_express_are_named(shared_dir: Path) -> None:
    path = shared_dir / "plans" / "qgc_ArduPilotSITL-ArduCopter.plan"
    obj = json.loads(path.read_text())
    mission = flight_mission(parse_plan(obj), parse_mission_items(obj))
    text = "; ".join(mission.unsupported)
    for cmd in (201, 19, 82, 21):  # ROI, loiter, spline waypoint, land
        assert f"MAV_CMD {cmd} " in text
    with pytest.raises(ExportError, match=r"DJI WPML cannot express this mission.*\.waypoints"):
        mission.require_points("DJI WPML")


def test_heights_convert_from_amsl_and_terrain_frames_are_refused() -> None:
    plan = dataclasses.replace(parse_plan(field_plan()), home_alt_m=400.0)
    amsl = MissionItem(16, 0, (0, 0, 0, 0, 47.0, 8.0, 450.0))
    terrain = MissionItem(16, 10, (0, 0, 0, 0, 47.0, 8.0, 30.0))
    m = flight_mission(plan, (amsl,))
    assert m.heights_m.tolist() == [50.0] and m.unsupported == ()
    m = flight_mission(plan, (amsl, terrain))
    assert "MAV_FRAME 10" in m.unsupported[0]


def test_distance_trigger_marks_every_point() -> None:
    plan = parse_plan(field_plan())
    items = (
        MissionItem(206, 2, (25.0, 0, 1, 0, 0, 0, 0)),
        MissionItem(16, 3, (0, 0, 0, 0, 47.0, 8.0, 30.0)),
        MissionItem(16, 3, (0, 0, 0, 0, 47.001, 8.0, 30.0)),
        MissionItem(206, 2, (0.0, 0, 0, 0, 0, 0, 0)),
        MissionItem(16, 3, (0, 0, 0, 0, 47.002, 8.0, 30.0)),
    )
    m = flight_mission(plan, items)
    assert m.trigger_distance_m == 25.0
    assert m.is_photo.tolist() == [True, True, False]


def test_waypoint_info_rejects_foreign_geojson() -> None:
    with pytest.raises(ExportError, match="FeatureCollection"):
        WaypointInfo.from_geojson({"type": "Feature"})
    bad = {"features": [{"geometry": {"coordinates": [8, 47]}, "properties": {}}]}
    with pytest.raises(ExportError, match=r"features\[0\]"):
        WaypointInfo.from_geojson(bad)


def test_a_mission_without_waypoints_is_refused_by_the_redrawing_formats() -> None:
    plan = parse_plan(field_plan())
    items = (MissionItem(22, 3, (0, 0, 0, 0, 47.0, 8.0, 30.0)), MissionItem(20, 2, (0,) * 7))
    m = flight_mission(plan, items)
    with pytest.raises(ExportError, match="KML: the mission has no waypoints"):
        m.require_points("KML")


def test_several_trigger_distances_are_named() -> None:
    plan = parse_plan(field_plan())
    items = (
        MissionItem(206, 2, (25.0, 0, 1, 0, 0, 0, 0)),
        MissionItem(16, 3, (0, 0, 0, 0, 47.0, 8.0, 30.0)),
        MissionItem(206, 2, (10.0, 0, 1, 0, 0, 0, 0)),
        MissionItem(16, 3, (0, 0, 0, 0, 47.001, 8.0, 30.0)),
    )
    assert (
        "several camera trigger distances [10.0, 25.0]"
        in flight_mission(plan, items).unsupported[0]
    )
