"""The subject stage in a plan: ring x context, the ring alone, fence mass, params and CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from lmpath.errors import ConfigError
from lmpath.params import Params
from lmpath.pipeline import run_plan, summary
from lmpath.subjects import get_profile
from tests.cli.runner import run_cli, run_ok
from tests.scenes import field_plan, write_field

GREEDY = Params().replace("survey", altitude_m=30.0).replace("planner", name="greedy")


def _ipp_latlon(plan: Path, dx: float, dy: float) -> tuple[float, float]:
    """(lat, lon) of the point (dx, dy) metres from the field's launch point."""
    from lmpath.geo.area import build_search_area
    from lmpath.mission import read_plan

    area = build_search_area(read_plan(plan))
    lon, lat = area.frame.to_wgs84((area.launch_xy + np.array([dx, dy])).reshape(1, 2))[0]
    return float(lat), float(lon)


def test_ring_alone_puts_mass_near_the_ipp_and_reports_the_fence_mass(tmp_path: Path) -> None:
    plan = tmp_path / "field.plan"
    plan.write_text(json.dumps(field_plan()))
    params = GREEDY.replace("subject", name="hiker")
    outcome = run_plan(plan, "person", params)
    info = summary(outcome)["prior"]["subject"]
    assert (
        info["name"] == "hiker" and info["context"] == "none" and info["ipp_from"] == "launch point"
    )
    assert any("launch point is taken as the IPP" in w for w in outcome.warnings)
    # the whole field lies inside the innermost ring (0.64 km): its mass is area x 25 % / ring area
    q25 = get_profile("hiker").ring("flat", "temperate").quartiles_km[0] * 1000
    expect = outcome.area.area.area * 0.25 / (math.pi * q25**2)
    assert info["fence_mass_of_ring"] == pytest.approx(expect, rel=0.02)
    assert any("holds" in w and "distance ring" in w for w in outcome.warnings)


def test_ring_times_context_follows_the_ipp(tmp_path: Path) -> None:
    plan, heat = write_field(tmp_path)
    base = run_plan(plan, "car", GREEDY, prior=heat)
    # IPP 700 m west of the launch, lognormal ring: the west of the field gains mass
    params = GREEDY.replace(
        "subject", name="dementia", ipp=_ipp_latlon(plan, -700.0, 0.0), ring_model="lognormal"
    )
    ring = run_plan(plan, "car", params, prior=heat)
    xy = ring.waypoints.xy
    west = xy[:, 0] < ring.area.launch_xy[0] + 100
    assert ring.waypoints.p[west].sum() > base.waypoints.p[west].sum()
    info = summary(ring)["prior"]["subject"]
    assert info["context"] == "prior" and info["ipp_from"] == "--ipp"
    assert info["ipp_lat_lon"] == pytest.approx(list(params.subject.ipp), abs=1e-6)
    # context weight 0: the ring alone on the prior's grid, whatever the prior says
    flat = run_plan(plan, "car", params.replace("subject", context_weight=0.0), prior=heat)
    ne = (xy[:, 0] > ring.area.launch_xy[0] + 180) & (xy[:, 1] > ring.area.launch_xy[1] + 110)
    assert flat.waypoints.p[ne].sum() < ring.waypoints.p[ne].sum()


def test_target_word_names_the_subject(tmp_path: Path) -> None:
    plan, heat = write_field(tmp_path)
    outcome = run_plan(plan, "missing child", GREEDY, prior=heat)
    info = outcome.prior_info["subject"]
    assert info["name"] == "child" and info["source"] == "target word"
    assert "subject" not in run_plan(plan, "car", GREEDY, prior=heat).prior_info


def test_image_prior_uses_find_location_labels(tmp_path: Path) -> None:
    from lmpath.demo import make_town, write_town

    town = write_town(make_town(1, size_m=(300.0, 200.0), gsd_m=1.0), tmp_path / "town")
    outcome = run_plan(town["plan"], "lost hiker", GREEDY, imagery=str(town["image"]))
    s = summary(outcome)
    assert s["label_source"] == "isrid-find-locations" and s["labels"][0]["label"] == "trail"
    assert s["prior"]["subject"]["context"] == "prior"
    # --labels still wins over the subject's labels
    params = GREEDY.replace("labels", override=("road",))
    s2 = summary(run_plan(town["plan"], "lost hiker", params, imagery=str(town["image"])))
    assert [lab["label"] for lab in s2["labels"]] == ["road"]


def test_no_prior_and_no_subject_is_still_an_error(tmp_path: Path) -> None:
    plan = tmp_path / "field.plan"
    plan.write_text(json.dumps(field_plan()))
    with pytest.raises(ConfigError, match="exactly one"):
        run_plan(plan, "car", GREEDY)
    with pytest.raises(ConfigError, match="unknown subject profile 'yeti'"):
        run_plan(plan, "car", GREEDY.replace("subject", name="yeti"))


def test_subject_params_from_toml() -> None:
    p = Params.from_toml_text(
        "[subject]\nname = 'hunter'\nterrain = 'mountainous'\neco = 'dry'\nipp = [47.4, 8.5]\n"
    )
    assert p.subject.ipp == (47.4, 8.5) and p.subject.terrain == "mountainous"
    for bad in (
        "terrain = 'hilly'",
        "eco = 'arctic'",
        "ipp = [95.0, 8.0]",
        "ring_model = 'x'",
        "context_weight = 2.0",
    ):
        with pytest.raises(ConfigError, match=r"\[subject\]"):
            Params.from_toml_text(f"[subject]\n{bad}\n")


def test_cli_plan_with_subject(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan, heat = write_field(tmp_path)
    lat, lon = _ipp_latlon(plan, 50.0, 50.0)
    run_ok(
        [
            "plan",
            str(plan),
            "--target",
            "car",
            "--prior",
            str(heat),
            "--planner",
            "greedy",
            "--subject",
            "hiker",
            "--terrain",
            "mountainous",
            "--eco",
            "dry",
            "--ipp",
            f"{lat},{lon}",
            "--out",
            str(tmp_path / "o"),
        ],
        capsys,
    )
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["prior"]["subject"]["table_row"] == "hiker/dry/mountainous"
    assert 0 < s["prior"]["subject"]["fence_mass_of_ring"] < 0.01
    code, _, err = run_cli(
        [
            "plan",
            str(plan),
            "--target",
            "car",
            "--prior",
            str(heat),
            "--subject",
            "hiker",
            "--ipp",
            "91,8",
            "--out",
            str(tmp_path / "p"),
        ],
        capsys,
    )
    assert code == 2 and "--ipp out of range" in err and "Traceback" not in err
    assert np.isfinite(s["expected_time_to_find_s"])


def test_ring_times_map_context(tmp_path: Path) -> None:
    """The subject ring fuses with the map context alone (``--context map.osm``, no imagery)."""
    from lmpath.demo.wilderness import make_wilderness, write_wilderness

    wild = make_wilderness(2, size_m=(800.0, 600.0), gsd_m=2.0)
    files = write_wilderness(wild, tmp_path / "w")
    params = GREEDY.replace("survey", altitude_m=80.0).replace("subject", ipp=wild.ipp_latlon)
    outcome = run_plan(files["plan"], "lost hiker", params, context=str(files["map"]))
    s = summary(outcome)
    assert s["label_source"] == "isrid-find-locations"
    assert "context" in s["prior"]
    assert s["prior"]["subject"]["context"] == "map find shares"
    assert s["prior"]["subject"]["ipp_from"] == "--ipp"
    h = np.asarray(outcome.heatmap.data)
    assert h.sum() == pytest.approx(1.0, abs=1e-4) and not h[~outcome.mask].any()
