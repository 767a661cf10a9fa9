from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lmpath.errors import ConfigError
from lmpath.planning import solve_min_latency
from lmpath.planning.fleet import _extended, fleet_cost, solve_multi_latency
from lmpath.planning.fleet_exact import exact_multi_latency
from lmpath.planning.fleet_moves import (
    apply_move,
    cross_deltas,
    relocate_deltas,
    swap_deltas,
)
from lmpath.planning.latency import Tour


def _instance(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = rng.uniform(1, 10, (n, n))  # asymmetric on purpose
    np.fill_diagonal(t, 0)
    return t, rng.uniform(0, 1, n)


def _brute(t: np.ndarray, w: np.ndarray, starts: list[int]) -> float:
    """Every permutation of the nodes cut into len(starts) consecutive pieces."""
    nodes = [i for i in range(len(t)) if i not in starts]
    w = w.copy()
    w[starts] = 0
    best = np.inf
    k = len(starts)
    for perm in itertools.permutations(nodes):
        for cuts in itertools.combinations_with_replacement(range(len(nodes) + 1), k - 1):
            bounds = [0, *cuts, len(nodes)]
            parts = [np.array(perm[a:b], dtype=np.int64) for a, b in itertools.pairwise(bounds)]
            best = min(best, fleet_cost(t, w, starts, parts))
    return best


@pytest.mark.parametrize(
    ("seed", "n", "starts"),
    [(0, 6, [0, 0]), (1, 7, [0, 1]), (2, 7, [0, 0, 0]), (3, 6, [2, 0, 4]), (4, 5, [0])],
)
def test_exact_matches_brute_force(seed: int, n: int, starts: list[int]) -> None:
    t, w = _instance(seed, n)
    ex = exact_multi_latency(t, w, starts)
    assert ex.objective == pytest.approx(_brute(t, w, starts))
    w0 = w.copy()
    w0[starts] = 0
    assert fleet_cost(t, w0, starts, ex.routes) == pytest.approx(ex.objective)
    seen = np.sort(np.concatenate(ex.routes))
    assert seen.tolist() == [i for i in range(n) if i not in starts]


@pytest.mark.parametrize("seed", range(6))
def test_heuristic_finds_the_optimum_on_small_instances(seed: int) -> None:
    t, w = _instance(100 + seed, 10)
    starts = [[0, 0], [0, 1], [0, 0, 0], [1, 2, 3]][seed % 4]
    ex = exact_multi_latency(t, w, starts)
    got = solve_multi_latency(t, w, starts, seed=seed, time_limit_s=20)
    assert got.objective == pytest.approx(ex.objective, rel=1e-9)
    assert len(got.routes) == len(starts)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 9), st.integers(0, 3))
def test_inter_route_prices_match_a_full_evaluation(seed: int, n: int, cut: int) -> None:
    rng = np.random.default_rng(seed)
    t, w = _instance(seed, n + 2)
    starts = np.array([0, 1])
    te, we = _extended(t, w, starts)
    sink = len(t)
    perm = rng.permutation(np.arange(2, n + 2))
    cut = min(cut, len(perm))
    a_seq = np.r_[0, perm[:cut], sink].astype(np.int64)
    b_seq = np.r_[1, perm[cut:], sink].astype(np.int64)
    a_t, b_t = Tour(te, we, a_seq), Tour(te, we, b_seq)
    base = a_t.cost + b_t.cost
    for kind, fn in (("relocate", relocate_deltas), ("swap", swap_deltas), ("cross", cross_deltas)):
        d = fn(a_t, b_t)
        for i, j in itertools.product(range(d.shape[0]), range(d.shape[1])):
            na, nb = apply_move(a_seq, b_seq, kind, i, j)
            assert na[0] == 0 and nb[0] == 1 and na[-1] == sink and nb[-1] == sink
            new = Tour(te, we, na).cost + Tour(te, we, nb).cost
            assert new - base == pytest.approx(d[i, j], abs=1e-9)


def test_one_drone_is_the_single_route_solver() -> None:
    t, w = _instance(7, 30)
    one = solve_multi_latency(t, w, [0], seed=3, restarts=2)
    ref = solve_min_latency(t, w, 0, method="gils-rvnd", seed=3, restarts=2)
    assert one.objective == pytest.approx(ref.objective)
    assert one.routes[0].tolist() == ref.order.tolist()


def test_same_seed_same_routes_and_more_drones_help() -> None:
    rng = np.random.default_rng(5)
    xy = rng.uniform(0, 1000, (61, 2))
    t = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) / 10
    w = rng.gamma(0.7, size=61)
    a = solve_multi_latency(t, w, [0, 0], seed=1, restarts=2)
    b = solve_multi_latency(t, w, [0, 0], seed=1, restarts=2)
    assert [r.tolist() for r in a.routes] == [r.tolist() for r in b.routes]
    one = solve_multi_latency(t, w, [0], seed=1, restarts=2).objective
    two = a.objective
    three = solve_multi_latency(t, w, [0, 0, 0], seed=1, restarts=2).objective
    assert three < two < one
    assert two <= 1.15 / 2 * one


def test_bad_inputs_are_config_errors() -> None:
    t, w = _instance(0, 4)
    with pytest.raises(ConfigError, match="start indices"):
        solve_multi_latency(t, w, [0, 9])
    with pytest.raises(ConfigError, match="at least one"):
        solve_multi_latency(t, w, [])
    with pytest.raises(ConfigError, match="weights"):
        solve_multi_latency(t, w[:2], [0])
    with pytest.raises(ConfigError, match="at most"):
        exact_multi_latency(*_instance(0, 15), [0])


@pytest.mark.parametrize("starts", [[0], [0, 0]])
def test_end_weight_charges_each_route_end(starts: list[int]) -> None:
    t, w = _instance(21, 7)
    e = 0.7
    w0 = w.copy()
    w0[starts] = 0
    nodes = [i for i in range(7) if i not in starts]
    best = np.inf
    for perm in itertools.permutations(nodes):
        for c in range(len(nodes) + 1) if len(starts) == 2 else [len(nodes)]:
            parts = [np.array(perm[:c], dtype=np.int64), np.array(perm[c:], dtype=np.int64)]
            parts = parts[: len(starts)] if len(starts) == 2 else [np.array(perm)]
            ends = 0.0
            for s, r in zip(starts, parts, strict=True):
                seq = np.r_[s, r]
                ends += float(np.sum(t[seq[:-1], seq[1:]]))
            best = min(best, fleet_cost(t, w0, starts, parts) + e * ends)
    got = solve_multi_latency(t, w, starts, seed=0, end_weight=e)
    assert got.objective == pytest.approx(best)
