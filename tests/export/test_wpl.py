"""Mission Planner .waypoints, read back by pymavlink's MAVWPLoader (the reader MAVProxy uses)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from lmpath.errors import PlanFileError
from lmpath.export import FlightMission, export_file, flight_mission, render
from lmpath.mission import parse_plan
from lmpath.mission.items import parse_mission_items
from tests.export.helpers import metres

mavwp = pytest.importorskip("pymavlink.mavwp", reason="pymavlink is a [test] dependency")


def _load(path: Path) -> object:
    loader = mavwp.MAVWPLoader()
    loader.load(str(path))
    return loader


def _same(a: float, b: float) -> bool:
    a = 0.0 if math.isnan(a) else a
    b = 0.0 if math.isnan(b) else b
    return math.isclose(a, b, rel_tol=0, abs_tol=1e-6)


def test_pymavlink_reads_the_same_commands_and_coordinates(
    field_mission: FlightMission, plan_items: list[dict[str, object]], tmp_path: Path
) -> None:
    path = export_file(field_mission, tmp_path / "mission.waypoints")
    loader = _load(path)
    assert loader.count() == len(plan_items) + 1  # + the home row
    home = loader.wp(0)
    assert (home.seq, home.frame, home.command) == (0, 0, 16)
    assert metres((home.y, home.x), tuple(field_mission.home_lonlat)) < 0.01
    assert math.isclose(home.z, field_mission.home_alt_m)
    for seq, item in enumerate(plan_items, start=1):
        w = loader.wp(seq)
        params = [math.nan if v is None else float(v) for v in item["params"]]  # type: ignore[union-attr]
        assert (w.seq, w.command, w.frame) == (seq, item["command"], item["frame"])
        assert w.autocontinue == int(bool(item["autoContinue"]))
        got = [w.param1, w.param2, w.param3, w.param4]
        assert all(_same(g, e) for g, e in zip(got, params[:4], strict=True)), (seq, got)
        if item["command"] == 16:  # round trip: the same point within 0.1 m, in the same order
            assert metres((w.y, w.x), (params[5], params[4])) < 0.1
            assert math.isclose(w.z, params[6], abs_tol=1e-6)


def test_rows_are_tab_separated_with_the_header(field_mission: FlightMission) -> None:
    lines = render(field_mission, "waypoints").decode().splitlines()
    assert lines[0] == "QGC WPL 110"
    assert all(len(row.split("\t")) == 12 for row in lines[1:])
    assert "nan" not in "\n".join(lines).lower()  # QGC's null (NaN) is written 0


def test_every_shared_plan_with_items_loads_in_pymavlink(shared_dir: Path, tmp_path: Path) -> None:
    done = 0
    for path in sorted((shared_dir / "plans").glob("*.plan")):
        obj = json.loads(path.read_text())
        try:
            items = parse_mission_items(obj, source=path.name)
        except PlanFileError:
            continue  # the structure scan: refused by the reader, tested there
        if not items:
            continue
        mission = flight_mission(parse_plan(obj), items)
        out = export_file(mission, tmp_path / f"{path.stem}.waypoints")
        loader = _load(out)
        assert loader.count() == len(items) + 1, path.name
        assert [loader.wp(i + 1).command for i in range(len(items))] == [
            it.command for it in items
        ], path.name
        done += 1
    assert done >= 7
