"""Round trip on random missions: lmpath's writer -> every format -> its real parser, within 0.1 m."""

from __future__ import annotations

import io
import json
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lmpath.export import mission_from_objects, render
from lmpath.mission import build_mission, parse_plan
from tests.export.helpers import metres
from tests.export.wpml_spec import check_kmz
from tests.scenes import field_plan

kml = pytest.importorskip("fastkml.kml", reason="fastkml is a [test] dependency")
mavwp = pytest.importorskip("pymavlink.mavwp", reason="pymavlink is a [test] dependency")


def _wpl_points(data: bytes) -> list[tuple[float, float]]:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.waypoints"
        path.write_bytes(data)
        loader = mavwp.MAVWPLoader()
        loader.load(str(path))
    rows = [loader.wp(i) for i in range(1, loader.count())]
    return [(w.y, w.x) for w in rows if w.command == 16]


offsets = st.lists(
    st.tuples(st.floats(-0.004, 0.004), st.floats(-0.004, 0.004), st.booleans()),
    min_size=1,
    max_size=12,
)


@settings(max_examples=25, deadline=None)
@given(offsets, st.floats(5.0, 120.0), st.floats(1.0, 15.0))
def test_random_missions_round_trip(
    pts: list[tuple[float, float, bool]], altitude: float, speed: float
) -> None:
    obj = field_plan()
    plan = parse_plan(obj)
    home = plan.home_lonlat
    inner = np.array([[home[0] + dx, home[1] + dy] for dx, dy, _ in pts])
    path = np.vstack([home, inner, home])
    flags = np.array([False, *[p for *_, p in pts], False])
    mission_obj = build_mission(plan, path, flags, altitude_m=altitude, speed_m_s=speed)
    mission = mission_from_objects(mission_obj, None)
    assert mission.is_photo.tolist() == flags[1:-1].tolist()

    doc = kml.KML.from_string(render(mission, "kml")).features[0]
    marks = {f.name: f for f in doc.features}["Waypoints"].features
    got = [pm.geometry.coords[0][:2] for pm in marks]
    gj = json.loads(render(mission, "geojson"))["features"][1:]
    got_gj = [tuple(f["geometry"]["coordinates"]) for f in gj]
    problems, read = check_kmz(render(mission, "kmz"))
    assert problems == []
    with zipfile.ZipFile(io.BytesIO(render(mission, "kmz"))) as zf:
        assert zf.testzip() is None
    got_wpl = _wpl_points(render(mission, "waypoints"))
    for seq in (got, got_gj, got_wpl, read["wpmz/waylines.wpml"]["points"]):
        assert isinstance(seq, list) and len(seq) == len(inner)
        assert max(metres(tuple(a), tuple(b)) for a, b in zip(seq, inner, strict=True)) < 0.1
    assert read["wpmz/waylines.wpml"]["heights"] == pytest.approx([altitude] * len(inner))
    photos = read["wpmz/waylines.wpml"]["photos"]
    assert photos == set(np.flatnonzero(flags[1:-1]).tolist())
