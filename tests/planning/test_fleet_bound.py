from __future__ import annotations

import numpy as np
import pytest

from lmpath.planning.fleet import fleet_cost, solve_multi_latency
from lmpath.planning.fleet_bound import ASSIGN_MAX, direct_bound, rank_bound, rank_slots
from lmpath.planning.fleet_exact import exact_multi_latency
from lmpath.planning.fleet_plan import plan_fleet


def _asym(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = rng.uniform(1, 10, (n, n))  # asymmetric, not metric
    np.fill_diagonal(t, 0)
    return t, rng.uniform(0, 1, n)


def _xy(seed: int, n: int, launch_far: bool) -> tuple[np.ndarray, np.ndarray]:
    """Euclidean cells, launch at node 0 (far from the cluster when ``launch_far``), 1 s dwell."""
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 100, (n, 2))
    xy[0] = (-300.0, 50.0) if launch_far else (50.0, 50.0)
    t = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) / 10.0
    t[1:] += 1.0  # the photo's dwell, paid leaving a cell
    np.fill_diagonal(t, 0)
    return t, rng.dirichlet(np.full(n, 0.5))


CASES = [
    (kind, seed, n, starts)
    for seed in range(4)
    for kind in ("asym", "near", "far")
    for n, starts in ((9, [0]), (9, [0, 0]), (10, [0, 0, 0]), (10, [0, 0, 0, 0]), (10, [0, 1]))
]


@pytest.mark.parametrize(("kind", "seed", "n", "starts"), CASES)
def test_never_above_the_exact_optimum_nor_below_the_direct_bound(
    kind: str, seed: int, n: int, starts: list[int]
) -> None:
    t, w = _asym(seed, n) if kind == "asym" else _xy(seed, n, kind == "far")
    opt = exact_multi_latency(t, w, starts).objective
    lb = rank_bound(t, w, starts)
    assert direct_bound(t, w, starts) <= lb + 1e-12
    assert lb <= opt * (1 + 1e-12)
    heur = solve_multi_latency(t, w, starts, time_limit_s=5, seed=seed, restarts=2)
    assert lb <= heur.objective * (1 + 1e-12)


def _grid(launch: tuple[float, float]) -> np.ndarray:
    """11 cells of a 10 m lattice (4 x 3 less one), 10 m/s, 1 s dwell; the launch is node 0."""
    gx, gy = np.meshgrid(np.arange(4) * 10.0, np.arange(3) * 10.0)
    xy = np.r_[[launch], np.c_[gx.ravel(), gy.ravel()][:11]]
    t = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) / 10.0
    t[1:] += 1.0
    np.fill_diagonal(t, 0)
    return t


def test_tighter_than_the_direct_bound_on_a_lattice() -> None:
    # on a lattice the photos come one leg apart while the direct times grow like sqrt(rank):
    # the slots close much of the old bound's gap to the optimum
    left = []
    for launch in ((-10.0, 10.0), (15.0, -10.0)):
        t = _grid(launch)
        for seed in range(2):
            w = np.r_[0, np.random.default_rng(seed).dirichlet(np.ones(11))]
            for n in (1, 2, 3, 4):
                opt = exact_multi_latency(t, w, [0] * n).objective
                old, new = direct_bound(t, w, [0] * n), rank_bound(t, w, [0] * n)
                assert new <= opt * (1 + 1e-12)
                left.append((opt - new) / (opt - old))  # share of the old gap left
    assert max(left) < 1.0  # strictly tighter every time
    assert np.median(left) < 0.7


def test_equals_the_optimum_on_an_arc_around_the_launch() -> None:
    # cells on an arc of radius 100 m around the launch, consecutive chords 10 m (1 s at 10 m/s),
    # weights falling along the arc: flying the arc outward from its heavy end, each drone from
    # one end, puts the heaviest cells on the earliest slots t0 + (j - 1) delta: the bound's value
    m = 10
    ang = 2 * np.arcsin(10 / 200) * np.arange(m)
    xy = np.r_[[[0.0, 0.0]], 100 * np.c_[np.cos(ang), np.sin(ang)]]
    t = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) / 10.0
    w = np.r_[0.0, np.linspace(2, 1, m)]
    lb = rank_bound(t, w, [0])
    assert lb == pytest.approx(exact_multi_latency(t, w, [0]).objective, rel=1e-9)
    assert lb == pytest.approx(fleet_cost(t, w, [0], [np.arange(1, m + 1)]), rel=1e-9)
    assert direct_bound(t, w, [0]) < 0.75 * lb  # 150 against 208: the old bound is far off
    # two drones, the weights falling from the middle both ways: each flies out from the middle
    w2 = np.r_[0.0, np.linspace(1, 2, m // 2), np.linspace(2, 1, m // 2)]
    routes = [np.arange(m // 2, 0, -1), np.arange(m // 2 + 1, m + 1)]
    opt = exact_multi_latency(t, w2, [0, 0]).objective
    assert fleet_cost(t, w2, [0, 0], routes) == pytest.approx(opt, rel=1e-9)
    assert rank_bound(t, w2, [0, 0]) == pytest.approx(opt, rel=1e-9)


def test_sorties_through_the_launch_are_in_the_bound(monkeypatch: pytest.MonkeyPatch) -> None:
    # two cells 1 s from the launch, 10 s from each other (not metric): with swap 0 a drone
    # reaches the second cell at 3 s through the launch; straight across no sooner than 11 s
    t = np.array([[0, 1, 1], [1, 0, 10], [1, 10, 0]], float)
    w = np.array([0, 0.5, 0.5])
    fp = plan_fleet(t, w, [0], battery_s=2.5, swap_s=0.0, time_limit_s=2, restarts=1)
    assert fp.expected_time_s == pytest.approx(2.0)
    # the shortest paths go through the launch: the bound holds with or without sorties
    assert rank_bound(t, w, [0], swap_s=0.0) == pytest.approx(2.0)
    assert rank_bound(t, w, [0]) == pytest.approx(2.0)
    # without them (above CLOSURE_MAX) only the swap term keeps the slots below the sorties
    assert rank_slots(t, [0], swap_s=0.0).tolist() == [1.0, 3.0]
    assert rank_slots(t, [0]).tolist() == [1.0, 11.0]
    monkeypatch.setattr("lmpath.planning.fleet_bound.CLOSURE_MAX", 0)
    assert rank_bound(t, w, [0], swap_s=0.0) <= fp.expected_time_s
    assert rank_bound(t, w, [0]) > fp.expected_time_s  # the one-flight slots miss the way home


@pytest.mark.parametrize("seed", range(3))
def test_never_above_a_sortie_plan(seed: int) -> None:
    t, w = _xy(seed, 12, launch_far=False)
    battery = 1.3 * float((t[0] + t[:, 0]).max())
    for n in (1, 2, 3):
        fp = plan_fleet(t, w, [0] * n, battery_s=battery, swap_s=60.0, time_limit_s=2, seed=seed)
        assert fp.n_missions > n  # the battery does split the flights
        assert rank_bound(t, w, [0] * n, swap_s=60.0) <= fp.expected_time_s
        assert rank_bound(t, w, [0] * n, swap_s=60.0) <= rank_bound(t, w, [0] * n)


def test_zero_weight_cells_and_the_large_fallback(monkeypatch: pytest.MonkeyPatch) -> None:
    t, w = _xy(0, 10, launch_far=True)
    w[[2, 5]] = 0.0
    opt = exact_multi_latency(t, w, [0, 0]).objective
    full = rank_bound(t, w, [0, 0])
    assert full <= opt
    monkeypatch.setattr("lmpath.planning.fleet_bound.ASSIGN_MAX", 3)
    weak = rank_bound(t, w, [0, 0])
    assert direct_bound(t, w, [0, 0]) <= weak <= full
    monkeypatch.setattr("lmpath.planning.fleet_bound.CLOSURE_MAX", 0)
    monkeypatch.setattr("lmpath.planning.fleet_bound.THRESHOLDS_MAX", 2)
    assert direct_bound(t, w, [0, 0]) <= rank_bound(t, w, [0, 0]) <= weak
    assert ASSIGN_MAX >= 1000
    assert rank_bound(t, np.zeros(10), [0]) == 0.0


def test_heavy_cells_far_apart_need_a_long_leg_each() -> None:
    # two heavy cells 100 m either side of the launch, a light one next to each: every cell is
    # ~10 s out and has a neighbour 1 s away, so only the heavy pair's own 20 s leg binds
    xy = np.array([[0, 0], [100, 0], [-100, 0], [100, 10], [-100, 10]], float)
    t = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) / 10.0
    w = np.array([0, 0.45, 0.45, 0.05, 0.05])
    opt = exact_multi_latency(t, w, [0]).objective
    assert direct_bound(t, w, [0]) < 0.55 * opt
    assert 0.85 * opt < rank_bound(t, w, [0]) <= opt


def test_positions_and_predecessors_only_raise_the_bound(monkeypatch: pytest.MonkeyPatch) -> None:
    rows = []
    for launch in ((-10.0, 10.0), (15.0, -10.0)):
        t = _grid(launch)
        for seed in range(3):
            w = np.r_[0, np.random.default_rng(seed).dirichlet(np.full(11, 0.5))]
            for n in (1, 2, 3):
                with_pos = rank_bound(t, w, [0] * n)
                with monkeypatch.context() as mp:
                    mp.setattr("lmpath.planning.fleet_bound.POSITION_WORK", 0)
                    without = rank_bound(t, w, [0] * n)
                opt = exact_multi_latency(t, w, [0] * n).objective
                assert without <= with_pos <= opt * (1 + 1e-12)
                rows.append(with_pos > without * (1 + 1e-9))
    assert sum(rows) >= len(rows) // 2  # it binds on most of them (16 of 18 when written)
