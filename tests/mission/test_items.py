"""The mission-item reader: every real plan in ../shared reads (or names its problem), survey
items expand to the waypoints QGC would upload, and malformed items are typed errors."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from lmpath.errors import PlanFileError
from lmpath.mission.items import parse_mission_items, read_mission_items

SIMPLE = {"type": "SimpleItem", "command": 16, "frame": 3, "autoContinue": True}


def _plan(*items: object) -> dict[str, object]:
    return {"fileType": "Plan", "mission": {"items": list(items)}}


def test_simple_items_in_order_with_null_as_nan() -> None:
    a = {**SIMPLE, "params": [1, 0, 0, None, 47.0, 8.0, 50]}
    b = {**SIMPLE, "command": 20, "frame": 2, "params": [0] * 7, "autoContinue": False}
    items = parse_mission_items(_plan(a, b))
    assert [it.command for it in items] == [16, 20]
    assert math.isnan(items[0].params[3]) and items[0].params[0] == 1.0
    assert (items[0].lat, items[0].lon, items[0].alt) == (47.0, 8.0, 50.0)
    assert items[1].autocontinue is False and items[1].frame == 2


@pytest.mark.parametrize(
    ("item", "where"),
    [
        ({**SIMPLE, "params": [0] * 6}, "mission.items[0].params"),
        ({**SIMPLE, "params": [0, 0, 0, 0, "47", 8, 50]}, "mission.items[0].params[4]"),
        ({**SIMPLE, "command": "16", "params": [0] * 7}, "mission.items[0].command"),
        ({"type": "Mystery"}, "unknown item type 'Mystery'"),
        ({"type": "ComplexItem", "complexItemType": "StructureScan"}, "StructureScan"),
        (42, "mission.items[0]: must be a JSON object"),
    ],
)
def test_malformed_items_name_the_item(item: object, where: str) -> None:
    with pytest.raises(PlanFileError, match=None) as exc:
        parse_mission_items(_plan(item), source="x.plan")
    assert where in str(exc.value) and "x.plan" in str(exc.value)


def test_not_a_plan_and_unreadable_files(tmp_path: Path) -> None:
    with pytest.raises(PlanFileError, match="mission: missing"):
        parse_mission_items({"fileType": "Plan"})
    with pytest.raises(PlanFileError, match="no such file"):
        read_mission_items(tmp_path / "absent.plan")
    bad = tmp_path / "bad.plan"
    bad.write_text("{not json")
    with pytest.raises(PlanFileError, match="not a JSON file"):
        read_mission_items(bad)


def test_every_shared_plan_reads_or_names_its_complex_item(shared_dir: Path) -> None:
    plans = sorted((shared_dir / "plans").glob("*.plan"))
    assert len(plans) >= 11
    read, refused = {}, {}
    for path in plans:
        try:
            read[path.name] = read_mission_items(path)
        except PlanFileError as exc:
            refused[path.name] = str(exc)
    # Only QGC's structure scan stores no generated items; it is named, not mis-read.
    assert list(refused) == ["mavsdk_qgroundcontrol_sample_with_structured_scan.plan"]
    assert "StructureScan" in refused["mavsdk_qgroundcontrol_sample_with_structured_scan.plan"]
    for name, items in read.items():
        raw = json.loads((shared_dir / "plans" / name).read_text())["mission"]["items"]
        simple = [i for i in raw if i["type"] == "SimpleItem"]
        assert len(items) >= len(simple), name


def test_survey_expands_to_its_generated_items(shared_dir: Path) -> None:
    path = shared_dir / "plans" / "mavsdk_qgroundcontrol_sample_with_survey.plan"
    raw = json.loads(path.read_text())["mission"]["items"]
    inner = raw[1]["TransectStyleComplexItem"]["Items"]
    items = read_mission_items(path)
    assert len(items) == 1 + len(inner)
    assert [it.command for it in items[1:]] == [i["command"] for i in inner]
    first = inner[0]["params"]
    assert (items[1].lat, items[1].lon) == (first[4], first[5])


def test_mission_version_1_items_with_a_coordinate() -> None:
    old = {**SIMPLE, "params": [2, 0, 0, None], "coordinate": [47.5, 8.5, 20]}
    (item,) = parse_mission_items(_plan(old))
    assert item.params[0] == 2.0 and (item.lat, item.lon, item.alt) == (47.5, 8.5, 20.0)
