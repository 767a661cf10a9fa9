"""``lmpath export`` and ``lmpath plan --export``: files written, read back, user errors exit 2."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import pytest

from tests.cli.runner import run_cli, run_ok
from tests.scenes import write_field


def _plan(tmp: Path, capsys: pytest.CaptureFixture[str], *extra: str) -> tuple[int, str, Path]:
    plan, heat = write_field(tmp)
    out = tmp / "out"
    args = ["plan", str(plan), "--target", "car", "--prior", str(heat), "--planner", "greedy"]
    code, _, err = run_cli([*args, "--out", str(out), *extra], capsys)
    return code, err, out


def test_plan_writes_the_exports_beside_mission_plan(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err, out = _plan(tmp_path, capsys, "--export", "kmz,waypoints,kml", "--drone", "m4t")
    assert code == 0, err
    for name in ("mission.plan", "mission.kmz", "mission.waypoints", "mission.kml"):
        assert (out / name).is_file(), name
    assert not (out / "mission.geojson").exists()
    with zipfile.ZipFile(out / "mission.kmz") as zf:
        assert b"<wpml:droneEnumValue>99<" in zf.read("wpmz/waylines.wpml")
    assert b'<Data name="p">' in (out / "mission.kml").read_bytes()  # p from the run itself


def test_export_command_all_formats(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, err, out = _plan(tmp_path, capsys)
    assert code == 0, err
    plan = out / "mission.plan"
    for suffix in ("kmz", "waypoints", "kml", "geojson"):
        text = run_ok(["export", str(plan), "--to", str(tmp_path / f"x.{suffix}")], capsys)
        assert text.startswith(suffix) and (tmp_path / f"x.{suffix}").is_file()
    run_ok(["export", str(plan), "--to", str(tmp_path / "y.xml"), "--format", "kml"], capsys)
    assert (tmp_path / "y.xml").read_bytes().startswith(b"<?xml")
    gj = json.loads((tmp_path / "x.geojson").read_text())
    assert any(f["properties"].get("p") is not None for f in gj["features"][1:])


def test_export_without_waypoints_says_so(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err, out = _plan(tmp_path, capsys)
    assert code == 0, err
    lone = tmp_path / "lone"
    lone.mkdir()
    (lone / "m.plan").write_text((out / "mission.plan").read_text())
    text = run_ok(["export", str(lone / "m.plan"), "--to", str(tmp_path / "m.kml")], capsys)
    assert "no waypoints.geojson" in text


def test_user_errors_exit_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err, out = _plan(tmp_path, capsys)
    assert code == 0, err
    plan = out / "mission.plan"
    not_plan = tmp_path / "summary.json"
    not_plan.write_text("{}")
    cases = {
        "not a plan": (["export", str(not_plan), "--to", str(tmp_path / "a.kmz")], "fileType"),
        "no items": (
            ["export", str(tmp_path / "field.plan"), "--to", str(tmp_path / "a.kmz")],
            "no mission items",
        ),
        "suffix": (["export", str(plan), "--to", str(tmp_path / "a.txt")], "use --format"),
        "format": (["export", str(plan), "--to", str(tmp_path / "a.kmz"), "--format", "x"], "x"),
        "input": (
            ["export", str(plan), "--to", str(plan), "--format", "waypoints"],
            "refusing to overwrite the input plan",
        ),
        "drone": (
            ["export", str(plan), "--to", str(tmp_path / "a.kmz"), "--drone", "phantom"],
            "unknown drone 'phantom'",
        ),
        # the waypoints.geojson beside the plan, read for p (was overwritten)
        "its waypoints": (
            ["export", str(plan), "--to", str(out / "waypoints.geojson"), "--format", "geojson"],
            "refusing to overwrite it",
        ),
        # was "cannot write: File exists" (the mkdir of the parent)
        "under a file": (
            ["export", str(plan), "--to", str(not_plan / "a.kmz")],
            "summary.json is a file, not a folder",
        ),
    }
    for name, (args, needle) in cases.items():
        code, _, err = run_cli(args, capsys)
        assert code == 2, name
        assert needle in err and len(err.strip().splitlines()) == 1, (name, err)
        assert "Traceback" not in err
    assert not (tmp_path / "a.kmz").exists()
    assert json.loads(plan.read_text())["fileType"] == "Plan"  # the input is untouched


def test_limits_exceeded_exit_2_before_any_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err, out = _plan(tmp_path, capsys, "--speed", "16", "--export", "kmz")
    assert code == 2 and "speed 16 m/s is outside [1, 15]" in err
    assert not out.exists() or not any(out.iterdir())
    code, err, _ = _plan(tmp_path, capsys, "--export", "kmz,shapefile")
    assert code == 2 and "--export" in err
    code, err, _ = _plan(tmp_path, capsys, "--export", "kmz", "--drone", "phantom")
    assert code == 2 and "unknown drone" in err


def test_export_reads_drone_and_rc_lost_from_config(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err, out = _plan(tmp_path, capsys)
    assert code == 0, err
    cfg = tmp_path / "p.toml"
    cfg.write_text('[export]\ndrone = "m4e"\nrc_lost_action = "hover"\n')
    kmz = tmp_path / "c.kmz"
    text = run_ok(
        ["export", str(out / "mission.plan"), "--to", str(kmz), "--config", str(cfg)], capsys
    )
    assert "for m4e" in text
    with zipfile.ZipFile(kmz) as zf:
        wpml = zf.read("wpmz/waylines.wpml")
    assert b"<wpml:droneEnumValue>99<" in wpml and b"<wpml:droneSubEnumValue>0<" in wpml
    assert b"<wpml:executeRCLostAction>hover<" in wpml
