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
from tests.cli.runner import run_ok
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
    nxt, post, n = run_replan(
        plan, tmp_path / "first" / "heatmap.tif", mission, _params(p_detect),
        tmp_path / "next", reached=reached,
    )  # fmt: skip
    assert n == half and post.is_file()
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
