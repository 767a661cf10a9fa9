from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.cli.runner import run_cli, run_ok
from tests.scenes import field_plan, write_field


def test_plan_with_prior(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan, heat = write_field(tmp_path)
    out = run_ok(
        [
            "plan",
            str(plan),
            "--target",
            "car",
            "--prior",
            str(heat),
            "--planner",
            "greedy",
            "--altitude",
            "30",
            "--out",
            str(tmp_path / "out"),
        ],
        capsys,
    )
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["planner"] == "greedy" and s["camera"]["altitude_m"] == 30
    assert "expected time to find" in out


def test_plan_with_a_hedged_prior(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan, heat = write_field(tmp_path)
    base = ["plan", str(plan), "--target", "car", "--prior", str(heat), "--altitude", "30"]
    sharp = run_ok([*base, "--planner", "greedy", "--out", str(tmp_path / "a")], capsys)
    run_ok(
        [*base, "--planner", "greedy", "--uniform-share", "0.5", "--out", str(tmp_path / "b")],
        capsys,
    )
    a, b = (json.loads((tmp_path / d / "summary.json").read_text()) for d in "ab")
    assert "expected time to find" in sharp
    assert b["prior"]["uniform_share"] == 0.5 and "uniform_share" not in a["prior"]
    # spreading half the mass evenly makes the waypoint probabilities flatter
    assert b["prior_effective_cells"] > a["prior_effective_cells"]
    code, _, err = run_cli([*base, "--uniform-share", "1.5", "--out", str(tmp_path / "c")], capsys)
    assert code == 2 and "uniform_share" in err


def test_plan_with_a_chosen_tsp_solver(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan, heat = write_field(tmp_path)
    args = ["plan", str(plan), "--target", "car", "--prior", str(heat), "--altitude", "30"]
    args += ["--planner", "coverage-tsp", "--tsp-solver", "fast-tsp", "--out", str(tmp_path / "o")]
    run_ok(args, capsys)
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["planner"] == "coverage-tsp" and s["n_waypoints_visited"] == s["n_waypoints"]
    assert s["tsp_solver"] == "fast-tsp"


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        ("{not json", "JSON"),
        (json.dumps({"fileType": "Mission"}), "fileType"),
        (
            json.dumps({**field_plan(), "geoFence": {"version": 2, "polygons": [], "circles": []}}),
            "inclusion",
        ),
        (json.dumps(field_plan(launch=(500.0, 500.0))), "outside"),
        (json.dumps(field_plan(launch=(145.0, 105.0))), "no-fly"),
    ],
)
def test_user_errors_are_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str, needle: str
) -> None:
    plan = tmp_path / "bad.plan"
    plan.write_text(content)
    _, heat = write_field(tmp_path)
    code, _, err = run_cli(
        ["plan", str(plan), "--target", "car", "--prior", str(heat), "--out", str(tmp_path / "o")],
        capsys,
    )
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "bad.plan" in lines[0], err


def test_bad_option_values(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan, heat = write_field(tmp_path)
    base = [
        "plan",
        str(plan),
        "--target",
        "car",
        "--prior",
        str(heat),
        "--out",
        str(tmp_path / "o"),
    ]
    for extra, needle in (
        (["--planner", "nope"], "choose one of"),
        (["--altitude", "-5"], "altitude"),
        (["--camera", "potato"], "camera"),
        (["--launch", "x"], "LAT,LON"),
        (["--tsp-solver", "concorde"], "tsp-solver"),
        (["--seed", "-1"], "seed must be >= 0, got -1"),  # was numpy's ValueError, a traceback
    ):
        code, _, err = run_cli(base + extra, capsys)
        assert code == 2 and needle in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize(
    ("planner", "needle"),
    [("threshold", "--keep-mass"), ("budget", "--budget-m"), ("nope", "choose one of")],
)
def test_a_planner_unknown_or_missing_its_option_is_refused_before_the_prior(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], planner: str, needle: str
) -> None:
    plan, _ = write_field(tmp_path)
    # the imagery does not exist: the planner's missing option must be named first, not after
    # the imagery, labels and segmentation have run (minutes on a large area)
    args = ["plan", str(plan), "--target", "car", "--imagery", str(tmp_path / "none.tif")]
    code, _, err = run_cli([*args, "--planner", planner, "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1, err


def test_console_script_exit_code(tmp_path: Path) -> None:
    bad = tmp_path / "x.plan"
    bad.write_text("[]")
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            "from lmpath.cli import main; main()",
            "plan",
            str(bad),
            "--target",
            "car",
            "--prior",
            str(bad),
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_plan_with_web_tiles_from_a_loopback_server(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.imagery.conftest import serve_tiles

    plan, _ = write_field(tmp_path)
    cache = tmp_path / "tiles"
    with serve_tiles() as server:
        args = [
            "plan",
            str(plan),
            "--target",
            "car",
            "--imagery",
            server.template,
            "--zoom",
            "17",
            "--tile-cache",
            str(cache),
            "--planner",
            "greedy",
            "--altitude",
            "30",
            "--out",
            str(tmp_path / "out"),
        ]
        run_ok(args, capsys)
        fetched = server.requests()
    assert fetched > 0 and any(cache.iterdir())
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["imagery"]["source"].startswith("http://127.0.0.1") and s["labels"]
    assert s["stage_seconds"]["imagery"] >= 0 and s["n_waypoints"] > 5


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux /proc")
def test_unwritable_outputs_are_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, heat = write_field(tmp_path)
    (tmp_path / "afile").write_text("")
    # the prior does not exist: an output check made first is what reports the error
    base = ["plan", str(plan), "--target", "car", "--prior", str(tmp_path / "none.tif")]
    for out in ("/proc/x", str(tmp_path / "afile" / "sub")):
        code, _, err = run_cli([*base, "--out", out], capsys)
        assert code == 2 and "--out" in err and "Traceback" not in err, err
        assert len(err.strip().splitlines()) == 1
    code, _, err = run_cli(
        [
            "tiles",
            str(plan),
            "--url",
            "http://127.0.0.1:9/{z}/{x}/{y}.png",
            "--out",
            "/proc/x/y.tif",
        ],
        capsys,
    )
    assert code == 2 and "cannot write in /proc" in err
    code, _, err = run_cli(
        ["prior", str(heat), "--labels", "road", "--out", "/proc/x/h.tif"], capsys
    )
    assert code == 2 and "cannot write in /proc" in err


def test_input_plan_is_refused_as_output_before_the_solve(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, _ = write_field(tmp_path)
    plan = plan.rename(tmp_path / "mission.plan")
    before = plan.read_bytes()
    args = ["plan", str(plan), "--target", "car", "--prior", str(tmp_path / "none.tif")]
    code, _, err = run_cli([*args, "--out", str(tmp_path)], capsys)
    assert code == 2 and "refusing to overwrite the input plan" in err
    assert plan.read_bytes() == before


def test_a_rerun_leaves_no_file_of_the_old_set(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, heat = write_field(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    # an old run's files: one the new run rewrites, one it does not write at all
    (out / "summary.json").write_text('{"old": true}')
    (out / "report.html").write_text("old")
    (out / "mine.txt").write_text("kept")
    args = ["plan", str(plan), "--target", "car", "--prior", str(heat), "--planner", "greedy"]
    run_ok([*args, "--out", str(out)], capsys)
    assert "old" not in json.loads((out / "summary.json").read_text())
    assert not (out / "report.html").exists() and (out / "mine.txt").read_text() == "kept"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["out", plan.name, heat.name])


def test_plan_on_a_real_site_reports_the_cells_left_out(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.sites import write_site

    plan, heat = write_site(tmp_path)
    args = ["plan", str(plan), "--target", "car", "--prior", str(heat), "--altitude", "20"]
    code, out, err = run_cli([*args, "--planner", "greedy", "--out", str(tmp_path / "out")], capsys)
    assert code == 0, err
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["unreachable_cells"] > 0 and 0 < s["unreachable_mass"] < 0.3
    assert f"{s['unreachable_cells']} cell(s) unreachable" in out
    assert err.count("cannot be photographed") == 1


def test_a_warning_is_printed_once_and_not_with_quiet(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from affine import Affine

    from lmpath.raster_io import write_geotiff
    from lmpath.types import GeoRaster
    from tests.scenes import CRS, ORIGIN

    plan, _ = write_field(tmp_path)
    # a plain grey image: no label anywhere, so the prior stage warns (a log line) and the run's
    # warnings (which the CLI prints with its result) hold the same message
    grey = np.full((240, 340, 3), 128, np.uint8)
    tr = Affine(1, 0, ORIGIN[0] - 20, 0, -1, ORIGIN[1] + 220)
    image = write_geotiff(tmp_path / "grey.tif", GeoRaster(grey, tr, CRS))
    args = ["plan", str(plan), "--target", "car", "--imagery", str(image), "--altitude", "30"]
    args += ["--time-limit", "1", "--budget-m", "100"]  # --budget-m: a warning only echoed
    code, _, err = run_cli([*args, "--out", str(tmp_path / "a")], capsys)
    assert code == 0, err
    assert err.count("empty prior") == 1, err  # was twice: the log line and the echo
    assert err.count("--budget-m ([planner] budget_m) is ignored") == 1, err
    code, _, err = run_cli(["-q", *args, "--out", str(tmp_path / "b")], capsys)
    assert code == 0 and "warning" not in err.lower(), err  # -q: only errors


def test_sigterm_while_writing_leaves_the_previous_set_and_no_staging_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import os
    import signal

    import lmpath.report

    plan, heat = write_field(tmp_path)
    args = ["plan", str(plan), "--target", "car", "--prior", str(heat), "--planner", "greedy"]
    args += ["--altitude", "30", "--out", str(tmp_path / "o")]
    run_ok(args, capsys)
    before = (tmp_path / "o" / "mission.plan").read_bytes()

    def killed(*a: object, **k: object) -> None:  # `kill PID` while the outputs are staged
        os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(lmpath.report, "write_overview", killed)
    code, _, err = run_cli([*args, "--seed", "3"], capsys)
    # was Python's silent death: the hidden .o.*.partial folder stayed beside --out
    assert code == 143 and err.strip().splitlines()[-1] == "lmpath: terminated", err
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []
    assert (tmp_path / "o" / "mission.plan").read_bytes() == before
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # restored after the run


def test_an_input_in_the_output_set_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan, heat = write_field(tmp_path)
    base = ["plan", str(plan), "--target", "car", "--planner", "greedy", "--altitude", "30"]
    run_ok([*base, "--prior", str(heat), "--out", str(tmp_path / "run")], capsys)
    prior = tmp_path / "run" / "heatmap.tif"
    before = prior.read_bytes()
    # planning again on the run's heatmap into the same --out would replace that input
    code, _, err = run_cli([*base, "--prior", str(prior), "--out", str(tmp_path / "run")], capsys)
    assert code == 2 and "the input" in err and "heatmap.tif" in err, err
    assert len(err.strip().splitlines()) == 1 and prior.read_bytes() == before
    # simulate over the run's own mission and heatmap: the same
    sim = ["simulate", str(tmp_path / "run" / "mission.plan"), "--prior", str(prior)]
    sim += ["--n-targets", "5", "--targets", str(tmp_path / "none.geojson")]
    code, _, err = run_cli([*sim, "--out", str(tmp_path / "run")], capsys)
    assert code == 2 and "is part of the output set" in err and prior.read_bytes() == before, err
