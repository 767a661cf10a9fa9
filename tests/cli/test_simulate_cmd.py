from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from affine import Affine

from lmpath.geo.frame import LocalFrame
from lmpath.raster_io import write_geotiff
from lmpath.types import GeoRaster
from tests.cli.runner import run_cli
from tests.scenes import CRS, ORIGIN, write_field

FAST = ["--altitude", "30", "--time-limit", "0.3"]


def _classes(tmp: Path) -> Path:
    """Class raster on the field's grid: 12 cars (class 5) in the prior's hot corner, 4 elsewhere."""
    c = np.zeros((200, 300), np.uint8)
    for k in range(12):
        r, col = 15 + 12 * (k // 4), 210 + 20 * (k % 4)
        c[r : r + 2, col : col + 4] = 5
    for r, col in ((150, 40), (170, 100), (120, 60), (160, 250)):
        c[r : r + 2, col : col + 4] = 5
    return write_geotiff(
        tmp / "classes.tif", GeoRaster(c, Affine(1, 0, ORIGIN[0], 0, -1, ORIGIN[1] + 200), CRS)
    )


def test_simulate_with_class_raster_writes_json_and_report(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, heat = write_field(tmp_path)
    out = tmp_path / "out"
    args = [
        "simulate",
        str(plan),
        "--prior",
        str(heat),
        "--target-raster",
        str(_classes(tmp_path)),
        "--target-class",
        "5",
        "--planners",
        "min-time,threshold,budget,lawnmower,coverage-tsp",
        "--n-targets",
        "60",
        "--out",
        str(out),
        *FAST,
    ]
    code, stdout, err = run_cli(args, capsys)
    assert code == 0, err
    rec = json.loads((out / "simulation.json").read_text())
    assert rec["baseline"] == "coverage-tsp"
    assert set(rec["planners"]) == {"min-time", "threshold", "budget", "lawnmower", "coverage-tsp"}
    for p in rec["planners"].values():
        for key in (
            "mean_time_s",
            "median_time_s",
            "p90_time_s",
            "found_fraction",
            "win_rate_vs_baseline",
        ):
            assert key in p
        assert p["n_targets"] == 60
    mt, base = rec["planners"]["min-time"], rec["planners"]["coverage-tsp"]
    # 12 of the 16 cars sit where the prior is hot: the prior-guided route finds them sooner.
    assert mt["mean_time_s"] < base["mean_time_s"]
    assert mt["win_rate_vs_baseline"] > 0.5
    assert rec["targets"]["kind"] == "class-raster" and rec["targets"]["per"] == "object"
    assert rec["planner_settings"]["threshold"]["keep_mass"] == 0.9
    budget = rec["planner_settings"]["budget"]["budget_m"]
    assert budget == pytest.approx(0.5 * base["route_path_length_m"])
    assert rec["planners"]["budget"]["route_path_length_m"] <= budget + 1e-6
    page = (out / "report.html").read_text()
    assert "Planner comparison" in page and "min-time" in page
    assert "equally likely cells of" in page, "the report says how concentrated the prior is"
    assert "win rate vs coverage-tsp" in stdout


def test_simulate_with_points_is_seeded(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan, heat = write_field(tmp_path)
    frame = LocalFrame(CRS)
    rng = np.random.default_rng(0)
    xy = np.column_stack([rng.uniform(20, 280, 60), rng.uniform(20, 180, 60)])
    in_box = (np.abs(xy[:, 0] - 145) < 30) & (np.abs(xy[:, 1] - 105) < 30)
    in_circle = np.hypot(xy[:, 0] - 240, xy[:, 1] - 150) < 25
    xy = xy[~in_box & ~in_circle][:30] + ORIGIN
    xy = np.vstack([xy, [[ORIGIN[0] + 145, ORIGIN[1] + 105]]])  # inside the square no-fly zone
    ll = frame.to_wgs84(xy)
    feats = [
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": list(p)}}
        for p in ll.tolist()
    ]
    pts = tmp_path / "cars.geojson"
    pts.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    recs = []
    for run in ("a", "b"):
        args = [
            "simulate",
            str(plan),
            "--prior",
            str(heat),
            "--targets",
            str(pts),
            "--planners",
            "min-time,coverage-tsp",
            "--seed",
            "3",
            "--p-detect",
            "0.7",
            "--mode",
            "sweep",
            "--yaw",
            "heading",
            "--out",
            str(tmp_path / run),
            *FAST,
        ]
        code, _, err = run_cli(args, capsys)
        assert code == 0, err
        recs.append(json.loads((tmp_path / run / "simulation.json").read_text()))
    assert recs[0]["targets"]["n_outside_area_left_out"] == 1
    assert recs[0]["n_targets"] == 30
    assert recs[0]["flight"]["mode"] == "sweep" and recs[0]["flight"]["p_detect"] == 0.7
    assert recs[0]["flight"]["yaw"] == "heading"
    # Same seed, same targets and looks (the time-limited planners may still differ in wall time).
    assert recs[0]["targets"] == recs[1]["targets"]
    keys = ("mean_time_s", "median_time_s", "p90_time_s", "found_fraction", "mean_time_ci95_s")
    a, b = (r["planners"]["coverage-tsp"] for r in recs)
    assert [a[k] for k in keys] == [b[k] for k in keys]


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--planners", "min-time,teleport"], "unknown planner 'teleport'"),
        (["--target-class", "5"], "exactly one of --targets"),
        (["--target-raster", "{classes}"], "needs --target-class"),
        (["--target-raster", "{classes}", "--target-class", "9"], "class 9 has no pixels"),
        (["--target-raster", "{missing}", "--target-class", "5"], "missing.tif"),
        (
            ["--target-raster", "{classes}", "--target-class", "5", "--n-targets", "0"],
            "--n-targets",
        ),
        (
            ["--target-raster", "{classes}", "--target-class", "5", "--p-detect", "1.5"],
            "--p-detect",
        ),
        (["--targets", "{classes}"], "not JSON"),
    ],
)
def test_user_errors_are_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], needle: str
) -> None:
    plan, heat = write_field(tmp_path)
    classes = _classes(tmp_path)
    fill = {"{classes}": str(classes), "{missing}": str(tmp_path / "missing.tif")}
    extra = [fill.get(e, e) for e in extra]
    code, _, err = run_cli(
        ["simulate", str(plan), "--prior", str(heat), "--out", str(tmp_path / "o"), *FAST, *extra],
        capsys,
    )
    assert code == 2
    assert needle in err and len(err.strip().splitlines()) == 1


def test_simulate_fleet_mode_flies_every_mission_against_the_split_baseline(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 14: --uavs/--battery-s fly the fleet plan and the split coverage tour on one clock."""
    plan, heat = write_field(tmp_path)
    out = tmp_path / "fleet"
    args = [
        "simulate", str(plan), "--prior", str(heat), "--target-raster", str(_classes(tmp_path)),
        "--target-class", "5", "--n-targets", "40", "--uavs", "2", "--battery-s", "200",
        "--swap-s", "30", "--p-detect", "0.8", "--out", str(out), *FAST,
    ]  # fmt: skip
    code, stdout, err = run_cli(args, capsys)
    assert code == 0, err
    rec = json.loads((out / "simulation.json").read_text())
    assert rec["baseline"] == "split:coverage-tsp"
    assert set(rec["planners"]) == {"fleet:min-time", "split:coverage-tsp"}
    assert rec["fleet"]["uavs"] == 2 and rec["fleet"]["p_detect"] == 0.8
    assert rec["flight"]["p_detect"] == 0.8
    for p in rec["planners"].values():
        assert {m["uav"] for m in p["missions"]} == {1, 2}
        assert all(m["flight_time_s"] <= 200 + 1e-6 for m in p["missions"])
        assert p["n_targets"] == 40 and 0 < p["found_fraction"] <= 1
    assert "fleet:min-time" in stdout and not (out / "report.html").exists()


def test_simulate_help_says_per_pixel_is_for_area_classes(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, out, _ = run_cli(["simulate", "--help"], capsys)
    assert code == 0
    assert "'pixel' is meant for area classes" in " ".join(out.split())


def test_simulate_reports_the_found_fraction_over_the_seeable_targets(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the real-looking site (pockets, slivers): a coverage route finds every target a reachable
    # photo can see, not every target (the pocket behind the corridor is out of reach)
    from tests.sites import write_site

    plan, heat = write_site(tmp_path)
    everywhere = GeoRaster(
        np.ones((130, 170), np.uint8), Affine(2, 0, ORIGIN[0] - 20, 0, -2, ORIGIN[1] + 240), CRS
    )
    classes = write_geotiff(tmp_path / "classes.tif", everywhere)
    out = tmp_path / "out"
    args = [
        "simulate", str(plan), "--prior", str(heat), "--target-raster", str(classes),
        "--target-class", "1", "--per", "pixel", "--n-targets", "400",
        "--planners", "coverage-tsp,lawnmower", "--out", str(out),
        "--altitude", "20", "--time-limit", "0.5",
    ]  # fmt: skip
    code, stdout, err = run_cli(args, capsys)
    assert code == 0, err
    rec = json.loads((out / "simulation.json").read_text())
    assert 0 < rec["n_seeable_targets"] < rec["n_targets"] == 400
    for name in ("coverage-tsp", "lawnmower"):
        p = rec["planners"][name]
        assert p["found_fraction_seeable"] == 1.0
        assert p["found_fraction"] < 1.0
    assert "(100% of the seeable)" in stdout


def test_several_launches_fly_one_drone_each_from_its_own_launch(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 14: --launch repeated in simulate flies both plans from the same two launches."""
    from tests.scenes import _ll

    plan, heat = write_field(tmp_path)
    a, b = _ll(LocalFrame(CRS), [(20, 20), (280, 180)])
    out = tmp_path / "two"
    code, stdout, err = run_cli(
        ["simulate", str(plan), "--prior", str(heat), "--target-raster", str(_classes(tmp_path)),
         "--target-class", "5", "--n-targets", "40", "--launch", f"{a[0]},{a[1]}",
         "--launch", f"{b[0]},{b[1]}", "--out", str(out), *FAST],
        capsys,
    )  # fmt: skip
    assert code == 0, err
    rec = json.loads((out / "simulation.json").read_text())
    assert rec["launches"] == 2 and rec["baseline"] == "split:coverage-tsp"
    homes = np.array([[20.0, 20.0], [280.0, 180.0]])  # the launches in the field's frame
    for p in rec["planners"].values():
        assert {m["uav"] for m in p["missions"]} == {1, 2}
        assert p["n_targets"] == 40 and 0 < p["found_fraction"] <= 1
        for m in p["missions"]:  # each drone takes off from its own launch
            start = np.asarray(m["start_xy"]) - np.asarray(ORIGIN)
            np.testing.assert_allclose(start, homes[m["uav"] - 1], atol=0.5)
    assert "fleet:min-time" in stdout


def test_a_launch_outside_the_fence_is_named_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.scenes import _ll

    plan, heat = write_field(tmp_path)
    a, b = _ll(LocalFrame(CRS), [(20, 20), (600, 180)])
    code, _, err = run_cli(
        ["simulate", str(plan), "--prior", str(heat), "--target-raster", str(_classes(tmp_path)),
         "--target-class", "5", "--launch", f"{a[0]},{a[1]}", "--launch", f"{b[0]},{b[1]}",
         "--out", str(tmp_path / "o"), *FAST],
        capsys,
    )  # fmt: skip
    assert code == 2 and "launch 2 of 2" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
