from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import rasterio
import shapely
from affine import Affine

from lmpath.errors import ConfigError, PlanFileError
from lmpath.params import Params
from lmpath.pipeline import run_plan, write_outputs
from lmpath.raster_io import read_geotiff, write_geotiff
from lmpath.types import GeoRaster
from tests.scenes import write_antimeridian_plan, write_field


def test_prior_file_run_writes_the_contract(tmp_path: Path) -> None:
    plan, heat = write_field(tmp_path)
    params = Params().replace("survey", altitude_m=30.0).replace("planner", name="greedy")
    outcome = run_plan(plan, "car", params, prior=heat)
    paths = write_outputs(outcome, tmp_path / "out", input_plan=plan)
    assert {p.name for p in paths.values()} == {
        "mission.plan",
        "heatmap.tif",
        "waypoints.geojson",
        "route.geojson",
        "overview.png",
        "summary.json",
    }
    with rasterio.open(paths["heatmap"]) as ds:
        h = ds.read(1)
        assert ds.dtypes[0] == "float32" and ds.crs is not None
    assert h.sum() == pytest.approx(1.0, abs=1e-4)
    # No mass inside the no-fly zones or outside the fence.
    area = outcome.area
    assert h.shape == outcome.mask.shape and not h[~outcome.mask].any()
    assert (
        h[95, 145] == 0 and h[0, 0] == 0 and h[20, 250] > 0
    )  # no-fly box, outside fence, hot corner
    wp = json.loads(paths["waypoints"].read_text())
    ps = np.array([f["properties"]["p"] for f in wp["features"]])
    assert ps.sum() == pytest.approx(1.0) and len(ps) == outcome.waypoints.xy.shape[0]
    xy = outcome.waypoints.xy
    assert shapely.contains_xy(area.area, xy[:, 0], xy[:, 1]).all()
    # The north-east corner holds the mass: its waypoints must carry most of p.
    ne = (xy[:, 0] > area.launch_xy[0] + 180) & (xy[:, 1] > area.launch_xy[1] + 110)
    assert ps[ne].sum() > 0.6
    route = json.loads(paths["route"].read_text())
    coords = route["features"][0]["geometry"]["coordinates"]
    launch_ll = outcome.area.frame.to_wgs84(area.launch_xy.reshape(1, 2))[0]
    assert coords[0] == pytest.approx(list(launch_ll), abs=1e-7)
    s = json.loads(paths["summary"].read_text())
    for key in (
        "target",
        "labels",
        "n_waypoints",
        "planner",
        "expected_time_to_find_s",
        "path_length_m",
        "stage_seconds",
        "objective",
        "bound",
        "gap",
        "solver_seconds",
    ):
        assert key in s, key
    assert s["planner"] == "greedy" and s["n_waypoints"] == len(ps) and s["labels"] == []
    assert s["prior_effective_cells"] == pytest.approx(1.0 / np.sum(ps**2), rel=1e-6)
    assert 1.0 <= s["prior_effective_cells"] < 0.6 * len(ps)  # the mass sits in one corner
    mission = json.loads(paths["mission"].read_text())
    assert mission["fileType"] == "Plan" and mission["mission"]["items"][-1]["command"] == 20


def test_same_seed_same_mission(tmp_path: Path) -> None:
    plan, heat = write_field(tmp_path)
    params = Params().replace("survey", altitude_m=30.0)
    a = run_plan(plan, "car", params, prior=heat)
    b = run_plan(plan, "car", params, prior=heat)
    np.testing.assert_array_equal(a.route.order, b.route.order)
    assert a.mission == b.mission


def test_needs_exactly_one_source(tmp_path: Path) -> None:
    plan, heat = write_field(tmp_path)
    with pytest.raises(ConfigError, match="exactly one"):
        run_plan(plan, "car", Params())
    with pytest.raises(ConfigError, match="exactly one"):
        run_plan(plan, "car", Params(), imagery="x.tif", prior=heat)


@pytest.mark.parametrize(
    ("planner", "fleet", "named"),
    [
        ("coverage-tsp", {"uavs": 2}, "--uavs 2"),
        ("lawnmower", {"battery_s": 300.0}, "--battery-s 300"),
        ("threshold", {"launches": ((47.0, 8.0), (47.001, 8.001))}, "--launch (2 points)"),
        ("budget", {"p_detect": 0.8, "uavs": 3}, "--uavs 3 and --p-detect 0.8"),
    ],
)
def test_fleet_options_with_another_planner_are_refused_before_any_work(
    tmp_path: Path, planner: str, fleet: dict[str, object], named: str
) -> None:
    # the plan file does not exist: the refusal comes before it is read
    params = Params().replace("planner", name=planner).replace("fleet", **fleet)
    with pytest.raises(ConfigError) as err:
        run_plan(tmp_path / "absent.plan", "car", params, prior=tmp_path / "absent.tif")
    msg = str(err.value)
    assert named in msg and f"the {planner} planner" in msg and "--planner min-time" in msg
    # min-time with the same options gets past the check (to the missing plan file)
    with pytest.raises(PlanFileError):
        run_plan(tmp_path / "absent.plan", "car", params.replace("planner", name="min-time"),
                 prior=tmp_path / "absent.tif")  # fmt: skip


def test_never_overwrites_input(tmp_path: Path) -> None:
    plan, heat = write_field(tmp_path)
    outcome = run_plan(plan, "car", Params().replace("planner", name="greedy"), prior=heat)
    plan.rename(tmp_path / "mission.plan")
    with pytest.raises(PlanFileError):
        write_outputs(outcome, tmp_path, input_plan=tmp_path / "mission.plan")


@pytest.mark.parametrize(("value", "word"), [(np.inf, "infinite"), (-0.5, "negative")])
def test_a_prior_with_bad_values_is_refused(tmp_path: Path, value: float, word: str) -> None:
    plan, heat = write_field(tmp_path)
    raster = read_geotiff(heat)
    data = raster.data.copy()
    data[100:103, 100:104] = value  # 12 pixels inside the fence
    bad = write_geotiff(tmp_path / "bad.tif", raster.with_data(data))
    with pytest.raises(ConfigError, match=f"bad.tif: the prior holds 12 {word} pixel"):
        run_plan(plan, "car", Params().replace("planner", name="greedy"), prior=bad)


def test_nan_prior_pixels_are_no_probability_with_a_warning(tmp_path: Path) -> None:
    plan, heat = write_field(tmp_path)
    raster = read_geotiff(heat)
    data = raster.data.copy()
    data[:100, :] = np.nan  # the north half
    nan = write_geotiff(tmp_path / "nan.tif", raster.with_data(data))
    outcome = run_plan(plan, "car", Params().replace("planner", name="greedy"), prior=nan)
    assert any("30000 of 60000 prior pixels (50 %) are NaN" in w for w in outcome.warnings)
    heat_out = np.asarray(outcome.heatmap.data)
    assert np.isfinite(heat_out).all() and abs(float(heat_out.sum()) - 1) < 1e-4


def test_options_the_planner_ignores_are_warned_about(tmp_path: Path) -> None:
    plan, heat = write_field(tmp_path)
    params = Params().replace("planner", name="greedy", budget_m=100.0, tsp_solver="fast-tsp")
    outcome = run_plan(plan, "car", params, prior=heat)
    assert outcome.warnings[:2] == (
        "--budget-m ([planner] budget_m) is ignored by the greedy planner",
        "--tsp-solver ([planner] tsp_solver) is ignored by the greedy planner",
    )
    used = run_plan(
        plan, "car", params.replace("planner", name="budget", tsp_solver="auto"), prior=heat
    )
    assert not any("ignored" in w for w in used.warnings)


def test_a_weak_target_match_reaches_summary_json(tmp_path: Path) -> None:
    from lmpath.demo import make_town, write_town
    from lmpath.errors import LabelError
    from lmpath.pipeline import summary

    scene = write_town(make_town(0, size_m=(300.0, 300.0)), tmp_path / "scene")
    params = Params().replace("planner", name="greedy").replace("labels", similarity="string")
    outcome = run_plan(scene["plan"], "qwertyuiop", params, imagery=str(scene["image"]))
    assert any(
        "no close match for the target 'qwertyuiop'" in w for w in summary(outcome)["warnings"]
    )
    with pytest.raises(LabelError, match="nothing in the offline label table matches"):
        run_plan(scene["plan"], "qqqq", params, imagery=str(scene["image"]))


def test_a_prior_away_from_the_fence_names_the_file(tmp_path: Path) -> None:
    plan, heat = write_field(tmp_path)
    raster = read_geotiff(heat)
    far = Affine.translation(50_000, 0) @ raster.transform  # 50 km east
    away = write_geotiff(tmp_path / "away.tif", GeoRaster(raster.data, far, raster.crs))
    with pytest.raises(ConfigError, match=r"away\.tif: the prior raster holds no valid pixel"):
        run_plan(plan, "car", Params().replace("planner", name="greedy"), prior=away)


def test_a_web_mosaic_across_the_antimeridian_warps_whole(tmp_path: Path) -> None:
    from lmpath.geo.area import build_search_area
    from lmpath.geo.rasterize import area_mask
    from lmpath.imagery.mercator import ORIGIN_M, lonlat_to_mercator
    from lmpath.mission import read_plan
    from lmpath.pipeline import fence_bounds_lonlat, to_local_grid

    area = build_search_area(read_plan(write_antimeridian_plan(tmp_path)))
    assert area.frame.crs == "EPSG:32760"  # UTM 60 S, not the zone of the mean longitude 0
    west, _, east, north = fence_bounds_lonlat(area)
    assert 179.99 < west < 180 < east < 180.01
    # a 1 m EPSG:3857 mosaic from 300 m west of 180 to 300 m east of it, as `web_tiles` makes
    y_top = lonlat_to_mercator(180.0, north)[1] + 100
    t = Affine(1, 0, ORIGIN_M - 300, 0, -1, y_top)
    mosaic = GeoRaster(np.ones((800, 600), np.float32), t, "EPSG:3857")
    local = to_local_grid(mosaic, area)
    mask = area_mask(local, area.area)
    assert mask.sum() > 0.9 * area.area.area / local.pixel_area
    valid = np.ones_like(mask) if local.valid is None else local.valid
    assert valid[mask].all()  # east of 180 too, not only the west half


def test_a_target_in_emoji_writes_outputs_without_warnings(tmp_path: Path) -> None:
    plan, heat = write_field(tmp_path)
    outcome = run_plan(
        plan, "car \N{AUTOMOBILE}", Params().replace("planner", name="greedy"), prior=heat
    )
    paths = write_outputs(outcome, tmp_path / "out", input_plan=plan)  # warnings are errors here
    assert paths["overview"].stat().st_size > 0


def test_a_one_pixel_prior_gives_near_uniform_waypoints(tmp_path: Path) -> None:
    # issue 17 item 2: one 800 m pixel over the field used to give one waypoint p = 1
    from affine import Affine

    from lmpath.raster_io import write_geotiff
    from lmpath.types import GeoRaster
    from tests.scenes import CRS, ORIGIN

    plan, _ = write_field(tmp_path)
    one = GeoRaster(
        np.ones((1, 1), np.float32),
        Affine(800, 0, ORIGIN[0] - 300, 0, -800, ORIGIN[1] + 500),
        CRS,
    )
    heat = write_geotiff(tmp_path / "one.tif", one)
    params = Params().replace("survey", altitude_m=30.0).replace("planner", name="greedy")
    outcome = run_plan(plan, "car", params, prior=heat)
    p = outcome.waypoints.p
    assert len(p) > 30 and p.max() < 2.0 / len(p)
    assert any("coarser than the photo cells" in w for w in outcome.warnings)


@pytest.mark.parametrize("altitude", [15.0, 30.0, 60.0])
@pytest.mark.parametrize("margin", [5.0, 0.0])
def test_a_real_site_plans_and_accounts_for_what_it_cannot_see(
    tmp_path: Path, altitude: float, margin: float
) -> None:
    from tests.sites import write_site

    plan, heat = write_site(tmp_path)
    params = (
        Params()
        .replace("survey", altitude_m=altitude)
        .replace("planner", name="greedy", safety_margin_m=margin)
    )
    outcome = run_plan(plan, "car", params, prior=heat)
    s = json.loads(write_outputs(outcome, tmp_path / "out")["summary"].read_text())
    assert s["n_waypoints_visited"] == s["n_waypoints"] > 0
    assert s["cells_moved"] > 0
    assert 0.0 <= s["unreachable_mass"] < 0.3
    if margin == 0.0:  # nothing on this site is out of sight without a margin
        assert s["unreachable_cells"] == 0
    lost = [w for w in s["warnings"] if "cannot be photographed" in w]
    assert len(lost) == (1 if s["unreachable_cells"] else 0)
