from __future__ import annotations

import itertools

import numpy as np
import pytest

from lmpath.errors import ConfigError
from lmpath.planning.orienteering import solve_orienteering


def _brute(d: np.ndarray, p: np.ndarray, budget: float) -> float:
    n = len(d)
    best = 0.0
    for k in range(1, n):
        for sub in itertools.combinations(range(1, n), k):
            if p[list(sub)].sum() <= best:
                continue
            for perm in itertools.permutations(sub):
                seq = (0, *perm, 0)
                if sum(d[a, b] for a, b in itertools.pairwise(seq)) <= budget:
                    best = float(p[list(sub)].sum())
                    break
    return best


@pytest.mark.parametrize("seed", [0, 1])
def test_small_instances_reach_the_brute_force_optimum(seed: int) -> None:
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 100, (8, 2))
    d = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1))
    p = np.r_[0, rng.uniform(1, 10, 7)]
    budget = 0.5 * d[0].sum() / 2
    res = solve_orienteering(d, p, 0, max_distance=budget, time_limit_s=0.5, seed=seed)
    assert res.length <= budget
    assert res.prize == pytest.approx(_brute(d, p, budget))
    seq = np.r_[0, res.order, 0]
    assert d[seq[:-1], seq[1:]].sum() == pytest.approx(res.length)


def test_duration_budget_with_asymmetric_times() -> None:
    d = np.array([[0, 10, 10], [10, 0, 10], [10, 10, 0]], float)
    t = d / 2 + np.array([[0], [5], [5]])  # a 5 s dwell when leaving a waypoint
    res = solve_orienteering(
        d, np.array([0, 1, 1.0]), durations=t, max_duration=20.0, time_limit_s=0.3
    )
    assert len(res.order) == 1 and res.duration == pytest.approx(15.0)


def test_needs_a_budget() -> None:
    with pytest.raises(ConfigError, match="budget"):
        solve_orienteering(np.zeros((2, 2)), np.ones(2))
    with pytest.raises(ConfigError, match="duration matrix"):
        solve_orienteering(np.zeros((2, 2)), np.ones(2), max_duration=3.0)


def test_same_tour_under_two_generous_time_limits() -> None:
    # 400 nodes, 300 iterations (~0.1 s per prize scaling) end well inside both caps, where a
    # search cut by the clock alone (0.5 s or 1.5 s per scaling) differs between them.
    rng = np.random.default_rng(7)
    xy = rng.uniform(0, 1000, (400, 2))
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    p = rng.gamma(0.7, size=400)
    runs = [
        solve_orienteering(d, p, 0, max_distance=3000.0, time_limit_s=t, max_iterations=300)
        for t in (1.0, 1.0, 3.0)
    ]
    assert len(runs[0].order) > 20
    assert runs[0].order.tolist() == runs[1].order.tolist() == runs[2].order.tolist()


def test_needs_a_positive_iteration_limit() -> None:
    d = np.array([[0, 1], [1, 0]], float)
    with pytest.raises(ConfigError, match="max_iterations"):
        solve_orienteering(d, np.array([0, 1.0]), max_distance=4, max_iterations=0)
