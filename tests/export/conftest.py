"""A planned mission shared by the export tests: the test field (fence, square and circular no-fly
zones) planned once per session with the pipeline, written as ``mission.plan`` + ``waypoints.geojson``
exactly as ``lmpath plan`` writes them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lmpath.export import FlightMission, load_mission
from lmpath.mission import write_plan
from lmpath.outputs import waypoints_geojson, write_geojson
from lmpath.params import Params
from lmpath.pipeline import PlanOutcome, run_plan
from tests.scenes import write_field


@pytest.fixture(scope="session")
def field_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, PlanOutcome]:
    """(folder with mission.plan and waypoints.geojson, the run) for the field, greedy, 30 m."""
    tmp = tmp_path_factory.mktemp("field")
    plan, heat = write_field(tmp)
    params = Params().replace("planner", name="greedy").replace("survey", altitude_m=30.0)
    outcome = run_plan(plan, "car", params, prior=heat)
    out = tmp / "out"
    write_plan(out / "mission.plan", outcome.mission, input_path=plan)
    wp = waypoints_geojson(outcome.waypoints, outcome.area.frame, outcome.route)
    write_geojson(out / "waypoints.geojson", wp)
    return out, outcome


@pytest.fixture(scope="session")
def field_dir(field_run: tuple[Path, PlanOutcome]) -> Path:
    """The folder holding the field's mission.plan and waypoints.geojson."""
    return field_run[0]


@pytest.fixture(scope="session")
def field_mission(field_dir: Path) -> FlightMission:
    """The field mission, read back from its files (with p from waypoints.geojson)."""
    return load_mission(field_dir / "mission.plan")


@pytest.fixture(scope="session")
def plan_items(field_dir: Path) -> list[dict[str, object]]:
    """The raw ``mission.items`` of the field's mission.plan."""
    items = json.loads((field_dir / "mission.plan").read_text())["mission"]["items"]
    assert isinstance(items, list)
    return items
