from __future__ import annotations

import json
import logging
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from lmpath.errors import PlanFileError
from lmpath.mission import parse_plan, read_plan

from .conftest import CIRCLE, FIELD, HOME

SHARED_PLANS = [
    "mavros_simple.plan",
    "mavsdk_qgroundcontrol_sample.plan",
    "mavsdk_qgroundcontrol_sample_with_digicam_control.plan",
    "mavsdk_qgroundcontrol_sample_with_structured_scan.plan",
    "mavsdk_qgroundcontrol_sample_with_survey.plan",
    "px4_multicopter_mission_geofence_avoid.plan",
    "qgc_ArduPilotSITL-ArduCopter.plan",
    "qgc_SectionTest.plan",
    "qgc_ce_geofence_home_base.plan",
    "qgc_ce_geofence_rd_134.plan",
    "qgc_simple_square.plan",
]


def test_every_shared_plan_loads(shared_dir: Path) -> None:
    files = sorted((shared_dir / "plans").glob("*.plan"))
    assert sorted(f.name for f in files) == sorted(SHARED_PLANS)
    for f in files:
        plan = read_plan(f)
        assert plan.path == f
        assert plan.home_lonlat.shape == (2,)
        raw = json.loads(f.read_text())
        lat, lon = raw["mission"]["plannedHomePosition"][:2]
        assert plan.home_lonlat.tolist() == [lon, lat]
        n_zones = len(raw.get("geoFence", {}).get("polygons", [])) + len(
            raw.get("geoFence", {}).get("circles", [])
        )
        assert len(plan.zones) == n_zones, f.name


def test_px4_geofence_avoid_zones(shared_dir: Path) -> None:
    plan = read_plan(shared_dir / "plans" / "px4_multicopter_mission_geofence_avoid.plan")
    assert len(plan.inclusion_zones) == 1 and len(plan.exclusion_zones) == 2
    circle = next(z for z in plan.zones if z.is_circle)
    assert not circle.inclusion
    assert circle.radius_m == pytest.approx(111.05361447891983)
    assert circle.center_lonlat is not None
    assert circle.center_lonlat.tolist() == [8.54286777893347, 47.395306422855064]
    assert plan.firmware_type == 12 and plan.vehicle_type == 2


def test_mavros_inclusion_circle_breach_return_and_rally(shared_dir: Path) -> None:
    plan = read_plan(shared_dir / "plans" / "mavros_simple.plan")
    assert all(z.inclusion for z in plan.zones)
    assert plan.breach_return_lonlat is not None
    assert plan.breach_return_lonlat.tolist() == [149.1639402537287, -35.36185308085855]
    assert len(plan.rally_raw["points"]) == 3
    assert plan.firmware_type == 3
    assert plan.home_alt_m == 585


def test_geofence_v1_empty_and_rally_v1(shared_dir: Path) -> None:
    plan = read_plan(shared_dir / "plans" / "qgc_SectionTest.plan")
    assert plan.zones == ()
    assert plan.geofence_raw == {"polygon": [], "version": 1}
    assert plan.rally_raw["version"] == 1


def test_small_plan_swaps_to_lonlat(small_plan_file: Path) -> None:
    plan = read_plan(small_plan_file)
    incl = plan.inclusion_zones[0]
    assert incl.polygon_lonlat is not None
    np.testing.assert_array_equal(incl.polygon_lonlat, np.array(FIELD)[:, ::-1])
    circle = next(z for z in plan.zones if z.is_circle)
    assert circle.center_lonlat is not None
    assert circle.center_lonlat.tolist() == CIRCLE["center"][::-1]
    assert plan.home_lonlat.tolist() == HOME[1::-1]
    assert plan.home_alt_m == HOME[2]
    assert plan.cruise_speed == 15 and plan.hover_speed == 5


def test_zone_arrays_are_read_only(small_plan_obj: dict[str, Any]) -> None:
    zone = parse_plan(small_plan_obj).zones[0]
    assert zone.polygon_lonlat is not None
    with pytest.raises(ValueError):
        zone.polygon_lonlat[0, 0] = 0.0


def test_geofence_v1_polygon_is_inclusion(
    small_plan_obj: dict[str, Any], caplog: pytest.LogCaptureFixture
) -> None:
    small_plan_obj["geoFence"] = {"polygon": FIELD, "version": 1}
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        plan = parse_plan(small_plan_obj)
    assert len(plan.zones) == 1 and plan.zones[0].inclusion
    assert "version 1" in caplog.text


def test_geofence_without_version_is_v1(small_plan_obj: dict[str, Any]) -> None:
    small_plan_obj["geoFence"] = {"polygon": FIELD}
    assert len(parse_plan(small_plan_obj).inclusion_zones) == 1


def test_missing_geofence_and_rally(small_plan_obj: dict[str, Any]) -> None:
    del small_plan_obj["geoFence"], small_plan_obj["rallyPoints"]
    plan = parse_plan(small_plan_obj)
    assert plan.zones == () and plan.geofence_raw == {}
    assert plan.rally_raw == {"points": [], "version": 2}


def test_closed_ring_drops_repeated_vertex(small_plan_obj: dict[str, Any]) -> None:
    small_plan_obj["geoFence"]["polygons"][0]["polygon"] = [*FIELD, FIELD[0]]
    zone = parse_plan(small_plan_obj).zones[0]
    assert zone.polygon_lonlat is not None and len(zone.polygon_lonlat) == 4


def test_home_without_altitude(small_plan_obj: dict[str, Any]) -> None:
    small_plan_obj["mission"]["plannedHomePosition"] = HOME[:2]
    assert parse_plan(small_plan_obj).home_alt_m == 0.0


def test_other_plan_version_warns(
    small_plan_obj: dict[str, Any], caplog: pytest.LogCaptureFixture
) -> None:
    small_plan_obj["version"] = 2
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        parse_plan(small_plan_obj)
    assert "plan file version 2" in caplog.text


def _set(*keys: str | int, value: object) -> Callable[[dict[str, Any]], None]:
    def edit(obj: dict[str, Any]) -> None:
        node: Any = obj
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value

    return edit


def _delete(*keys: str | int) -> Callable[[dict[str, Any]], None]:
    def edit(obj: dict[str, Any]) -> None:
        node: Any = obj
        for k in keys[:-1]:
            node = node[k]
        del node[keys[-1]]

    return edit


POLY0 = ("geoFence", "polygons", 0)
CIRC0 = ("geoFence", "circles", 0)

BAD_EDITS: dict[str, tuple[Callable[[dict[str, Any]], None], str]] = {
    "wrong fileType": (_set("fileType", value="Mission"), "fileType"),
    "no fileType": (_delete("fileType"), "fileType"),
    "no mission": (_delete("mission"), "mission"),
    "mission not object": (_set("mission", value=[1, 2]), "mission: must be a JSON object"),
    "no home": (_delete("mission", "plannedHomePosition"), "plannedHomePosition"),
    "home as string": (_set("mission", "plannedHomePosition", value="47,8"), "JSON array"),
    "home one value": (_set("mission", "plannedHomePosition", value=[47.0]), "1 values"),
    "home NaN": (_set("mission", "plannedHomePosition", value=[float("nan"), 8.5, 0]), "finite"),
    "home lat 95": (_set("mission", "plannedHomePosition", value=[95.0, 8.5, 0]), "latitude 95"),
    "home lon 200": (_set("mission", "plannedHomePosition", value=[47, 200, 0]), "longitude 200"),
    "items not list": (_set("mission", "items", value={}), "mission.items"),
    "firmwareType string": (_set("mission", "firmwareType", value="px4"), "firmwareType"),
    "vehicleType float": (_set("mission", "vehicleType", value=2.5), "integer"),
    "vehicleType bool": (_set("mission", "vehicleType", value=True), "vehicleType"),
    "negative hover speed": (_set("mission", "hoverSpeed", value=-1), "positive"),
    "geofence list": (_set("geoFence", value=[]), "geoFence: must be a JSON object"),
    "geofence v3": (_set("geoFence", "version", value=3), "versions 1 and 2"),
    "polygons not list": (_set("geoFence", "polygons", value={}), "geoFence.polygons"),
    "polygon 2 points": (_set(*POLY0, "polygon", value=FIELD[:2]), "at least 3 vertices"),
    "polygon missing": (_delete(*POLY0, "polygon"), "has no 'polygon'"),
    "polygon no inclusion": (_delete(*POLY0, "inclusion"), "inclusion"),
    "inclusion string": (_set(*POLY0, "inclusion", value="yes"), "true or false"),
    "vertex NaN": (_set(*POLY0, "polygon", 1, value=[float("nan"), 8.549]), "finite"),
    "vertex inf": (_set(*POLY0, "polygon", 1, value=[47.39, float("inf")]), "finite"),
    "vertex lat 91": (_set(*POLY0, "polygon", 2, value=[91.0, 8.549]), "polygon[2]"),
    "vertex string": (_set(*POLY0, "polygon", 0, value=["47.397", "8.545"]), "a string"),
    "vertex with altitude": (_set(*POLY0, "polygon", 0, value=[47.397, 8.545, 3]), "[lat, lon]"),
    "v1 polygon 2 points": (_set("geoFence", value={"polygon": FIELD[:2]}), "at least 3"),
    "negative radius": (_set(*CIRC0, "circle", "radius", value=-5.0), "radius"),
    "zero radius": (_set(*CIRC0, "circle", "radius", value=0), "must be positive"),
    "radius string": (_set(*CIRC0, "circle", "radius", value="25"), "radius"),
    "circle no center": (_delete(*CIRC0, "circle", "center"), "center"),
    "circle not object": (_set(*CIRC0, "circle", value=[47, 8, 25]), "circle"),
    "circle center lon -181": (_set(*CIRC0, "circle", "center", value=[47, -181]), "longitude"),
    "breach return NaN": (_set("geoFence", "breachReturn", value=[47, None]), "breachReturn"),
    "rally not object": (_set("rallyPoints", value=[]), "rallyPoints"),
    "rally point bad": (_set("rallyPoints", "points", 0, value=[47.0]), "rallyPoints.points[0]"),
}


@pytest.mark.parametrize("case", sorted(BAD_EDITS))
def test_bad_input_names_file_and_problem(
    case: str, tmp_path: Path, small_plan_obj: dict[str, Any]
) -> None:
    edit, fragment = BAD_EDITS[case]
    edit(small_plan_obj)
    path = tmp_path / "bad.plan"
    path.write_text(json.dumps(small_plan_obj), encoding="utf-8")
    with pytest.raises(PlanFileError) as info:
        read_plan(path)
    message = str(info.value)
    assert message.startswith(f"{path}: "), message
    assert fragment in message, message
    assert info.value.path == path


def test_small_plan_is_valid_before_edits(small_plan_file: Path) -> None:
    # The bad-input cases above must fail because of their edit, not because the base is bad.
    assert len(read_plan(small_plan_file).zones) == 3


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("{not json", "not a JSON file"),
        ("", "not a JSON file"),
        ("[1, 2, 3]", "top level must be a JSON object"),
        ('"Plan"', "top level must be a JSON object"),
    ],
)
def test_not_a_plan_object(text: str, fragment: str, tmp_path: Path) -> None:
    path = tmp_path / "x.plan"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(PlanFileError, match=fragment) as info:
        read_plan(path)
    assert str(path) in str(info.value)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(PlanFileError, match="no such file"):
        read_plan(tmp_path / "absent.plan")


def test_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "latin.plan"
    path.write_bytes(b'{"fileType": "Plan \xe9"}')
    with pytest.raises(PlanFileError, match="cannot read"):
        read_plan(path)


def test_parse_plan_default_source_in_message() -> None:
    with pytest.raises(PlanFileError, match=r"^<plan>: "):
        parse_plan(42)
    with pytest.raises(PlanFileError, match=r"^memory: "):
        parse_plan({}, source="memory")
