"""DJI WPML export checked against the spec's tables (tests/export/wpml_spec.py), every preset."""

from __future__ import annotations

import dataclasses
import io
import re
import zipfile
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from lmpath.errors import ExportError
from lmpath.export import DRONES, ExportOptions, FlightMission, get_drone, render
from lmpath.export.wpml import check_limits
from tests.export.helpers import metres, plan_waypoints
from tests.export.wpml_spec import check_kmz

# Product Support page (Cloud API): aircraft type-sub_type and camera type, transcribed again here.
SPEC = {
    "mavic-3e": (77, 0, 66),
    "mavic-3t": (77, 1, 67),
    "m30": (67, 0, 52),
    "m30t": (67, 1, 53),
    "m4e": (99, 0, 88),
    "m4t": (99, 1, 89),
    "m350-h20t": (89, 0, 43),
    "m350-h30t": (89, 0, 83),
    "m300-h20t": (60, 0, 43),
}


def _check(data: bytes) -> dict[str, dict[str, object]]:
    problems, read = check_kmz(data)
    assert problems == [], "\n".join(problems)
    return read


@pytest.mark.parametrize("drone", sorted(DRONES))
def test_every_preset_passes_the_spec_checker(field_mission: FlightMission, drone: str) -> None:
    data = render(field_mission, "kmz", ExportOptions(drone=drone))
    _check(data)
    d = get_drone(drone)
    assert (d.drone_enum, d.drone_sub_enum, d.payload_enum) == SPEC[drone]
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        assert sorted(zf.namelist()) == ["wpmz/template.kml", "wpmz/waylines.wpml"]
        text = zf.read("wpmz/waylines.wpml").decode()
    assert f"<wpml:droneEnumValue>{d.drone_enum}</wpml:droneEnumValue>" in text
    assert f"<wpml:payloadEnumValue>{d.payload_enum}</wpml:payloadEnumValue>" in text


def test_at_least_five_enterprise_models() -> None:
    assert len({(d.drone_enum, d.drone_sub_enum) for d in DRONES.values()}) >= 5
    assert set(SPEC) == set(DRONES)


def test_round_trip_points_photos_and_actions(
    field_mission: FlightMission, plan_items: list[dict[str, object]]
) -> None:
    read = _check(render(field_mission, "kmz"))
    expected = plan_waypoints(plan_items)
    for name in ("wpmz/template.kml", "wpmz/waylines.wpml"):
        pts = read[name]["points"]
        assert isinstance(pts, list) and len(pts) == len(expected)
        assert max(metres(p, e[:2]) for p, e in zip(pts, expected, strict=True)) < 0.1
        assert read[name]["heights"] == [e[2] for e in expected]
        photos = read[name]["photos"]
        assert photos == set(np.flatnonzero(field_mission.is_photo).tolist())  # none at corners
        funcs = read[name]["funcs"]
        assert isinstance(funcs, dict)
        assert funcs[0][0] == "gimbalRotate"  # gimbal to nadir at the start
        for k in photos:  # the photo last; a hover before it only with a hold (default 0 s)
            assert funcs[k][-1] == "takePhoto" and "hover" not in funcs[k], k


def test_a_hold_becomes_a_hover_before_the_photo(field_mission: FlightMission) -> None:
    m = dataclasses.replace(field_mission, hold_s=np.where(field_mission.is_photo, 2.0, 0.0))
    data = render(m, "kmz")
    read = _check(data)
    funcs = read["wpmz/waylines.wpml"]["funcs"]
    assert isinstance(funcs, dict)
    for k in np.flatnonzero(m.is_photo):
        assert funcs[int(k)][-2:] == ["hover", "takePhoto"]
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        assert b"<wpml:hoverTime>2</wpml:hoverTime>" in zf.read("wpmz/waylines.wpml")


def test_mission_settings(field_mission: FlightMission) -> None:
    with zipfile.ZipFile(io.BytesIO(render(field_mission, "kmz"))) as zf:
        text = zf.read("wpmz/waylines.wpml").decode()
        template = zf.read("wpmz/template.kml").decode()
    assert "<wpml:finishAction>goHome</wpml:finishAction>" in text
    assert "<wpml:executeRCLostAction>goBack</wpml:executeRCLostAction>" in text
    assert "<wpml:executeHeightMode>relativeToStartPoint</wpml:executeHeightMode>" in text
    assert "<wpml:heightMode>relativeToStartPoint</wpml:heightMode>" in template
    assert "<wpml:gimbalPitchRotateAngle>-90</wpml:gimbalPitchRotateAngle>" in text
    speed = f"<wpml:autoFlightSpeed>{field_mission.speed_m_s:g}</wpml:autoFlightSpeed>"
    assert speed in text and speed in template
    hover = render(field_mission, "kmz", ExportOptions(rc_lost_action="hover"))
    with zipfile.ZipFile(io.BytesIO(hover)) as zf:
        assert b"<wpml:executeRCLostAction>hover<" in zf.read("wpmz/waylines.wpml")


def test_same_mission_same_bytes(field_mission: FlightMission) -> None:
    assert render(field_mission, "kmz") == render(field_mission, "kmz")
    stamped = render(field_mission, "kmz", ExportOptions(created_ms=1_765_000_000_000))
    _check(stamped)
    with zipfile.ZipFile(io.BytesIO(stamped)) as zf:
        assert b"<wpml:createTime>1765000000000<" in zf.read("wpmz/template.kml")


def test_distance_trigger_is_one_multiple_distance_group(field_mission: FlightMission) -> None:
    k = len(field_mission.points_lonlat)
    m = dataclasses.replace(field_mission, trigger_distance_m=12.5, is_photo=np.ones(k, bool))
    with zipfile.ZipFile(io.BytesIO(render(m, "kmz"))) as zf:
        text = zf.read("wpmz/waylines.wpml").decode()
    _check(render(m, "kmz"))
    assert text.count("<wpml:actionGroup>") == 2  # gimbal + the distance trigger
    assert "<wpml:actionTriggerType>multipleDistance</wpml:actionTriggerType>" in text
    assert "<wpml:actionTriggerParam>12.5</wpml:actionTriggerParam>" in text
    assert f"<wpml:actionGroupEndIndex>{k - 1}</wpml:actionGroupEndIndex>" in text


def test_limits_are_refused_with_the_value_and_range(field_mission: FlightMission) -> None:
    fast = dataclasses.replace(field_mission, speed_m_s=16.0)
    with pytest.raises(ExportError, match=r"speed 16 m/s is outside \[1, 15\].*not clipped"):
        render(fast, "kmz")
    k = len(field_mission.points_lonlat)
    low = dataclasses.replace(field_mission, heights_m=np.full(k, 1.5))
    with pytest.raises(
        ExportError, match=r"waypoint 1 is 1.5 m above take-off, outside \[2, 1500\]"
    ):
        render(low, "kmz")
    small = dataclasses.replace(get_drone("m30t"), max_waypoints=k - 1)
    with pytest.raises(ExportError, match=rf"{k} waypoints, more than the {k - 1}.*not split"):
        check_limits(field_mission, small)
    check_limits(field_mission, dataclasses.replace(small, max_waypoints=k))


def test_unknown_drone_and_rc_lost_action(field_mission: FlightMission) -> None:
    with pytest.raises(ExportError, match=r"unknown drone 'phantom'; choose one of: .*mavic-3e"):
        render(field_mission, "kmz", ExportOptions(drone="phantom"))
    with pytest.raises(ExportError, match="unknown RC-lost action"):
        render(field_mission, "kmz", ExportOptions(rc_lost_action="panic"))


def test_the_checker_catches_broken_files(field_mission: FlightMission) -> None:
    """The checker is not a rubber stamp: break one rule at a time and it says which."""
    good = render(field_mission, "kmz")
    with zipfile.ZipFile(io.BytesIO(good)) as zf:
        files = {n: zf.read(n).decode() for n in zf.namelist()}
    breaks = {
        "wpml:finishAction 'goFishing'": (
            r"goHome</wpml:finishAction>",
            "goFishing</wpml:finishAction>",
        ),
        "not consecutive from 0": (r"<wpml:index>1</wpml:index>", "<wpml:index>7</wpml:index>"),
        "required wpml:executeHeight is missing": (
            r"<wpml:executeHeight>([^<]*)</wpml:executeHeight>",
            r"<wpml:executeHeightX>\1</wpml:executeHeightX>",
        ),
        "is not in the Product Support table": (
            r"<wpml:droneSubEnumValue>0<",
            "<wpml:droneSubEnumValue>9<",
        ),
        "wpml:autoFlightSpeed 20.0 is outside": (
            r"<wpml:autoFlightSpeed>10<",
            "<wpml:autoFlightSpeed>20<",
        ),
        "actionGroupId": (r"<wpml:actionGroupId>1<", "<wpml:actionGroupId>5<"),
        "past the last waypoint": (
            r"<wpml:actionGroupEndIndex>1<",
            "<wpml:actionGroupEndIndex>9999<",
        ),
        "template has": (r"(?s)<Placemark>(?!.*<Placemark>).*?</Placemark>", ""),  # drop the last
        "takePhoto: required wpml:fileSuffix is missing": (
            r"<wpml:payloadPositionIndex>0</wpml:payloadPositionIndex>\s*<wpml:fileSuffix>[^<]*</wpml:fileSuffix>",
            "",
        ),
    }
    for message, (old, new) in breaks.items():
        text = files["wpmz/waylines.wpml"]
        broken, n = re.subn(old, new, text, count=1)
        assert n == 1, message
        ET.fromstring(broken)  # still well-formed: the rule is what fails, not the XML
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w") as zf:
            zf.writestr("wpmz/template.kml", files["wpmz/template.kml"])
            zf.writestr("wpmz/waylines.wpml", broken)
        problems, _ = check_kmz(buf.getvalue())
        assert any(message in p for p in problems), (message, problems)


def test_distance_trigger_runs_follow_the_trigger(field_mission: FlightMission) -> None:
    k = len(field_mission.points_lonlat)
    photo = np.zeros(k, bool)
    photo[1:3] = True
    photo[4:] = True
    m = dataclasses.replace(field_mission, trigger_distance_m=10.0, is_photo=photo)
    data = render(m, "kmz")
    _check(data)
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        text = zf.read("wpmz/waylines.wpml").decode()
    starts = re.findall(r"<wpml:actionGroupStartIndex>(\d+)<", text)
    ends = re.findall(r"<wpml:actionGroupEndIndex>(\d+)<", text)
    assert list(zip(starts, ends, strict=True)) == [("0", "0"), ("1", "2"), ("4", str(k - 1))]
