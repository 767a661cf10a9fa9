from __future__ import annotations

import hashlib
import itertools
import types
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lmpath.planning.fleet as fleet_mod
import lmpath.planning.search as search_mod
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


def _xy_instance(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 1000, (n, 2))
    return np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) / 10, rng.gamma(0.7, size=n)


@pytest.mark.parametrize(
    ("seed", "n", "starts", "end", "cost", "digest"),
    [
        (11, 60, [0, 0], 0.0, 4202.267548648035, "08d6a26e1549211a"),
        (12, 90, [0, 5, 9], 0.5, 6544.781087410991, "c1e9eba5d12e1195"),
    ],
)
def test_small_instances_plan_as_before_the_deadline_work(
    seed: int, n: int, starts: list[int], end: float, cost: float, digest: str
) -> None:
    # recorded from b4cb873 (before the in-scan deadline and the granular inter moves): on
    # iteration limits the dense search gives the very same routes
    t, w = _xy_instance(seed, n)
    r = solve_multi_latency(
        t, w, starts, seed=seed, restarts=2, ils_iterations=8, end_weight=end, time_limit_s=600
    )
    got = hashlib.sha256(b"|".join(x.tobytes() for x in r.routes)).hexdigest()[:16]
    assert (r.objective, got) == (cost, digest)


class _Clock:
    """A clock that moves ``tick`` seconds each time it is read, and ``scan`` per dense scan."""

    def __init__(self, tick: float) -> None:
        self.now = 0.0
        self.tick = tick

    def perf_counter(self) -> float:
        self.now += self.tick
        return self.now


def _slow(clock: _Clock, fn: Any, scan_s: float) -> Any:
    def wrapped(*a: Any) -> Any:
        clock.now += scan_s
        return fn(*a)

    return wrapped


def test_a_route_pair_scan_is_not_begun_past_the_deadline(monkeypatch: pytest.MonkeyPatch) -> None:
    clock = _Clock(1e-4)
    fake = types.SimpleNamespace(perf_counter=clock.perf_counter)
    for mod in (fleet_mod, search_mod):
        monkeypatch.setattr(mod, "time", fake)
    for name in ("relocate_deltas", "swap_deltas", "cross_deltas"):  # each scan takes 1 s
        monkeypatch.setattr(fleet_mod, name, _slow(clock, getattr(fleet_mod, name), 1.0))
    t, w = _xy_instance(3, 40)
    r = solve_multi_latency(t, w, [0, 0, 0], seed=0, time_limit_s=4.0)
    assert clock.now <= 4.0 + 0.05, clock.now  # without the check: up to 6 scans (6 s) past it
    assert sorted(np.concatenate(r.routes).tolist()) == list(range(1, 40))
    assert r.objective == pytest.approx(fleet_cost(t, w, [0, 0, 0], r.routes))


@pytest.mark.parametrize("starts", [[0, 0], [0, 0, 0]])
def test_granular_search_keeps_its_deadline_and_its_seed(
    starts: list[int], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(fleet_mod, "GRANULAR_ABOVE", 100)
    monkeypatch.setattr(search_mod, "FULL_MAX", 40)  # granular intra-route lists too
    monkeypatch.setattr(fleet_mod, "FULL_MAX", 40)
    t, w = _xy_instance(8, 400)
    ctx = fleet_mod.FleetSearch(_extended(t, w, np.array(starts))[0], len(starts))
    assert ctx.near is not None
    a = solve_multi_latency(t, w, starts, seed=2, restarts=1, ils_iterations=3, time_limit_s=600)
    b = solve_multi_latency(t, w, starts, seed=2, restarts=1, ils_iterations=3, time_limit_s=600)
    assert [r.tolist() for r in a.routes] == [r.tolist() for r in b.routes]
    assert sorted(np.concatenate(a.routes).tolist()) == list(range(1, 400))
    assert a.objective == pytest.approx(fleet_cost(t, w, starts, a.routes))
    greedy = fleet_mod.construct_fleet(
        t, w, np.array(starts), np.arange(1, 400), 0.0, np.random.default_rng(0)
    )
    assert a.objective < 0.95 * fleet_cost(t, w, starts, [np.array(g) for g in greedy])
    clock = _Clock(1e-3)
    fake = types.SimpleNamespace(perf_counter=clock.perf_counter)
    for mod in (fleet_mod, search_mod):
        monkeypatch.setattr(mod, "time", fake)
    c = solve_multi_latency(t, w, starts, seed=2, time_limit_s=0.5)
    assert clock.now <= 0.5 + 0.05, clock.now
    assert sorted(np.concatenate(c.routes).tolist()) == list(range(1, 400))
