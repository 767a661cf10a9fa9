from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from lmpath.cli import main
from tests.cli.runner import run_cli, run_ok


def test_small_demo_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "demo"
    run_ok(["demo", "--size", "300x220", "--time-limit", "2", "--out", str(out)], capsys)
    for name in (
        "mission.plan",
        "heatmap.tif",
        "waypoints.geojson",
        "route.geojson",
        "overview.png",
        "summary.json",
        "scene/demo.plan",
        "scene/image.tif",
        "scene/classes.tif",
        "scene/cars.geojson",
    ):
        assert (out / name).is_file(), name
    s = json.loads((out / "summary.json").read_text())
    assert s["target"] == "car" and [lab["label"] for lab in s["labels"]][:2] == [
        "parking lot",
        "road",
    ]
    assert s["n_waypoints"] > 10 and s["expected_time_to_find_s"] > 0
    assert (out / "overview.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_size_is_user_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["demo", "--size", "big", "--out", str(tmp_path)])
    assert exc.value.code == 2 and "--size" in capsys.readouterr().err


def test_a_demo_size_over_the_pixel_cap_names_the_limit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = run_cli(["demo", "--size", "4000x4000", "--out", str(tmp_path / "d")], capsys)
    assert code == 2 and "--size 4000x4000 is too large" in err and "10 km^2" in err
    assert "gsd_m" not in err  # the demo has no such option


def test_a_demo_size_that_would_take_many_minutes_is_refused_up_front(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # issue 17: 3000x3000 passed the documented range and ran past 10 minutes
    code, _, err = run_cli(["demo", "--size", "3000x3000", "--out", str(tmp_path / "d")], capsys)
    assert code == 2 and "too large for the demo" in err
    assert "~13,689 prior windows" in err and "4.5 km^2" in err and "lmpath plan" in err
    assert not (tmp_path / "d").exists()


def test_off_a_terminal_the_demo_logs_its_stages_and_progress(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from lmpath import progress

    monkeypatch.setattr(progress, "QUIET_S", 0.0)  # every stage counts as long here
    args = ["demo", "--size", "300x220", "--time-limit", "2", "--out", str(tmp_path / "d")]
    code, _, err = run_cli(args, capsys)
    assert code == 0, err
    for stage in ("plan", "imagery", "labels", "prior", "waypoints", "route", "mission"):
        assert f"stage {stage}: done in " in err
    # the prior segments a row of windows at a time, so steps are a row's share (here 20 %)
    steps = [int(m) for m in re.findall(r"windows: (\d+) %", err)]
    assert steps and steps[-1] == 100 and any(0 < s < 100 for s in steps), err
    assert steps == sorted(steps)
    code, _, err = run_cli(["-q", *args], capsys)
    assert code == 0 and "stage" not in err


def _scratch(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


def test_the_demo_scene_is_part_of_the_output_set(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from lmpath.atomic import MANIFEST

    out = tmp_path / "demo"
    base = ["demo", "--size", "300x220", "--time-limit", "2", "--out", str(out)]
    run_ok([*base, "--seed", "0"], capsys)
    first = (out / "scene" / "cars.geojson").read_bytes()
    assert "scene" in (out / MANIFEST).read_text().split()
    run_ok([*base, "--seed", "1"], capsys)  # a rerun replaces the scene with the mission
    second = (out / "scene" / "cars.geojson").read_bytes()
    assert second != first
    plan = json.loads((out / "scene" / "demo.plan").read_text())
    assert plan["fileType"] == "Plan"
    assert _scratch(tmp_path) == []  # no staging or scene scratch folder left beside --out


def test_a_failed_demo_leaves_no_scene_behind(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from lmpath import pipeline
    from lmpath.errors import PlanningError

    def fail(*args: object, **kwargs: object) -> None:
        raise PlanningError("no route today")

    monkeypatch.setattr(pipeline, "run_plan", fail)
    out = tmp_path / "demo"
    code, _, err = run_cli(["demo", "--size", "300x220", "--out", str(out)], capsys)
    assert code == 2 and "no route today" in err
    assert not out.exists() or not (out / "scene").exists()
    assert _scratch(tmp_path) == []
