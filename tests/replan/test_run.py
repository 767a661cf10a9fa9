"""Re-planning after half the mission was flown lowers the expected time of what is left."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lmpath.params import Params
from lmpath.pipeline import run_plan, write_outputs
from lmpath.planning.detection import expected_time_looks
from lmpath.replan.run import run_replan
from tests.cli.runner import run_cli, run_ok
from tests.scenes import write_field


def _params(p_detect: float) -> Params:
    p = Params().replace("survey", altitude_m=30.0)
    p = p.replace("planner", time_limit_s=5.0, restarts=2)
    return p.replace("fleet", p_detect=p_detect)


@pytest.mark.parametrize("p_detect", [1.0, 0.8])
def test_next_mission_beats_the_rest_of_the_old_one(tmp_path: Path, p_detect: float) -> None:
    plan, heat = write_field(tmp_path)
    first = run_plan(plan, "car", _params(1.0), prior=heat)
    write_outputs(first, tmp_path / "first")
    mission = tmp_path / "first" / "mission.plan"
    items = json.loads(mission.read_text())["mission"]["items"]
    photos = [k for k, it in enumerate(items) if it["command"] == 2000]
    half = len(photos) // 2
    reached = photos[half - 1]  # the first half of the photos were taken
    nxt, paths, n = run_replan(
        plan, tmp_path / "first" / "heatmap.tif", mission, _params(p_detect),
        tmp_path / "next", reached=reached,
    )  # fmt: skip
    assert n == half and paths["posterior"].is_file() and paths["mission"].is_file()
    # same lattice, so the old order's remainder can be priced under the posterior
    assert np.allclose(nxt.waypoints.xy, first.waypoints.xy)
    rest = first.route.order[half:]
    prob = nxt.problem
    seq = np.r_[0, rest + 1]
    arrive = np.cumsum(prob.time_s[seq[:-1], seq[1:]])
    if nxt.fleet is not None:
        nodes, when = nxt.fleet.plan.looks(prob.time_s)
        cells = nodes - 1
    else:
        cells, when = nxt.route.order, nxt.route.visit_times_s[nxt.route.order]
    # both priced as E[min(T, H)] at one horizon (the later end), a miss charged at H
    h = max(float(arrive[-1]), float(when.max()))
    remainder = expected_time_looks(rest, arrive, nxt.waypoints.p, p_detect, horizon_s=h)
    ours = expected_time_looks(cells, when, nxt.waypoints.p, p_detect, horizon_s=h)
    assert ours < remainder
    # photographed cells lost probability: they hold less than before, renormalised
    done = first.route.order[:half]
    assert nxt.waypoints.p[done].sum() < first.waypoints.p[done].sum()


def test_replan_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan, heat = write_field(tmp_path)
    common = ["--altitude", "30", "--time-limit", "1", "--restarts", "2"]
    run_ok(["plan", str(plan), "--target", "car", "--prior", str(heat), "--out",
            str(tmp_path / "a"), *common], capsys)  # fmt: skip
    out = run_ok(["replan", str(plan), "--prior", str(tmp_path / "a" / "heatmap.tif"), "--flown",
                  str(tmp_path / "a" / "mission.plan"), "--reached", "12", "--p-detect", "0.9",
                  "--uavs", "2", "--out", str(tmp_path / "b"), *common], capsys)  # fmt: skip
    assert "flown photos" in out and (tmp_path / "b" / "posterior.tif").is_file()
    s = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert s["search"]["uavs"] == 2 and s["search"]["p_detect"] == 0.9
    assert len(list((tmp_path / "b" / "missions").glob("uav*_sortie1.plan"))) == 2


def test_replan_from_two_launch_points(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from lmpath.geo.frame import LocalFrame
    from tests.scenes import CRS, _ll

    plan, heat = write_field(tmp_path)
    common = ["--altitude", "30", "--time-limit", "1", "--restarts", "2"]
    run_ok(["plan", str(plan), "--target", "car", "--prior", str(heat), "--out",
            str(tmp_path / "a"), *common], capsys)  # fmt: skip
    a, b = _ll(LocalFrame(CRS), [(20, 20), (280, 180)])
    run_ok(["replan", str(plan), "--prior", str(tmp_path / "a" / "heatmap.tif"), "--flown",
            str(tmp_path / "a" / "mission.plan"), "--reached", "12", "--launch", f"{a[0]},{a[1]}",
            "--launch", f"{b[0]},{b[1]}", "--out", str(tmp_path / "b"), *common], capsys)  # fmt: skip
    homes = {
        tuple(json.loads(f.read_text())["mission"]["plannedHomePosition"][:2])
        for f in (tmp_path / "b" / "missions").glob("uav*_sortie1.plan")
    }
    assert len(homes) == 2


def _photos(tmp_path: Path, xy: list[tuple[float, float]]) -> Path:
    from lmpath.geo.frame import LocalFrame
    from tests.scenes import CRS, _ll

    pts = _ll(LocalFrame(CRS), xy) if xy else []
    feats = [{"type": "Feature", "geometry": {"type": "Point", "coordinates": [lon, lat]},
              "properties": {}} for lat, lon in pts]  # fmt: skip
    f = tmp_path / "photos.geojson"
    f.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    return f


def test_photos_of_another_area_are_an_error_naming_the_record(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, heat = write_field(tmp_path)
    far = _photos(tmp_path, [(5000.0, 5000.0), (5040.0, 5000.0)])  # 5 km off the 300 m field
    args = ["replan", str(plan), "--prior", str(heat), "--flown", str(far), "--out"]
    code, _, err = run_cli([*args, str(tmp_path / "o"), "--time-limit", "1"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "photos.geojson" in err and "none of its 2 photos touches the fence" in err
    assert not (tmp_path / "o").exists()  # refused before anything was written


def test_photos_off_the_fence_and_no_photos_are_warnings(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, heat = write_field(tmp_path)
    args = ["replan", str(plan), "--prior", str(heat), "--altitude", "30", "--time-limit", "1"]
    some = _photos(tmp_path, [(100.0, 100.0), (5000.0, 5000.0)])
    code, _, err = run_cli([*args, "--flown", str(some), "--out", str(tmp_path / "a")], capsys)
    assert code == 0 and "1 of 2 photos lie outside the fence" in err, err
    s = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert any("outside the fence" in w for w in s["warnings"])
    assert s["prior"]["source"] == str(tmp_path / "a" / "posterior.tif")
    none = _photos(tmp_path, [])
    code, _, err = run_cli([*args, "--flown", str(none), "--out", str(tmp_path / "b")], capsys)
    assert code == 0 and "no photo was taken" in err, err


def test_replan_outputs_are_checked_first_and_swapped_in_as_one_set(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, heat = write_field(tmp_path)
    (tmp_path / "afile").write_text("mine")
    some = _photos(tmp_path, [(100.0, 100.0)])
    args = ["replan", str(plan), "--prior", str(heat), "--flown", str(some), "--time-limit", "1"]
    code, _, err = run_cli([*args, "--out", str(tmp_path / "afile" / "x")], capsys)
    assert code == 2 and "is a file, not a folder" in err and "Traceback" not in err, err
    # a run that fails after the posterior leaves no posterior.tif of its own in --out
    code, _, err = run_cli([*args, "--planner", "nope", "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and not (tmp_path / "o" / "posterior.tif").exists(), err
    run_ok([*args, "--out", str(tmp_path / "o")], capsys)
    listed = (tmp_path / "o" / ".lmpath-outputs").read_text()
    assert "posterior.tif" in listed and "mission.plan" in listed


def test_replan_into_the_flown_run_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, heat = write_field(tmp_path)
    common = ["--altitude", "30", "--time-limit", "1", "--restarts", "2"]
    run_ok(["plan", str(plan), "--target", "car", "--prior", str(heat), "--out",
            str(tmp_path / "a"), *common], capsys)  # fmt: skip
    prior, flown = tmp_path / "a" / "heatmap.tif", tmp_path / "a" / "mission.plan"
    before = prior.read_bytes(), flown.read_bytes()
    # was: the posterior replaced the prior and the next mission the flown one
    code, _, err = run_cli(["replan", str(plan), "--prior", str(prior), "--flown", str(flown),
                            "--reached", "12", "--out", str(tmp_path / "a"), *common], capsys)  # fmt: skip
    assert code == 2 and "is part of the output set this run replaces" in err, err
    assert (prior.read_bytes(), flown.read_bytes()) == before
