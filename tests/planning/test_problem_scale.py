"""The travel model in near-linear memory: lazy matrices equal the dense reference, float32 when
large, the memory estimate's refusal and the route stage's time limit (issue 17 item 4)."""

from __future__ import annotations

import importlib
import logging
import time

import numpy as np
import pytest
from shapely.geometry import Polygon, box

from lmpath.params import PlannerParams
from lmpath.planning import PlanningProblem, build_problem, plan_route
from lmpath.planning.search import Neighbours
from lmpath.planning.solve import solve_min_latency
from lmpath.types import SearchArea, Waypoints

from .conftest import FRAME, grid_waypoints, make_area

# the module, not the registry that lmpath.planning exports under the same name
planners_mod = importlib.import_module("lmpath.planning.planners")


def _build(area: SearchArea, wp: Waypoints, **kw: float) -> PlanningProblem:
    return build_problem(
        wp, area, PlannerParams(**kw), speed_m_s=5.0, line_spacing_m=30.0, footprint_m=(30.0, 20.0)
    )


def _reference(pr: PlanningProblem, dwell: float, turn: float) -> tuple[np.ndarray, np.ndarray]:
    """The dense travel model as the planner built it before (TravelGraph.node_distances)."""
    dist, _, _, ncorn = pr.graph.node_distances(pr.nodes_xy)
    leave = np.full(len(dist), dwell + turn)
    leave[0] = 0.0
    t = dist / pr.speed_m_s + leave[:, None] + turn * ncorn
    np.fill_diagonal(t, 0.0)
    return dist, t


@pytest.mark.parametrize("which", ["square", "l", "convex", "convex-out", "notch", "dent"])
def test_lazy_matrices_equal_the_dense_reference(
    which: str, square_area: SearchArea, l_area: SearchArea
) -> None:
    # convex: no zone and no pocket, so only legs with an end in the margin are tested; the
    # launch (2, 2) and a row of waypoints 3 m from the west edge lie in the 5 m margin
    convex = make_area(box(0, 0, 300, 200), (), (2.0, 2.0))
    out = make_area(box(0, 0, 300, 200), (), (-4.0, 60.0))  # launch outside the fence
    # a 6 m notch: every pair is tested
    notch = make_area(Polygon([(0, 0), (150, 6), (300, 0), (300, 200), (0, 200)]), (), (2.0, 2.0))
    # a 1 m dent: the inner fence is convex but the fence is not, so only legs with an end in
    # the margin are tested
    dent = make_area(Polygon([(0, 0), (150, 1), (300, 0), (300, 200), (0, 200)]), (), (2.0, 2.0))
    area = {
        "square": square_area,
        "l": l_area,
        "convex": convex,
        "convex-out": out,
        "notch": notch,
        "dent": dent,
    }[which]
    wp = grid_waypoints(area, 25.0)
    if which != "square" and which != "l":
        edge = np.column_stack([np.full(6, 3.0), np.linspace(20, 180, 6)])
        xy = np.vstack([wp.xy, edge])
        wp = Waypoints(xy, np.full(len(xy), 1 / len(xy)), FRAME.crs)
    pr = _build(area, wp, dwell_s=2.0, turn_penalty_s=1.5)
    dist, t = _reference(pr, 2.0, 1.5)
    assert pr.dtype is np.float64
    assert np.array_equal(pr.dist_m, dist)
    assert np.array_equal(pr.time_s, t)
    i, j = np.triu_indices(pr.m + 1, 1)
    assert np.array_equal(pr.leg_lengths(i, j), dist[i, j])
    assert np.array_equal(pr.leg_lengths(j, i), dist[j, i])
    assert not pr.dist_m.flags.writeable and not pr.time_s.flags.writeable


def test_only_blocked_legs_are_stored(square_area: SearchArea) -> None:
    pr = _build(square_area, grid_waypoints(square_area, 25.0))
    n = pr.m + 1
    dist, _ = _reference(pr, 0.0, 0.0)
    straight = np.isclose(
        dist, np.hypot(*(pr.nodes_xy[:, None] - pr.nodes_xy[None]).transpose(2, 0, 1))
    )
    bent = int((~straight)[np.triu_indices(n, 1)].sum())
    assert 0 < len(pr.blocked.i) < n * (n - 1) / 2
    assert len(pr.blocked.i) >= bent  # every routed leg is listed (a few listed ones are straight)
    assert "dist_m" not in pr.__dict__ and "time_s" not in pr.__dict__  # nothing dense yet


def test_min_time_never_builds_the_distance_matrix(square_area: SearchArea) -> None:
    pr = _build(square_area, grid_waypoints(square_area, 30.0))
    route = plan_route(pr, PlannerParams(time_limit_s=2, restarts=1))
    assert "time_s" in pr.__dict__ and "dist_m" not in pr.__dict__
    seq = np.r_[0, route.order + 1, 0]
    assert route.path_length_m == pytest.approx(float(pr.dist_m[seq[:-1], seq[1:]].sum()))


def test_large_problems_use_float32_and_match_float64() -> None:
    area = make_area(box(0, 0, 1400, 1400), (box(600, 600, 800, 800),), (0.0, 0.0))
    wp = grid_waypoints(area, 30.0)
    assert wp.xy.shape[0] > 2000
    pr = _build(area, wp)
    assert pr.dtype is np.float32 and pr.time_s.dtype == np.float32
    dist, t = _reference(pr, 0.0, 0.0)
    assert np.allclose(pr.dist_m, dist, rtol=1e-6, atol=1e-3)
    assert np.allclose(pr.time_s, t, rtol=1e-6, atol=1e-3)
    res = solve_min_latency(pr.time_s, pr.weights, method="greedy", time_limit_s=5)
    ref = solve_min_latency(t, pr.weights, method="greedy", time_limit_s=5)
    assert res.objective == pytest.approx(ref.objective, rel=1e-4)
    from lmpath.planning import check_route

    check_route(plan_route(pr, PlannerParams(name="greedy", time_limit_s=5)), pr)


def test_neighbour_lists_in_row_blocks_equal_the_full_matrix(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import lmpath.planning.search as search

    rng = np.random.default_rng(3)
    xy = rng.uniform(0, 1000, (400, 2))
    t = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) / 10 + rng.uniform(0, 1, (400, 400))
    movable = np.arange(1, 400)
    whole = Neighbours(t, movable, 0).knn
    monkeypatch.setattr(search, "KNN_CHUNK", 1000)  # two rows a block
    blocks = Neighbours(t, movable, 0).knn
    assert np.array_equal(np.sort(whole, axis=1), np.sort(blocks, axis=1))
    sub = t + t.T
    np.fill_diagonal(sub, np.inf)
    assert np.array_equal(np.sort(whole[5]), np.sort(np.argsort(sub[5])[:20]))


def test_route_stage_time_limit_covers_the_travel_model(
    square_area: SearchArea, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    pr = _build(square_area, grid_waypoints(square_area, 30.0))
    seen: list[float] = []
    real = planners_mod.solve_min_latency

    def spy(*a: object, **kw: object) -> object:
        seen.append(float(kw["time_limit_s"]))  # type: ignore[arg-type]
        return real(*a, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(planners_mod, "solve_min_latency", spy)
    params = PlannerParams(time_limit_s=20.0, restarts=1)
    plan_route(pr, params)
    plan_route(pr, params, started=time.perf_counter() - 12.0)  # 12 s already spent
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        plan_route(pr, params, started=time.perf_counter() - 30.0)
    assert seen[0] == 20.0
    assert 7.0 < seen[1] <= 8.0
    assert seen[2] == pytest.approx(20.0 * planners_mod.MIN_SOLVE_SHARE)
    assert "took" in caplog.text and "time limit" in caplog.text


def test_the_solver_end_node_needs_no_copy_of_the_time_matrix(square_area: SearchArea) -> None:
    from lmpath.planning.latency import extend

    pr = _build(square_area, grid_waypoints(square_area, 30.0))
    t, w = pr.time_s, pr.weights
    te, we, end = extend(t, w, 0, False)
    assert end == len(t) and te.shape == (end + 1, end + 1)
    assert np.shares_memory(te, t) and np.array_equal(te[:end, :end], t)
    assert not te[end].any() and not te[:, end].any() and we[end] == 0.0
    plain = np.array(t)  # an ordinary matrix, and the return counted: copies as before
    for args in ((plain, False), (t, True)):
        te2, _, _ = extend(args[0], w, 0, args[1])
        assert not np.shares_memory(te2, t) and np.array_equal(te2[:end, :end], t)
    assert np.array_equal(extend(t, w, 0, True)[0][:end, end], t[:, 0])
