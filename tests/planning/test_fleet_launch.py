"""Several launch points (issue 14): the travel model from each launch, exact check, sorties."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lmpath.errors import ConfigError
from lmpath.geo.area import build_search_area
from lmpath.geo.frame import LocalFrame
from lmpath.mission import parse_plan
from lmpath.params import FleetParams, Params, PlannerParams
from lmpath.planning import build_problem
from lmpath.planning.fleet import fleet_cost, solve_multi_latency
from lmpath.planning.fleet_exact import exact_multi_latency
from lmpath.planning.fleet_launch import drone_starts, launch_points, with_launches
from lmpath.planning.fleet_plan import plan_fleet
from lmpath.planning.fleet_route import plan_fleet_routes
from lmpath.planning.sorties import sortie_times
from lmpath.types import Waypoints
from tests.scenes import CRS, ORIGIN, _ll, field_plan

FRAME = LocalFrame(CRS)
FAR = (280.0, 180.0)  # the field's far corner (the plan's home is at 20, 20)


def _problem(n: int, seed: int = 0) -> tuple[object, object]:
    plan = parse_plan(field_plan())
    area = build_search_area(plan, frame=FRAME)
    rng = np.random.default_rng(seed)
    xy = np.array(ORIGIN) + np.c_[rng.uniform(30, 110, n), rng.uniform(20, 180, n)]
    p = rng.random(n) + 0.1
    wp = Waypoints(xy=xy, p=p / p.sum(), crs=CRS, cell_area_m2=np.full(n, 100.0))
    prob = build_problem(wp, area, PlannerParams(), speed_m_s=5.0, line_spacing_m=20.0,
                         footprint_m=(20.0, 15.0))  # fmt: skip
    return plan, prob


def _far_xy() -> np.ndarray:
    return np.array(ORIGIN) + np.array([FAR])


def test_legs_from_each_launch_are_the_one_launch_model_from_there() -> None:
    plan, prob = _problem(9)
    two = with_launches(prob, _far_xy())
    m = prob.m
    assert two.n_launches == 2 and two.launch_nodes.tolist() == [0, m + 1]
    assert two.time_s.shape == (m + 2, m + 2) and two.weights.shape == (m + 2,)
    assert two.weights[m + 1] == 0 and two.weights[1:-1].sum() == pytest.approx(1.0)
    # the same waypoints planned from the far corner alone: its launch row and column
    lon, lat = FRAME.to_wgs84(_far_xy())[0]
    area_far = build_search_area(plan, launch_lonlat=np.array([lon, lat]), frame=FRAME)
    far = build_problem(prob.waypoints, area_far, PlannerParams(), speed_m_s=5.0,
                        line_spacing_m=20.0, footprint_m=(20.0, 15.0))  # fmt: skip
    np.testing.assert_allclose(two.time_s[m + 1, 1 : m + 1], far.time_s[0, 1:], rtol=1e-12)
    np.testing.assert_allclose(two.time_s[1 : m + 1, m + 1], far.time_s[1:, 0], rtol=1e-12)
    np.testing.assert_allclose(two.time_s[: m + 1, : m + 1], prob.time_s, rtol=1e-12)
    # the far launch sits behind the square no-fly zone for some waypoints: a routed leg
    assert (two.dist_m[m + 1, 1 : m + 1] > np.hypot(*(prob.nodes_xy[1:] - _far_xy()).T) + 1).any()


def test_the_heuristic_with_two_launches_matches_the_exact_subset_dp() -> None:
    for seed in range(3):
        _, prob = _problem(8, seed)
        two = with_launches(prob, _far_xy())
        t, w, st = two.time_s, two.weights, two.launch_nodes
        ex = exact_multi_latency(t, w, st)
        got = solve_multi_latency(t, w, st, seed=seed, time_limit_s=20)
        assert got.objective == pytest.approx(ex.objective, rel=1e-9)
        assert fleet_cost(t, w, st, got.routes) == pytest.approx(got.objective)
        # each drone's route starts at its own launch: a worse plan swaps the launches
        assert ex.objective < fleet_cost(t, w, st[::-1], ex.routes) + 1e-9


def test_sorties_start_and_end_at_their_own_launch() -> None:
    _, prob = _problem(10, 1)
    two = with_launches(prob, _far_xy())
    t, w, st = two.time_s, two.weights, two.launch_nodes
    # every waypoint within reach of its nearer launch only: the routes must respect it
    trip = t[st] + t[:, st].T
    battery = 1.05 * float(trip[:, 1 : prob.m + 1].min(axis=0).max())
    assert (trip[:, 1 : prob.m + 1].max(axis=0) > battery).any()
    fp = plan_fleet(t, w, st, battery_s=battery, swap_s=30.0, time_limit_s=5, seed=0, restarts=2)
    assert fp.starts == tuple(st.tolist()) and fp.n_missions > 2
    for s, d, dur in zip(fp.starts, fp.sorties, fp.duration_s, strict=True):
        _, own, _ = sortie_times(t, s, d, 30.0)  # legs from and to this drone's launch
        np.testing.assert_allclose(own, dur)
        assert (dur <= battery * (1 + 1e-12)).all()
    seen = np.sort(np.concatenate([o for d in fp.sorties for o in d]))
    assert seen.tolist() == list(range(1, prob.m + 1))  # every waypoint once, no launch node


def test_missions_fly_from_their_launch_and_the_launches_are_checked() -> None:
    plan, prob = _problem(9)
    fleet = FleetParams(launches=((0.0, 0.0), (0.0, 0.0)), battery_s=150.0)
    fr = plan_fleet_routes(prob, PlannerParams(time_limit_s=3, restarts=2), fleet,
                           launches_xy=_far_xy())  # fmt: skip
    homes = {tuple(np.round(m.route.path_xy[0], 6)) for m in fr.missions}
    assert homes == {tuple(np.round(prob.nodes_xy[0], 6)), tuple(np.round(_far_xy()[0], 6))}
    for m in fr.missions:
        np.testing.assert_array_equal(m.route.path_xy[0], m.route.path_xy[-1])
        assert m.flight_time_s <= 150 + 1e-9
    area = build_search_area(plan, frame=FRAME)
    inside_box = _ll(FRAME, [(145, 105)])[0]  # the square no-fly zone
    outside = _ll(FRAME, [(400, 100)])[0]
    ok = launch_points(plan, area, [_ll(FRAME, [(20, 20)])[0], _ll(FRAME, [FAR])[0]])
    np.testing.assert_allclose(ok[1], _far_xy()[0], atol=1e-6)
    with pytest.raises(ConfigError, match=r"launch 2 of 3: .*inside no-fly zone 1"):
        launch_points(plan, area, [_ll(FRAME, [(20, 20)])[0], inside_box, outside])
    with pytest.raises(ConfigError, match=r"launch 3 of 3: .*outside the inclusion fence"):
        launch_points(plan, area, [_ll(FRAME, [(20, 20)])[0], _ll(FRAME, [FAR])[0], outside])


def test_drones_are_shared_out_over_the_launches() -> None:
    assert drone_starts(np.array([0, 7, 8]), 1).tolist() == [0, 7, 8]
    assert drone_starts(np.array([0, 7]), 2).tolist() == [0, 7]
    with pytest.raises(ConfigError, match="multiple of 2"):
        drone_starts(np.array([0, 7]), 3)


def test_launches_toml_key(tmp_path: Path) -> None:
    f = tmp_path / "p.toml"
    f.write_text("[fleet]\nlaunches = [[47.1, 8.2], [47.2, 8.3]]\n")
    p = Params.from_toml(f)
    assert p.fleet.launches == ((47.1, 8.2), (47.2, 8.3)) and p.fleet.active
    f.write_text("[fleet]\nlaunches = [[47.1]]\n")
    with pytest.raises(ConfigError, match="launches"):
        Params.from_toml(f)
    f.write_text("[fleet]\nlaunches = [[95.0, 8.0]]\n")
    with pytest.raises(ConfigError, match="launches"):
        Params.from_toml(f)
