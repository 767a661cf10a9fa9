from __future__ import annotations

import json
import logging
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lmpath.errors import ConfigError, PlanFileError
from lmpath.mission import PlanFile, Trigger, build_mission, parse_plan, read_plan, write_plan

from .conftest import HOME

HOME_LONLAT = np.array([HOME[1], HOME[0]])
# launch, search wp, corner, search wp, search wp, launch
PATH = np.array(
    [
        HOME_LONLAT,
        [8.5460, 47.3975],
        [8.5470, 47.3977],
        [8.5475, 47.3980],
        [8.5485, 47.3986],
        HOME_LONLAT,
    ]
)
FLAGS = np.array([False, True, False, True, True, False])


@pytest.fixture
def plan(small_plan_obj: dict[str, Any]) -> PlanFile:
    return parse_plan(small_plan_obj)


def _items(mission: dict[str, Any]) -> list[dict[str, Any]]:
    items: list[dict[str, Any]] = mission["mission"]["items"]
    return items


def _commands(mission: dict[str, Any]) -> list[int]:
    return [item["command"] for item in _items(mission)]


def test_photo_mode_sequence(plan: PlanFile) -> None:
    m = build_mission(plan, PATH, FLAGS, altitude_m=40.0, speed_m_s=7.0, photo_dwell_s=2.0)
    assert _commands(m) == [22, 178, 205, 16, 2000, 16, 16, 2000, 16, 2000, 20]
    items = _items(m)
    waypoints = [it for it in items if it["command"] == 16]
    assert [w["params"][0] for w in waypoints] == [2.0, 0.0, 2.0, 2.0]  # corner holds 0
    for it in items:
        if it["command"] == 2000:
            assert it["params"] == [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]
    speed = items[1]
    assert speed["params"][:3] == [1.0, 7.0, -1.0]  # ground speed for a multirotor
    gimbal = items[2]
    assert gimbal["params"][0] == -90.0 and gimbal["params"][6] == 2


def test_distance_mode_sequence(plan: PlanFile) -> None:
    m = build_mission(
        plan, PATH, FLAGS, altitude_m=40.0, speed_m_s=7.0, trigger="distance", trigger_distance_m=18
    )
    assert _commands(m) == [22, 178, 205, 206, 16, 16, 16, 16, 206, 20]
    items = _items(m)
    assert items[3]["params"][:3] == [18.0, 0.0, 1.0]
    assert items[-2]["params"][0] == 0.0
    assert all(it["params"][0] == 0.0 for it in items if it["command"] == 16)


def test_item_form(plan: PlanFile) -> None:
    m = build_mission(plan, PATH, FLAGS, altitude_m=45.0, speed_m_s=8.0, trigger=Trigger.PHOTO)
    items = _items(m)
    assert [it["doJumpId"] for it in items] == list(range(1, len(items) + 1))
    for it in items:
        assert it["type"] == "SimpleItem" and it["autoContinue"] is True
        assert len(it["params"]) == 7
        if it["command"] in (16, 22):
            assert it["frame"] == 3 and it["AltitudeMode"] == 1 and it["Altitude"] == 45.0
            assert it["AMSLAltAboveTerrain"] is None
            assert it["params"][3] is None  # yaw NaN -> null
            assert it["params"][6] == 45.0
        else:
            assert it["frame"] == 2 and "Altitude" not in it
    wp = [it["params"][4:6] for it in items if it["command"] == 16]
    np.testing.assert_array_equal(np.array(wp), PATH[1:-1, ::-1])
    takeoff = items[0]
    assert takeoff["params"][4:6] == [HOME[0], HOME[1]]


def test_top_level_and_copied_sections(plan: PlanFile, small_plan_obj: dict[str, Any]) -> None:
    m = build_mission(plan, PATH, FLAGS, altitude_m=40.0, speed_m_s=6.0)
    assert m["version"] == 1 and m["fileType"] == "Plan" and m["groundStation"] == "QGroundControl"
    mission = m["mission"]
    assert mission["version"] == 2 and mission["globalPlanAltitudeMode"] == 1
    assert mission["plannedHomePosition"] == HOME
    assert (mission["firmwareType"], mission["vehicleType"]) == (12, 2)
    assert mission["hoverSpeed"] == 6.0 and mission["cruiseSpeed"] == 15
    assert m["geoFence"] == small_plan_obj["geoFence"]
    assert m["rallyPoints"] == small_plan_obj["rallyPoints"]
    m["geoFence"]["polygons"].clear()  # a deep copy: the plan is untouched
    assert len(plan.geofence_raw["polygons"]) == 2


def test_missing_geofence_gets_empty_v2(small_plan_obj: dict[str, Any]) -> None:
    del small_plan_obj["geoFence"]
    m = build_mission(parse_plan(small_plan_obj), PATH, FLAGS, altitude_m=30, speed_m_s=5)
    assert m["geoFence"] == {"circles": [], "polygons": [], "version": 2}


@pytest.mark.parametrize(
    ("vehicle_type", "first", "speed_type"),
    [(2, 22, 1.0), (13, 22, 1.0), (1, 22, 0.0), (20, 84, 0.0), (10, 178, 1.0)],
)
def test_vehicle_specific_items(
    small_plan_obj: dict[str, Any], vehicle_type: int, first: int, speed_type: float
) -> None:
    small_plan_obj["mission"]["vehicleType"] = vehicle_type
    m = build_mission(parse_plan(small_plan_obj), PATH, FLAGS, altitude_m=30, speed_m_s=12)
    items = _items(m)
    assert items[0]["command"] == first
    speed = next(it for it in items if it["command"] == 178)
    assert speed["params"][0] == speed_type
    assert m["mission"]["vehicleType"] == vehicle_type


def test_fixed_wing_takeoff_pitch_and_course(
    small_plan_obj: dict[str, Any], caplog: pytest.LogCaptureFixture
) -> None:
    small_plan_obj["mission"]["vehicleType"] = 1
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        m = build_mission(parse_plan(small_plan_obj), PATH, FLAGS, altitude_m=80, speed_m_s=16)
    assert "distance" in caplog.text  # photo mode on a plane is warned about
    takeoff = _items(m)[0]
    assert takeoff["params"][0] == 15.0
    assert takeoff["params"][4:6] == [PATH[1, 1], PATH[1, 0]]  # towards the first leg
    assert m["mission"]["cruiseSpeed"] == 16 and m["mission"]["hoverSpeed"] == 5


def test_numpy_scalars_are_accepted(plan: PlanFile) -> None:
    m = build_mission(
        plan, PATH.tolist(), FLAGS.tolist(), altitude_m=np.float32(40), speed_m_s=np.int64(6)
    )
    assert m["mission"]["hoverSpeed"] == 6.0 and type(m["mission"]["hoverSpeed"]) is float
    json.dumps(m, allow_nan=False)


def test_high_altitude_warns(plan: PlanFile, caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        build_mission(plan, PATH, FLAGS, altitude_m=150, speed_m_s=6)
    assert "150 m" in caplog.text


def test_ardupilot_keeps_firmware_and_takeoff(small_plan_obj: dict[str, Any]) -> None:
    small_plan_obj["mission"]["firmwareType"] = 3
    m = build_mission(parse_plan(small_plan_obj), PATH, FLAGS, altitude_m=30, speed_m_s=5)
    assert m["mission"]["firmwareType"] == 3 and _commands(m)[0] == 22


def test_launch_override_becomes_home(plan: PlanFile) -> None:
    launch = np.array([8.5470, 47.3974])
    path = PATH.copy()
    path[0] = path[-1] = launch
    m = build_mission(plan, path, FLAGS, altitude_m=30, speed_m_s=5)
    assert m["mission"]["plannedHomePosition"] == [47.3974, 8.5470, HOME[2]]
    assert _items(m)[0]["params"][4:6] == [47.3974, 8.5470]


def test_only_launch_gives_takeoff_and_return(plan: PlanFile) -> None:
    path = np.array([HOME_LONLAT, HOME_LONLAT])
    m = build_mission(plan, path, np.array([False, False]), altitude_m=30, speed_m_s=5)
    assert _commands(m) == [22, 178, 205, 20]


BAD_ARGS: dict[str, tuple[dict[str, Any], str]] = {
    "altitude 0": ({"altitude_m": 0.0}, "altitude_m"),
    "altitude NaN": ({"altitude_m": float("nan")}, "altitude_m"),
    "altitude string": ({"altitude_m": "40"}, "altitude_m"),
    "altitude bool": ({"altitude_m": True}, "altitude_m"),
    "path strings": ({"path_lonlat": [["a", "b"]] * 6}, "array of numbers"),
    "speed negative": ({"speed_m_s": -3.0}, "speed_m_s"),
    "dwell negative": ({"photo_dwell_s": -1.0}, "photo_dwell_s"),
    "trigger unknown": ({"trigger": "video"}, "'photo', 'distance'"),
    "distance without spacing": ({"trigger": "distance"}, "trigger_distance_m"),
    "distance spacing 0": ({"trigger": "distance", "trigger_distance_m": 0.0}, "trigger_distance"),
    "path 1-D": ({"path_lonlat": PATH[:, 0]}, "shape"),
    "path one vertex": ({"path_lonlat": PATH[:1], "is_waypoint": FLAGS[:1]}, "k >= 2"),
    "path NaN": ({"path_lonlat": np.where(FLAGS[:, None], np.nan, PATH)}, "NaN"),
    "path lat 97": ({"path_lonlat": PATH + np.array([0.0, 50.0])}, "out of range"),
    "path not closed": ({"path_lonlat": PATH[:-1], "is_waypoint": FLAGS[:-1]}, "end where"),
    "flags wrong length": ({"is_waypoint": FLAGS[:-1]}, "shape"),
    "flags not bool": ({"is_waypoint": FLAGS.astype(int)}, "bool"),
}


@pytest.mark.parametrize("case", sorted(BAD_ARGS))
def test_bad_arguments(case: str, plan: PlanFile) -> None:
    changes, fragment = BAD_ARGS[case]
    kwargs: dict[str, Any] = {
        "path_lonlat": PATH,
        "is_waypoint": FLAGS,
        "altitude_m": 40.0,
        "speed_m_s": 5.0,
        **changes,
    }
    with pytest.raises(ConfigError) as info:
        build_mission(plan, **kwargs)
    assert fragment in str(info.value)


def test_round_trip(tmp_path: Path, small_plan_file: Path) -> None:
    plan = read_plan(small_plan_file)
    m = build_mission(plan, PATH, FLAGS, altitude_m=40.0, speed_m_s=6.0)
    out = write_plan(tmp_path / "out" / "mission.plan", m, input_path=small_plan_file)
    assert out == tmp_path / "out" / "mission.plan"
    back = read_plan(out)
    assert json.loads(out.read_text()) == m
    np.testing.assert_array_equal(back.home_lonlat, plan.home_lonlat)
    assert back.home_alt_m == plan.home_alt_m
    assert (back.firmware_type, back.vehicle_type) == (plan.firmware_type, plan.vehicle_type)
    assert len(back.zones) == len(plan.zones)
    for a, b in zip(back.zones, plan.zones, strict=True):
        assert a.inclusion == b.inclusion and a.radius_m == b.radius_m
        for x, y in ((a.polygon_lonlat, b.polygon_lonlat), (a.center_lonlat, b.center_lonlat)):
            if x is None or y is None:
                assert x is None and y is None
            else:
                np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(back.breach_return_lonlat, plan.breach_return_lonlat)
    assert back.rally_raw == plan.rally_raw
    assert list(out.parent.iterdir()) == [out]  # no temporary file left behind


def test_round_trip_every_shared_plan(tmp_path: Path, shared_dir: Path) -> None:
    for f in sorted((shared_dir / "plans").glob("*.plan")):
        plan = read_plan(f)
        path = np.array([plan.home_lonlat, plan.home_lonlat + 1e-4, plan.home_lonlat])
        m = build_mission(plan, path, np.array([False, True, False]), altitude_m=30, speed_m_s=5)
        back = read_plan(write_plan(tmp_path / f.name, m, input_path=f))
        assert len(back.zones) == len(plan.zones), f.name
        written = json.loads((tmp_path / f.name).read_text())
        source = json.loads(f.read_text())
        assert written["geoFence"]["version"] == written["rallyPoints"]["version"] == 2
        if source["geoFence"]["version"] == 2:
            assert written["geoFence"] == source["geoFence"], f.name
        if source["rallyPoints"]["version"] == 2:
            assert written["rallyPoints"] == source["rallyPoints"], f.name
        else:
            assert written["rallyPoints"]["points"] == source["rallyPoints"]["points"], f.name


def test_geofence_v1_and_rally_v1_are_upgraded(small_plan_obj: dict[str, Any]) -> None:
    fence = small_plan_obj["geoFence"]
    v1_polygon = fence["polygons"][0]["polygon"]
    small_plan_obj["geoFence"] = {"polygon": v1_polygon, "breachReturn": fence["breachReturn"]}
    small_plan_obj["rallyPoints"]["version"] = 1
    plan = parse_plan(small_plan_obj)
    m = build_mission(plan, PATH, FLAGS, altitude_m=30, speed_m_s=5)
    assert m["geoFence"] == {
        "breachReturn": fence["breachReturn"],
        "circles": [],
        "polygons": [{"inclusion": True, "polygon": v1_polygon, "version": 1}],
        "version": 2,
    }
    assert m["rallyPoints"] == {"points": small_plan_obj["rallyPoints"]["points"], "version": 2}
    back = parse_plan(m)
    assert len(back.zones) == 1 and back.zones[0].inclusion


def test_refuses_to_overwrite_input(tmp_path: Path, small_plan_file: Path) -> None:
    m = build_mission(read_plan(small_plan_file), PATH, FLAGS, altitude_m=40, speed_m_s=5)
    before = small_plan_file.read_bytes()
    link = tmp_path / "link.plan"
    link.symlink_to(small_plan_file)
    hard = tmp_path / "hard.plan"
    os.link(small_plan_file, hard)
    relative = Path(os.path.relpath(small_plan_file, Path.cwd()))
    for target in (small_plan_file, link, hard, relative, tmp_path / "sub" / ".." / "field.plan"):
        if target.parent.name == "sub":
            (tmp_path / "sub").mkdir(exist_ok=True)
        with pytest.raises(PlanFileError, match="refusing to overwrite the input plan"):
            write_plan(target, m, input_path=small_plan_file)
    # Given the link as input, the real file is refused too.
    with pytest.raises(PlanFileError, match="refusing"):
        write_plan(small_plan_file, m, input_path=link)
    assert small_plan_file.read_bytes() == before


def test_refuses_invalid_mission_and_keeps_old_file(tmp_path: Path, plan: PlanFile) -> None:
    target = tmp_path / "mission.plan"
    target.write_text("old", encoding="utf-8")
    m = build_mission(plan, PATH, FLAGS, altitude_m=40, speed_m_s=5)
    m["fileType"] = "Mission"
    with pytest.raises(PlanFileError, match="fileType"):
        write_plan(target, m)
    m["fileType"] = "Plan"
    m["mission"]["cruiseSpeed"] = float("inf")
    with pytest.raises(PlanFileError, match="cruiseSpeed"):
        write_plan(target, m)
    m["mission"]["cruiseSpeed"] = 15
    m["mission"]["items"][0]["params"][0] = float("nan")  # not JSON
    with pytest.raises(PlanFileError, match="JSON"):
        write_plan(target, m)
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mission.plan"]


def test_unwritable_target_is_plan_file_error(tmp_path: Path, plan: PlanFile) -> None:
    m = build_mission(plan, PATH, FLAGS, altitude_m=40, speed_m_s=5)
    (tmp_path / "a_dir").mkdir()
    with pytest.raises(PlanFileError, match="cannot write"):
        write_plan(tmp_path / "a_dir", m)


@settings(max_examples=60, deadline=None)
@given(
    lon=st.floats(-179.0, 179.0),
    lat=st.floats(-84.0, 84.0),
    offsets=st.lists(
        st.tuples(st.floats(-0.01, 0.01), st.floats(-0.01, 0.01), st.booleans()),
        min_size=0,
        max_size=8,
    ),
)
def test_waypoints_survive_json_round_trip(
    lon: float, lat: float, offsets: list[tuple[float, float, bool]]
) -> None:
    home = np.array([lon, lat])
    plan = parse_plan({"fileType": "Plan", "mission": {"plannedHomePosition": [lat, lon, 10.0]}})
    inner = np.array([[lon + dx, lat + dy] for dx, dy, _ in offsets]).reshape(-1, 2)
    path = np.vstack([home, inner, home])
    flags = np.array([False, *(f for _, _, f in offsets), False])
    m = build_mission(plan, path, flags, altitude_m=35.0, speed_m_s=5.0)
    items = json.loads(json.dumps(m, allow_nan=False))["mission"]["items"]
    wps = np.array([it["params"][4:6] for it in items if it["command"] == 16]).reshape(-1, 2)
    np.testing.assert_array_equal(wps, inner[:, ::-1])
    assert sum(it["command"] == 2000 for it in items) == int(flags.sum())
    assert parse_plan(m).home_lonlat.tolist() == [lon, lat]


def test_many_items_warn(plan: PlanFile, caplog: pytest.LogCaptureFixture) -> None:
    inner = HOME_LONLAT + np.column_stack([np.linspace(1e-4, 1e-3, 400), np.zeros(400)])
    path = np.vstack([HOME_LONLAT, inner, HOME_LONLAT])
    flags = np.array([False, *([True] * 400), False])
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        m = build_mission(plan, path, flags, altitude_m=30, speed_m_s=5)
    assert len(_items(m)) == 804
    assert "804 items" in caplog.text
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        build_mission(
            plan, path, flags, altitude_m=30, speed_m_s=5, trigger="distance", trigger_distance_m=10
        )  # one item per waypoint: 406
    assert "items" not in caplog.text
