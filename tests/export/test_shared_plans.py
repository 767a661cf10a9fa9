"""Every real plan in ../shared, in every format: a file its parser reads, or a typed refusal."""

from __future__ import annotations

import json
from pathlib import Path

from lmpath.errors import ExportError, PlanFileError
from lmpath.export import EXPORTERS, flight_mission, render
from lmpath.mission import parse_plan
from lmpath.mission.items import parse_mission_items
from tests.export.wpml_spec import check_kmz


def test_shared_plans_export_or_refuse_cleanly(shared_dir: Path) -> None:
    outcomes: dict[tuple[str, str], str] = {}
    for path in sorted((shared_dir / "plans").glob("*.plan")):
        obj = json.loads(path.read_text())
        try:
            mission = flight_mission(parse_plan(obj), parse_mission_items(obj), name=path.stem)
        except (PlanFileError, ExportError) as exc:
            outcomes[(path.stem, "*")] = f"refused: {exc}"
            continue
        for fmt in EXPORTERS:
            try:
                data = render(mission, fmt)
            except ExportError as exc:
                outcomes[(path.stem, fmt)] = f"refused: {exc}"
                continue
            outcomes[(path.stem, fmt)] = "ok"
            if fmt == "kmz":
                problems, _ = check_kmz(data)
                assert problems == [], (path.name, problems)
    ok = {k for k, v in outcomes.items() if v == "ok"}
    # Plain waypoint missions go everywhere; .waypoints takes every plan with items.
    everywhere = (
        "mavros_simple",
        "mavsdk_qgroundcontrol_sample",
        "mavsdk_qgroundcontrol_sample_with_survey",  # a distance-triggered QGC survey
        "px4_multicopter_mission_geofence_avoid",
        "qgc_SectionTest",
        "qgc_simple_square",
    )
    for stem in everywhere:
        assert {(stem, f) for f in EXPORTERS} <= ok, stem
    assert ("qgc_ArduPilotSITL-ArduCopter", "waypoints") in ok
    assert outcomes[("qgc_ArduPilotSITL-ArduCopter", "kmz")].startswith("refused: DJI WPML cannot")
    refused = [v for v in outcomes.values() if v != "ok"]
    assert all(v.startswith("refused: ") for v in refused)
    assert any("no mission items" in v for v in refused)  # the fence-only plans
