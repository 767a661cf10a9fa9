"""Tiny authored ``.plan`` objects for the mission tests."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest

# A 300 m x 220 m field near Zurich, a no-fly rectangle and a no-fly circle inside it, home in the
# south-west corner. QGC order: [lat, lon].
FIELD = [[47.3970, 8.5450], [47.3970, 8.5490], [47.3990, 8.5490], [47.3990, 8.5450]]
NO_FLY = [[47.3978, 8.5462], [47.3978, 8.5468], [47.3982, 8.5468], [47.3982, 8.5462]]
CIRCLE = {"center": [47.3985, 8.5480], "radius": 25.0}
HOME = [47.3972, 8.5452, 488.0]

_SMALL_PLAN: dict[str, Any] = {
    "fileType": "Plan",
    "geoFence": {
        "breachReturn": [47.3973, 8.5453, 30.0],
        "circles": [{"circle": CIRCLE, "inclusion": False, "version": 1}],
        "polygons": [
            {"inclusion": True, "polygon": FIELD, "version": 1},
            {"inclusion": False, "polygon": NO_FLY, "version": 1},
        ],
        "version": 2,
    },
    "groundStation": "QGroundControl",
    "mission": {
        "cruiseSpeed": 15,
        "firmwareType": 12,
        "globalPlanAltitudeMode": 1,
        "hoverSpeed": 5,
        "items": [],
        "plannedHomePosition": HOME,
        "vehicleType": 2,
        "version": 2,
    },
    "rallyPoints": {"points": [[47.3975, 8.5455, 20.0]], "version": 2},
    "version": 1,
}


@pytest.fixture
def small_plan_obj() -> dict[str, Any]:
    """A fresh copy of the small field plan (tests may mutate it)."""
    return copy.deepcopy(_SMALL_PLAN)


@pytest.fixture
def small_plan_file(tmp_path: Path, small_plan_obj: dict[str, Any]) -> Path:
    """The small field plan written to ``tmp_path / "field.plan"``."""
    path = tmp_path / "field.plan"
    path.write_text(json.dumps(small_plan_obj), encoding="utf-8")
    return path
