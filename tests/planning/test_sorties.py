from __future__ import annotations

import itertools

import numpy as np
import pytest

from lmpath.errors import ConfigError, PlanningError
from lmpath.planning.fleet import solve_multi_latency
from lmpath.planning.sorties import solve_sorties, sortie_times, split_tour


def _points(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 1000, (n, 2))
    xy[0] = 500
    t = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) / 10 + 2.0
    np.fill_diagonal(t, 0)
    w = rng.gamma(0.7, size=n)
    w[0] = 0
    return t, w / w.sum()


def _cost(t: np.ndarray, w: np.ndarray, s: int, sorties: list[np.ndarray], swap: float) -> float:
    _, _, arrive = sortie_times(t, s, sorties, swap)
    return float(sum(np.dot(w[o], a) for o, a in zip(sorties, arrive, strict=True)))


def _all_splits(order: np.ndarray) -> list[list[np.ndarray]]:
    n = len(order)
    out = []
    for k in range(n):
        for cuts in itertools.combinations(range(1, n), k):
            b = [0, *cuts, n]
            out.append([order[x:y] for x, y in itertools.pairwise(b)])
    return out


def _fits(t: np.ndarray, s: int, sorties: list[np.ndarray], battery: float) -> bool:
    _, dur, _ = sortie_times(t, s, sorties, 0.0)
    return bool((dur <= battery + 1e-9).all())


@pytest.mark.parametrize("seed", range(5))
def test_split_is_the_best_feasible_cut_of_the_order(seed: int) -> None:
    t, w = _points(seed, 10)
    order = np.random.default_rng(seed).permutation(np.arange(1, 10))
    battery, swap = 400.0, 60.0
    sp = split_tour(t, w, order, 0, battery_s=battery, swap_s=swap)
    assert np.concatenate(sp.sorties).tolist() == order.tolist()
    assert (sp.duration_s <= battery + 1e-9).all()
    assert sp.cost == pytest.approx(_cost(t, w, 0, list(sp.sorties), swap))
    best = min(_cost(t, w, 0, c, swap) for c in _all_splits(order) if _fits(t, 0, c, battery))
    assert sp.cost == pytest.approx(best)
    assert sp.takeoff_s[0] == 0
    assert np.allclose(sp.takeoff_s[1:], np.cumsum(sp.duration_s + swap)[:-1])


def test_sorties_on_a_tiny_instance_are_optimal() -> None:
    t, w = _points(11, 7)
    battery, swap = 300.0, 90.0
    best = np.inf
    for perm in itertools.permutations(range(1, 7)):
        for c in _all_splits(np.array(perm)):
            if _fits(t, 0, c, battery):
                best = min(best, _cost(t, w, 0, c, swap))
    plan = solve_sorties(t, w, [0], battery_s=battery, swap_s=swap, seed=0)
    assert len(plan) == 1
    assert plan[0].cost == pytest.approx(best)


def test_a_big_battery_gives_one_sortie_per_drone() -> None:
    t, w = _points(3, 40)
    free = solve_multi_latency(t, w, [0, 0], seed=2, restarts=2)
    plan = solve_sorties(t, w, [0, 0], battery_s=1e9, seed=2, restarts=2, improve_iterations=0)
    assert [len(p.sorties) for p in plan] == [1, 1]
    assert sum(p.cost for p in plan) == pytest.approx(free.objective)


def test_every_sortie_fits_and_every_node_is_seen_once() -> None:
    t, w = _points(4, 60)
    battery = 250.0
    plan = solve_sorties(t, w, [0, 0, 0], battery_s=battery, swap_s=120, seed=0, restarts=2)
    seen = np.sort(np.concatenate([o for p in plan for o in p.sorties]))
    assert seen.tolist() == list(range(1, 60))
    for p in plan:
        assert (p.duration_s <= battery + 1e-9).all()
        assert len(p.sorties) >= 2
        assert p.cost == pytest.approx(_cost(t, w, 0, list(p.sorties), 120))


def test_a_node_beyond_the_battery_is_a_planning_error() -> None:
    t, w = _points(5, 6)
    with pytest.raises(PlanningError, match="battery"):
        split_tour(t, w, np.arange(1, 6), 0, battery_s=10.0, swap_s=0.0)
    with pytest.raises(ConfigError, match="battery_s"):
        solve_sorties(t, w, [0], battery_s=0.0)
    with pytest.raises(ConfigError, match="swap_s"):
        solve_sorties(t, w, [0], battery_s=100.0, swap_s=-1.0)


def test_tail_weight_is_charged_at_the_last_arrival() -> None:
    t, w = _points(8, 9)
    order = np.random.default_rng(8).permutation(np.arange(1, 9))
    battery, swap, tail = 350.0, 60.0, 0.4

    def total(c: list[np.ndarray]) -> float:
        _, _, arrive = sortie_times(t, 0, c, swap)
        return _cost(t, w, 0, c, swap) + tail * float(arrive[-1][-1])

    sp = split_tour(t, w, order, 0, battery_s=battery, swap_s=swap, tail_weight=tail)
    best = min(total(c) for c in _all_splits(order) if _fits(t, 0, c, battery))
    assert sp.cost == pytest.approx(best)
    assert sp.cost == pytest.approx(total(list(sp.sorties)))


def test_small_instance_sorties_as_before_the_deadline_work() -> None:
    # recorded from b4cb873 (before the fleet search's in-scan deadline and the setup check
    # of improve_sorties): on iteration limits the same sorties come out
    import hashlib

    rng = np.random.default_rng(14)
    xy = rng.uniform(0, 1000, (50, 2))
    t = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) / 10
    w = rng.gamma(0.7, size=50)
    p = solve_sorties(
        t, w, [0, 0], battery_s=400.0, swap_s=30.0, seed=2, restarts=2, time_limit_s=600
    )
    h = hashlib.sha256(b"|".join(s.tobytes() for sp in p for s in sp.sorties)).hexdigest()[:16]
    assert (sum(sp.cost for sp in p), h) == (3655.2148378553484, "6804501c410f00d7")
