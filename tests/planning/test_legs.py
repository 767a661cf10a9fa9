"""On-demand leg times against the dense matrix: the same entries, the same greedy, the same
objective for the same route; the search on them keeps its deadline and its seed (issue 17 item 4).
"""

from __future__ import annotations

import importlib
import time
import types

import numpy as np
import pytest
from shapely.geometry import Polygon, box

from lmpath.errors import ConfigError
from lmpath.params import PlannerParams
from lmpath.planning import PlanningProblem, build_problem, check_route, plan_route
from lmpath.planning.latency import extend, greedy_order
from lmpath.planning.legs import LegTimes, curve_order, greedy_order_lazy
from lmpath.planning.search import Neighbours
from lmpath.planning.solve import objective, solve_min_latency
from lmpath.types import SearchArea, Waypoints

from .conftest import FRAME, grid_waypoints, make_area

planners_mod = importlib.import_module("lmpath.planning.planners")
legs_mod = importlib.import_module("lmpath.planning.legs")
search_mod = importlib.import_module("lmpath.planning.search")
solve_mod = importlib.import_module("lmpath.planning.solve")


def _build(area: SearchArea, wp: Waypoints, **kw: float) -> PlanningProblem:
    return build_problem(
        wp, area, PlannerParams(**kw), speed_m_s=5.0, line_spacing_m=30.0, footprint_m=(30.0, 20.0)
    )


def _uniform(wp: Waypoints) -> Waypoints:
    return Waypoints(wp.xy, np.full(len(wp.xy), 1.0 / len(wp.xy)), FRAME.crs)


def _areas() -> dict[str, SearchArea]:
    return {
        "zone": make_area(box(0, 0, 300, 300), (box(100, 100, 200, 200),), (0.0, 0.0)),
        "l": make_area(
            Polygon([(0, 0), (300, 0), (300, 100), (100, 100), (100, 300), (0, 300)]), (), (5, 5)
        ),
        "margin": make_area(box(0, 0, 300, 200), (), (2.0, 2.0)),  # launch inside the margin
        "float32": make_area(box(0, 0, 2300, 2300), (), (0.0, 0.0)),  # > 2000 waypoints
    }


@pytest.mark.parametrize("which", ["zone", "l", "margin", "float32"])
def test_leg_times_are_the_dense_matrix_entries_bit_for_bit(which: str) -> None:
    area = _areas()[which]
    pr = _build(area, grid_waypoints(area, 25.0 if which != "float32" else 48.0), dwell_s=2.0)
    lt = pr.leg_model
    te, _, end = extend(pr.time_s, pr.weights, 0, False)
    assert end == lt.end and lt.shape == te.shape and lt.dtype is pr.dtype
    if which == "float32":
        assert pr.dtype is np.float32 and pr.m > 2000
        rows = np.r_[0:40, pr.m - 40 : pr.m + 2]  # the whole matrix would be 5 M entries
    else:
        rows = np.arange(pr.m + 2)
    if which in ("zone", "l"):
        assert len(pr.blocked.i) > 0  # routed legs are looked up, not computed straight
    cols = np.arange(pr.m + 2)
    got = lt[rows[:, None], cols[None, :]]
    assert got.dtype == te.dtype and np.array_equal(got, te[rows])
    assert np.array_equal(lt[np.ix_(rows[:5], cols[-7:])], te[np.ix_(rows[:5], cols[-7:])])
    assert float(lt[3, 0]) == float(te[3, 0]) and lt[end, 4] == 0.0 and lt[5, 5] == 0.0
    if which != "float32":
        assert np.array_equal(lt.row(7, cols[:-1], lt.routed_nodes()), te[7, :-1])
    assert lt.finite()


@pytest.mark.parametrize("which", ["zone", "l", "float32"])
@pytest.mark.parametrize("prior", ["gamma", "uniform"])
def test_lazy_greedy_is_the_dense_greedy(which: str, prior: str) -> None:
    area = _areas()[which]
    wp = grid_waypoints(area, 25.0 if which != "float32" else 48.0, seed=4)
    pr = _build(area, wp if prior == "gamma" else _uniform(wp))
    te, we, _ = extend(pr.time_s, pr.weights, 0, False)
    movable = np.arange(1, pr.m + 1)
    assert np.array_equal(
        greedy_order_lazy(pr.leg_model, we, 0, movable), greedy_order(te, we, 0, movable)
    )


def test_same_route_same_objective_on_the_matrix_and_on_demand() -> None:
    area = _areas()["zone"]
    pr = _build(area, grid_waypoints(area, 25.0))
    order = np.random.default_rng(1).permutation(np.arange(1, pr.m + 1))
    assert objective(pr.leg_model, pr.weights, order, 0, False) == objective(
        pr.time_s, pr.weights, order, 0, False
    )


def test_knn_lists_from_the_tree_are_the_nearest_by_leg_time() -> None:
    area = _areas()["margin"]
    pr = _build(area, grid_waypoints(area, 12.0))  # 400 > FULL_MAX nodes: granular lists
    movable = np.arange(1, pr.m + 1)
    nb = Neighbours(pr.leg_model, movable, 0)
    dense = Neighbours(extend(pr.time_s, pr.weights, 0, False)[0], movable, 0)
    sym = pr.time_s + pr.time_s.T
    np.fill_diagonal(sym, np.inf)
    for i in (0, 1, 57, pr.m):
        # the same set up to ties at the k-th value: every listed one is among the k + ties
        kth = np.sort(sym[i])[nb.knn.shape[1] - 1]
        assert (sym[i, nb.knn[i]] <= kth * (1 + 1e-9)).all()
        assert (sym[i, dense.knn[i]] <= kth * (1 + 1e-9)).all()
    assert (nb.knn[pr.m + 1] == 0).all()  # the end node's row stays the start


def test_curve_order_is_a_permutation_starting_near_the_point() -> None:
    xy = np.random.default_rng(0).uniform(0, 100, (500, 2))
    seq = curve_order(xy, np.array([0.0, 0.0]))
    assert sorted(seq.tolist()) == list(range(500))
    assert seq[0] == int(np.argmin(np.hypot(*xy.T)))
    assert len(curve_order(np.empty((0, 2)), np.zeros(2))) == 0


class _Clock:
    """A clock that moves ``tick`` seconds each time it is read."""

    def __init__(self, tick: float) -> None:
        self.now = 0.0
        self.tick = tick

    def perf_counter(self) -> float:
        self.now += self.tick
        return self.now


def test_greedy_out_of_time_appends_the_rest_along_the_curve(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    area = _areas()["l"]
    pr = _build(area, grid_waypoints(area, 10.0))
    te, we, _ = extend(pr.time_s, pr.weights, 0, False)
    movable = np.arange(1, pr.m + 1)
    clock = _Clock(1.0)
    monkeypatch.setattr(legs_mod, "time", types.SimpleNamespace(perf_counter=clock.perf_counter))
    got = greedy_order_lazy(pr.leg_model, we, 0, movable, deadline=2.5)  # 2 clock reads
    want = greedy_order(te, we, 0, movable)
    assert pr.m > 128 and sorted(got.tolist()) == movable.tolist()
    assert np.array_equal(got[:128], want[:128])  # read at steps 0, 64 and 128
    assert not np.array_equal(got, want)


@pytest.mark.parametrize("method", ["auto", "greedy"])
def test_search_on_demand_stops_at_its_deadline_on_a_ticking_clock(
    method: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    area = _areas()["margin"]
    pr = _build(area, grid_waypoints(area, 8.0))
    assert pr.m > 500
    clock = _Clock(0.001)
    fake = types.SimpleNamespace(perf_counter=clock.perf_counter)
    for mod in (legs_mod, search_mod, solve_mod):
        monkeypatch.setattr(mod, "time", fake)
    res = solve_min_latency(pr.leg_model, pr.weights, method=method, time_limit_s=0.2, seed=3)
    assert sorted(res.order.tolist()) == list(range(1, pr.m + 1))
    # the clock is read between steps; it went past the deadline by a few readings at most
    assert clock.now <= 0.2 + 0.02, clock.now
    assert res.objective == pytest.approx(objective(pr.time_s, pr.weights, res.order, 0, False))


def test_large_problems_plan_without_a_matrix_same_seed_same_route(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    area = _areas()["l"]
    pr = _build(area, grid_waypoints(area, 12.0))
    assert pr.m > search_mod.FULL_MAX  # granular neighbourhoods, k-d tree lists
    monkeypatch.setattr(legs_mod, "GREEDY_K0", 4)  # the tree query grows and falls back
    monkeypatch.setattr(type(pr), "lazy", property(lambda self: self.m > 100))
    params = PlannerParams(name="greedy", time_limit_s=60)  # greedy + 2-opt to its optimum
    a = plan_route(pr, params, started=time.perf_counter())
    assert "time_s" not in pr.__dict__ and "dist_m" not in pr.__dict__  # nothing dense
    b = plan_route(pr, params)
    assert np.array_equal(a.order, b.order) and a.expected_time_s == b.expected_time_s
    # GILS-RVND on its iteration limits: the same seed, the same sequence
    te, we, end = extend(pr.leg_model, pr.weights, 0, False)
    seq0 = np.r_[0, a.order + 1, end]
    runs = [
        search_mod.gils_rvnd(
            te,
            we,
            seq0,
            deadline=time.perf_counter() + 600,
            rng=np.random.default_rng(7),
            max_restarts=2,
            ils_iterations=1,
        )
        for _ in range(2)
    ]
    assert np.array_equal(runs[0], runs[1])
    check_route(a, pr)  # builds the matrices to check against them
    seq = np.r_[0, a.order + 1]
    t = pr.time_s
    assert a.expected_time_s == pytest.approx(
        float(np.dot(pr.waypoints.p[a.order], np.cumsum(t[seq[:-1], seq[1:]])))
    )
    assert a.objective == objective(t, pr.weights, a.order + 1, 0, False)


def test_small_problems_never_take_the_on_demand_path(monkeypatch: pytest.MonkeyPatch) -> None:
    area = _areas()["zone"]
    pr = _build(area, grid_waypoints(area, 25.0))
    assert not pr.lazy

    def boom(self: LegTimes, problem: PlanningProblem) -> None:
        raise AssertionError("on-demand leg times below LAZY_ABOVE")

    monkeypatch.setattr(legs_mod.LegTimes, "__init__", boom)
    route = plan_route(pr, PlannerParams(time_limit_s=5, restarts=1), started=0.0)
    assert "time_s" in pr.__dict__ and len(route.order) == pr.m


def test_on_demand_times_refuse_what_they_cannot_serve() -> None:
    area = _areas()["l"]
    pr = _build(area, grid_waypoints(area, 25.0))
    for kw in ({"method": "paper-ilp"}, {"count_return": True}):
        with pytest.raises(ConfigError, match="on-demand leg times"):
            solve_min_latency(pr.leg_model, pr.weights, **kw)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="weights must have shape"):
        solve_min_latency(pr.leg_model, pr.weights[1:])
