"""A demo mission (``lmpath demo --export ...``) in all four formats, each read by its real parser."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.cli.runner import run_ok

pytest.importorskip("pymavlink", reason="pymavlink is a [test] dependency")
pytest.importorskip("fastkml", reason="fastkml is a [test] dependency")


def test_demo_mission_exports_and_reads_back(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.export.readback import readback

    out = tmp_path / "demo"
    args = ["demo", "--size", "300x220", "--time-limit", "2", "--out", str(out)]
    run_ok([*args, "--export", "kmz,waypoints,kml,geojson", "--drone", "m30t"], capsys)
    report = readback(out)
    assert set(report) == {
        "waypoints",
        "kml",
        "kmz wpmz/template.kml",
        "kmz wpmz/waylines.wpml",
        "geojson",
    }
    assert all(r["waypoints"] > 0 and r["max_error_m"] < 0.1 for r in report.values())
