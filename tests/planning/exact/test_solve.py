from __future__ import annotations

import numpy as np
import pytest

from lmpath.planning.exact import solve, solve_exact
from lmpath.planning.exact._instance import check_instance, route_objective


@pytest.mark.parametrize("m", [0, 1, 5, 7, 8])
@pytest.mark.parametrize("count_return", [False, True])
def test_exact_matches_brute_force(instance, brute, m: int, count_return: bool) -> None:
    times, weights = instance(m, 40 + m, asymmetric=m == 7)
    res = solve_exact(times, weights, 0, count_return=count_return)
    assert res.method == "exact-dp"
    assert sorted(res.order.tolist()) == list(range(1, m + 1))
    assert res.objective == pytest.approx(brute(times, weights, 0, count_return))
    assert res.proven_optimal and res.bound == res.objective


@pytest.mark.parametrize("count_return", [False, True])
def test_exact_flow_branch_matches_brute_force(monkeypatch, instance, brute, count_return):
    monkeypatch.setattr(solve, "DP_AUTO_M", 0)
    times, weights = instance(7, 3)
    res = solve_exact(times, weights, 0, count_return=count_return)
    assert res.method == "exact-flow"
    assert res.objective == pytest.approx(brute(times, weights, 0, count_return))
    assert res.proven_optimal


def test_count_return_adds_the_tour_length() -> None:
    # a line 0 - 1 - 2: visiting 2 first costs more, but the return is the same tour either way
    times = np.array([[0, 1, 3], [1, 0, 2], [3, 2, 0]], dtype=float)
    weights = np.array([0.0, 0.5, 0.5])
    open_ = solve_exact(times, weights)
    closed = solve_exact(times, weights, count_return=True)
    assert open_.objective == pytest.approx(0.5 * 1 + 0.5 * 3)
    assert closed.objective == pytest.approx(open_.objective + 6.0)


def test_same_input_same_route(instance) -> None:
    times, weights = instance(9, 8)
    a = solve_exact(times, weights)
    b = solve_exact(times, weights)
    assert a.order.tolist() == b.order.tolist() and a.objective == b.objective


def test_warm_start_is_kept_when_time_runs_out(monkeypatch, instance) -> None:
    monkeypatch.setattr(solve, "DP_AUTO_M", 0)
    times, weights = instance(9, 9)
    warm = np.arange(9, 0, -1)
    res = solve_exact(times, weights, warm_start=warm, time_limit_s=1e-3)
    inst = check_instance(times, weights, 0)
    assert res.objective <= route_objective(inst, warm)
    assert res.bound is not None and res.bound <= res.objective
    assert sorted(res.order.tolist()) == list(range(1, 10))


def test_dp_time_limit_returns_heuristic_with_bound(instance) -> None:
    times, weights = instance(16, 1)
    res = solve_exact(times, weights, time_limit_s=1e-4)
    assert res.seconds < 5.0
    assert sorted(res.order.tolist()) == list(range(1, 17))
    assert res.bound is not None and res.gap is not None
    assert 0.0 < res.bound < res.objective and res.gap > 0.0


def test_flow_time_limit_returns_best_with_bound(monkeypatch, instance) -> None:
    monkeypatch.setattr(solve, "DP_AUTO_M", 0)
    times, weights = instance(22, 2)
    res = solve_exact(times, weights, time_limit_s=1.0)
    assert res.method == "exact-flow"
    assert res.seconds < 6.0
    assert sorted(res.order.tolist()) == list(range(1, 23))
    assert res.bound is not None and res.gap is not None
    assert 0.0 < res.bound < res.objective and res.gap > 0.0


def test_beyond_the_flow_range_returns_a_local_optimum(monkeypatch, caplog, instance) -> None:
    monkeypatch.setattr(solve, "DP_AUTO_M", 0)
    monkeypatch.setattr(solve, "FLOW_MAX_M", 8)
    times, weights = instance(10, 4)
    with caplog.at_level("WARNING", logger="lmpath"):
        res = solve_exact(times, weights, time_limit_s=5.0)
    assert res.method == "local-search" and res.gap is not None and res.gap > 0.0
    assert sorted(res.order.tolist()) == list(range(1, 11))
    assert "beyond the exact methods" in caplog.text
