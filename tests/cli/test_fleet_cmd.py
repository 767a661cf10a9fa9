"""``--uavs``, ``--battery-s``, ``--swap-s``, ``--p-detect`` on the demo town (issue 14)."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest

from lmpath.mission import read_plan
from tests.cli.runner import run_cli, run_ok

DEMO = ["demo", "--size", "300x220", "--time-limit", "3", "--restarts", "2"]


def test_two_drones_in_sorties_write_one_plan_per_mission(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "fleet"
    args = [*DEMO, "--uavs", "2", "--battery-s", "90", "--swap-s", "60", "--out", str(out)]
    run_ok(args, capsys)
    s = json.loads((out / "summary.json").read_text())
    ms = s["missions"]
    assert {m["uav"] for m in ms} == {1, 2}
    assert max(m["sortie"] for m in ms) >= 2  # 90 s batteries force several sorties
    assert not (out / "mission.plan").exists()  # several missions: only missions/
    for m in ms:
        f = out / m["file"]
        assert f.name == f"uav{m['uav']}_sortie{m['sortie']}.plan"
        read_plan(f)  # a valid .plan
        items = json.loads(f.read_text())["mission"]["items"]
        assert sum(it.get("command") == 2000 for it in items) == m["n_waypoints"]  # photos
        assert items[-1]["command"] == 20  # return to launch
        assert m["flight_time_s"] <= 90 + 1e-6
    assert s["search"]["uavs"] == 2 and s["search"]["battery_s"] == 90
    assert sum(m["n_waypoints"] for m in ms) == s["n_waypoints"]  # every cell photographed once
    assert sum(m["probability_covered"] for m in ms) == pytest.approx(1.0, abs=1e-5)
    geo = json.loads((out / "route.geojson").read_text())
    assert len(geo["features"]) == len(ms)
    assert [f["properties"]["mission"] for f in geo["features"]] == [
        Path(m["file"]).stem for m in ms
    ]
    # wall clock: a drone's next sortie takes off after the last one landed and the swap
    for uav in (1, 2):
        own = sorted((m for m in ms if m["uav"] == uav), key=lambda m: m["sortie"])
        for a, b in itertools.pairwise(own):
            assert b["takeoff_s"] == pytest.approx(
                a["takeoff_s"] + a["flight_time_s"] + 60, abs=1e-2
            )


def test_more_drones_find_sooner_and_one_drone_is_unchanged(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run_ok([*DEMO, "--out", str(tmp_path / "one")], capsys)
    run_ok([*DEMO, "--uavs", "3", "--out", str(tmp_path / "three")], capsys)
    one = json.loads((tmp_path / "one" / "summary.json").read_text())
    three = json.loads((tmp_path / "three" / "summary.json").read_text())
    assert "missions" not in one and (tmp_path / "one" / "mission.plan").is_file()
    assert not (tmp_path / "one" / "missions").exists()
    assert three["expected_time_to_find_s"] < 0.5 * one["expected_time_to_find_s"]


def test_fleet_options_are_checked(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for extra, word in (
        (["--p-detect", "1.5"], "p_detect"),
        (["--uavs", "0"], "uavs"),
        (["--battery-s", "-3"], "battery_s"),
        (["--uavs", "2", "--planner", "lawnmower"], "min-time"),
        (["--battery-s", "5"], "battery"),  # no waypoint is reachable and back in 5 s
    ):
        code, _, err = run_cli([*DEMO, *extra, "--out", str(tmp_path / "x")], capsys)
        assert code == 2 and word in err and "Traceback" not in err, (extra, err)


def test_export_formats_are_written_per_mission(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "fleet"
    run_ok([*DEMO, "--uavs", "2", "--export", "kml,waypoints", "--out", str(out)], capsys)
    for k in (1, 2):
        for suffix in (".kml", ".waypoints"):
            assert (out / "missions" / f"uav{k}_sortie1{suffix}").is_file()
    assert not (out / "mission.kml").exists()


def _two_launch_args(tmp_path: Path) -> list[str]:
    from lmpath.geo.frame import LocalFrame
    from tests.scenes import CRS, _ll, write_field

    plan, heat = write_field(tmp_path)
    a, b = _ll(LocalFrame(CRS), [(20, 20), (280, 180)])
    return ["plan", str(plan), "--target", "car", "--prior", str(heat), "--altitude", "30",
            "--time-limit", "3", "--restarts", "2",
            "--launch", f"{a[0]},{a[1]}", "--launch", f"{b[0]},{b[1]}"]  # fmt: skip


def test_two_launch_points_fly_one_drone_each_from_its_own(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "two"
    args = _two_launch_args(tmp_path)
    run_ok([*args, "--battery-s", "150", "--out", str(out)], capsys)
    s = json.loads((out / "summary.json").read_text())
    assert s["search"]["uavs"] == 2 and len(s["search"]["launches"]) == 2
    homes = {}
    for m in s["missions"]:
        plan = json.loads((out / m["file"]).read_text())["mission"]
        home = plan["plannedHomePosition"][:2]
        homes.setdefault(m["uav"], set()).add(tuple(round(x, 7) for x in home))
        assert m["flight_time_s"] <= 150 + 1e-6
    launches = {tuple(round(x, 7) for x in ll) for ll in s["search"]["launches"]}
    assert all(len(h) == 1 for h in homes.values())  # each drone always from one point
    assert set().union(*homes.values()) == launches  # ... and each from its own launch
    assert sum(m["n_waypoints"] for m in s["missions"]) == s["n_waypoints"]


def test_a_bad_second_launch_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from lmpath.geo.frame import LocalFrame
    from tests.scenes import CRS, _ll

    args = _two_launch_args(tmp_path)
    box = _ll(LocalFrame(CRS), [(145, 105)])[0]  # inside the square no-fly zone
    args[-1] = f"{box[0]},{box[1]}"
    code, _, err = run_cli([*args, "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "launch 2 of 2" in err and "no-fly zone" in err, err
    assert "Traceback" not in err
    code, _, err = run_cli([*args[:-1], "91,8", "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "--launch #2" in err, err


def test_p_detect_reports_its_look_model_and_repeats(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "pd"
    run_ok([*DEMO, "--p-detect", "0.8", "--out", str(out)], capsys)
    s = json.loads((out / "summary.json").read_text())["search"]
    assert s["p_detect"] == 0.8
    assert (s["detection_model"], s["repeat_looks"]) == ("footprint", "after")
    assert s["objective"].endswith("(J_inf)")


@pytest.mark.parametrize(
    ("extra", "named"),
    [
        (["--planner", "coverage-tsp", "--uavs", "2"], "--uavs 2"),
        (["--planner", "lawnmower", "--battery-s", "600"], "--battery-s 600"),
        (
            ["--planner", "threshold", "--launch", "47.0,8.0", "--launch", "47.001,8.001"],
            "--launch (2 points)",
        ),
        (["--planner", "greedy", "--p-detect", "0.8"], "--p-detect 0.8"),
    ],
)
def test_fleet_options_with_another_planner_are_one_line_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], named: str
) -> None:
    from tests.scenes import write_field

    plan, _ = write_field(tmp_path)
    out = tmp_path / "x"
    # the prior file does not exist: a late check would report that instead
    args = ["plan", str(plan), "--target", "car", "--prior", str(tmp_path / "absent.tif")]
    code, stdout, err = run_cli([*args, *extra, "--out", str(out)], capsys)
    planner = extra[1]
    assert code == 2 and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1, err
    assert named in err and f"the {planner} planner" in err and "--planner min-time" in err, err
    assert not out.exists() and not stdout


def test_simulate_fleet_mode_refuses_planners_it_does_not_fly(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.scenes import write_field

    plan, heat = write_field(tmp_path)
    base = ["simulate", str(plan), "--prior", str(heat), "--targets", str(tmp_path / "no.geojson"),
            "--uavs", "2", "--out", str(tmp_path / "s")]  # fmt: skip
    for extra, word in (
        (["--planners", "lawnmower,min-time"], "--planners lawnmower"),
        (["--baseline", "lawnmower"], "--baseline lawnmower"),
    ):
        code, _, err = run_cli([*base, *extra], capsys)
        assert code == 2 and word in err and "Traceback" not in err, (extra, err)
        assert not (tmp_path / "s").exists()


def test_demo_refuses_fleet_options_with_another_planner_before_the_town(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def no_town(*a: object, **k: object) -> None:
        raise AssertionError("the town was made before the options were checked")

    monkeypatch.setattr("lmpath.demo.make_town", no_town)
    out = tmp_path / "x"
    code, _, err = run_cli([*DEMO, "--uavs", "2", "--planner", "coverage-tsp", "--out", str(out)],
                           capsys)  # fmt: skip
    assert code == 2 and "the coverage-tsp planner" in err and "--uavs 2" in err, err
    assert not out.exists()
