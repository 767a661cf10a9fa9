from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from lmpath.errors import ConfigError
from lmpath.planning import solve_min_latency
from lmpath.planning.solve import objective
from lmpath.planning.tsplib import read_tsplib


def test_dp_matches_brute_force() -> None:
    import itertools

    rng = np.random.default_rng(9)
    t = rng.uniform(1, 9, (6, 6))
    np.fill_diagonal(t, 0)
    w = rng.uniform(size=6)
    for ret in (False, True):
        brute = min(
            objective(t, w, np.array(p), 0, ret) for p in itertools.permutations(range(1, 6))
        )
        assert dp_optimum(t, w, ret) == pytest.approx(brute)


def dp_optimum(t: np.ndarray, w: np.ndarray, count_return: bool) -> float:
    """Held-Karp style DP: a leg flown with set S already visited costs t * (weight not in S)."""
    n = len(t)
    k = n - 1
    wv = w[1:].astype(float)
    total = wv.sum() + (1.0 if count_return else 0.0)
    tt = t[1:, 1:]
    full = (1 << k) - 1
    cost = np.full((1 << k, k), np.inf)
    for v in range(k):
        cost[1 << v, v] = t[0, v + 1] * total
    bits = np.array([1 << v for v in range(k)])
    wmask = np.array([wv[[v for v in range(k) if m >> v & 1]].sum() for m in range(1 << k)])
    for mask in range(1, full + 1):
        row = cost[mask]
        if not np.isfinite(row).any():
            continue
        left = (bits & mask) == 0
        if not left.any():
            continue
        rem = total - wmask[mask]
        cand = row[:, None] + tt * rem  # last -> next
        best = cand.min(axis=0)
        for v in np.flatnonzero(left):
            nm = mask | (1 << v)
            cost[nm, v] = min(cost[nm, v], best[v])
    end = cost[full] + (t[1:, 0] if count_return else 0.0)
    return float(end.min())


@pytest.mark.parametrize("name", ["burma14", "ulysses16"])
def test_tsplib_small_instances_reach_the_dp_optimum(shared_dir: Path, name: str) -> None:
    d = read_tsplib(shared_dir / "mlp" / f"{name}.tsp")
    w = np.ones(len(d))
    best = dp_optimum(d, w, True)
    res = solve_min_latency(d, w, 0, method="gils-rvnd", time_limit_s=30, count_return=True)
    assert res.objective == pytest.approx(best)
    assert res.objective == pytest.approx(objective(d, w, res.order, 0, True))
    assert sorted(res.order.tolist()) == list(range(1, len(d)))


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_weighted_random_instances_reach_the_dp_optimum(seed: int) -> None:
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 100, (10, 2))
    t = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) / 10 + 1.0  # with a dwell
    np.fill_diagonal(t, 0)
    w = rng.dirichlet(np.ones(10))
    res = solve_min_latency(t, w, 0, method="gils-rvnd", time_limit_s=10, seed=seed)
    assert res.objective == pytest.approx(dp_optimum(t, w, False))
    greedy = solve_min_latency(t, w, 0, method="greedy")
    assert res.objective <= greedy.objective + 1e-9


def test_time_limit_is_honoured() -> None:
    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 1000, (400, 2))
    t = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1))
    w = rng.uniform(size=400)
    t0 = time.perf_counter()
    res = solve_min_latency(t, w, 0, method="gils-rvnd", time_limit_s=1.0)
    assert time.perf_counter() - t0 < 1.6
    assert res.seconds < 1.6
    assert sorted(res.order.tolist()) == list(range(1, 400))


def test_same_seed_same_order_and_other_start() -> None:
    rng = np.random.default_rng(5)
    xy = rng.uniform(0, 100, (20, 2))
    t = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1))
    w = rng.uniform(size=20)
    a = solve_min_latency(t, w, 7, method="gils-rvnd", seed=4, time_limit_s=60)
    b = solve_min_latency(t, w, 7, method="gils-rvnd", seed=4, time_limit_s=60)
    assert a.order.tolist() == b.order.tolist()
    assert 7 not in a.order.tolist() and len(a.order) == 19
    assert a.bound is None and a.gap is None


@pytest.mark.parametrize(
    ("times", "weights", "start", "match"),
    [
        (np.zeros((3, 2)), np.ones(3), 0, "square"),
        (np.zeros((3, 3)), np.ones(2), 0, "weights"),
        (np.zeros((3, 3)), np.ones(3), 5, "start index"),
        (-np.ones((3, 3)), np.ones(3), 0, "non-negative"),
        (np.zeros((3, 3)), -np.ones(3), 0, "weights must be"),
    ],
)
def test_bad_inputs_are_config_errors(
    times: np.ndarray, weights: np.ndarray, start: int, match: str
) -> None:
    with pytest.raises(ConfigError, match=match):
        solve_min_latency(times, weights, start, method="greedy")


def test_unknown_method() -> None:
    with pytest.raises(ConfigError, match="gils-rvnd"):
        solve_min_latency(np.zeros((2, 2)), np.ones(2), method="simplex")
