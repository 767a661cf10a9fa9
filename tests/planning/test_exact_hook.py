"""The exact planners are found through a lazy import of ``lmpath.planning.exact``."""

from __future__ import annotations

import sys
import types

import numpy as np
import pytest

from lmpath.params import PlannerParams
from lmpath.planning import PlanningProblem, check_route, plan_route, solve_min_latency
from lmpath.planning.result import LatencyResult


@pytest.fixture
def fake_exact(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """A stand-in exact module that returns the identity order with a made-up bound."""
    calls: list[str] = []

    def make(name: str):  # type: ignore[no-untyped-def]
        def solve(times, weights, start=0, *, time_limit_s, count_return=False):  # type: ignore[no-untyped-def]
            calls.append(name)
            order = np.array([i for i in range(len(times)) if i != start])
            from lmpath.planning.solve import objective

            obj = objective(
                np.asarray(times), np.asarray(weights, float), order, start, count_return
            )
            return LatencyResult(order, obj, obj * 0.5, 0.5, 0.01, name)

        return solve

    mod = types.ModuleType("lmpath.planning.exact")
    mod.solve_paper_ilp = make("paper-ilp")  # type: ignore[attr-defined]
    mod.solve_exact = make("exact")  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "lmpath.planning.exact", mod)
    return calls


def test_paper_ilp_planner_calls_the_exact_module(
    fake_exact: list[str], square_problem: PlanningProblem
) -> None:
    route = plan_route(square_problem, PlannerParams(name="paper-ilp", time_limit_s=1))
    check_route(route, square_problem)
    assert fake_exact == ["paper-ilp"]
    assert route.bound is not None and route.gap == 0.5


def test_auto_keeps_the_better_order_and_the_exact_bound(fake_exact: list[str]) -> None:
    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 100, (8, 2))
    t = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1))
    w = rng.uniform(size=8)
    res = solve_min_latency(t, w, 0, method="auto", time_limit_s=5)
    assert fake_exact == ["exact"]
    heur = solve_min_latency(t, w, 0, method="gils-rvnd", time_limit_s=5)
    assert res.objective == pytest.approx(min(heur.objective, res.objective))
    assert res.bound is not None and res.gap is not None and 0 <= res.gap < 1
