from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import ConfigError
from lmpath.planning.detection import expand_looks, expected_time_looks, prune_looks


def test_perfect_detection_is_the_weighted_latency() -> None:
    p = np.array([0.2, 0.3, 0.5])
    tau = np.array([4.0, 1.0, 9.0])
    assert expected_time_looks(np.arange(3), tau, p, 1.0) == pytest.approx(0.8 + 0.3 + 4.5)


def test_objective_matches_a_monte_carlo_of_the_search() -> None:
    rng = np.random.default_rng(0)
    p = rng.dirichlet(np.ones(5))
    cells = np.array([0, 1, 0, 2, 3, 0, 1, 4])
    tau = np.sort(rng.uniform(0, 100, len(cells)))
    pd = 0.7
    n = 400_000
    target = rng.choice(5, size=n, p=p)
    need = rng.geometric(pd, size=n)  # looks it takes to detect
    found = np.full(n, tau[-1])  # a miss counts at the plan's end
    for c in range(5):
        looks = tau[cells == c]
        sel = target == c
        k = need[sel]
        ok = k <= len(looks)
        val = np.full(sel.sum(), tau[-1])
        val[ok] = looks[k[ok] - 1]
        found[sel] = val
    mc, se = found.mean(), found.std() / np.sqrt(n)
    assert expected_time_looks(cells, tau, p, pd) == pytest.approx(mc, abs=4 * se)


def test_look_order_is_by_time_not_by_position() -> None:
    p = np.array([1.0])
    a = expected_time_looks(np.array([0, 0]), np.array([1.0, 5.0]), p, 0.5)
    b = expected_time_looks(np.array([0, 0]), np.array([5.0, 1.0]), p, 0.5)
    assert a == b == pytest.approx(0.5 * 1 + 0.25 * 5 + 0.25 * 5)


def test_expanded_nodes_copy_the_travel_times() -> None:
    rng = np.random.default_rng(1)
    t = rng.uniform(1, 10, (6, 6))
    np.fill_diagonal(t, 0)
    p = np.array([0, 0.6, 0.1, 0.1, 0.1, 0.1])
    tx, wx, cell_of = expand_looks(t, p, 0.8, [0], max_looks=3)
    n = len(t)
    assert (cell_of[:n] == np.arange(n)).all() and (cell_of[n:] > 0).all()
    off = cell_of[:, None] != cell_of[None, :]
    assert np.allclose(tx[off], t[np.ix_(cell_of, cell_of)][off])
    # a look straight after a look at the same cell costs more than any whole tour
    assert (tx[~off & ~np.eye(len(tx), dtype=bool)] > t.max() * len(t)).all()
    assert wx[:n] == pytest.approx(p * 0.8)
    # only cell 1's second look (0.6 * 0.2 * 0.8) is worth the lightest first look (0.1 * 0.8)
    assert cell_of[n:].tolist() == [1]
    assert wx[n:] == pytest.approx([0.096])
    with pytest.raises(ConfigError, match="p_detect"):
        expand_looks(t, p, 1.5, [0])
    tx1, _, c1 = expand_looks(t, p, 1.0, [0])
    assert len(c1) == n and np.allclose(tx1, t)


def test_prune_drops_only_looks_that_do_not_pay() -> None:
    # cells 1 and 3 next to the launch, cell 2 far; cell 1 holds most of the mass
    t = np.array([[0, 1, 50, 1], [1, 0, 50, 1], [50, 50, 0, 50], [1, 1, 50, 0]], float)
    p = np.array([0, 0.8, 0.1, 0.1])
    pd = 0.5
    cell_of = np.array([0, 1, 2, 3, 1, 2, 3])  # nodes 4..6 are second looks at cells 1..3

    def cost(routes: list[list[np.ndarray]]) -> float:
        seq = np.r_[0, cell_of[routes[0][0]]]
        if (seq[1:] == seq[:-1]).any():
            return float("inf")
        arr = np.cumsum(t[seq[:-1], seq[1:]])
        return expected_time_looks(seq[1:], arr, p, pd)

    full = [np.array([1, 3, 4, 2, 6, 5])]  # cells 1 3 1 2 3 2
    routes, val = prune_looks([full], cost, cell_of)
    # of the 8 subsets of further looks, keeping only cell 1's second look is best (19.65 vs
    # 48.4 with all of them and 29.1 with none)
    assert routes[0][0].tolist() == [1, 3, 4, 2]
    assert val == pytest.approx(19.65)
    assert cost([[np.array([1, 3, 2])]]) > val


def test_append_looks_keeps_every_base_photo_in_place() -> None:
    from lmpath.planning.detection import append_looks, expected_time_cyclic

    rng = np.random.default_rng(4)
    xy = rng.uniform(0, 100, (9, 2))
    t = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) / 5.0
    p = np.r_[0.0, rng.dirichlet(np.ones(8))]
    base = [[np.array([3, 1, 4]), np.array([5, 2])], [np.array([6, 8, 7])]]

    def cost(routes: list[list[np.ndarray]]) -> float:
        cells, when, end = [], [], 0.0
        for d in routes:
            clock = 0.0
            for o in d:
                legs = t[np.r_[0, o], np.r_[o, 0]]
                if len(o) > 1 and (o[1:] == o[:-1]).any():
                    return float("inf")
                cells.append(o)
                when.append(clock + np.cumsum(legs)[:-1])
                clock += float(legs.sum()) + 10.0
            end = max(end, clock)
        return expected_time_cyclic(np.concatenate(cells), np.concatenate(when), p, 0.7, end)

    out, val = append_looks(base, cost, p, deadline=float("inf"))
    assert val < cost(base)  # repeat looks pay here (a short plan, P = 0.7)
    assert val == pytest.approx(cost(out))
    for d0, d1 in zip(base, out, strict=True):
        assert [o.tolist() for o in d1[:-1]] == [o.tolist() for o in d0[:-1]]  # earlier sorties
        assert d1[-1][: len(d0[-1])].tolist() == d0[-1].tolist()  # the base photos come first
    assert sum(len(o) for d in out for o in d) > sum(len(o) for d in base for o in d)


def test_prune_stops_at_its_deadline() -> None:
    routes = [[np.array([1, 2, 1, 2, 1])]]
    calls = []

    def cost(r: list[list[np.ndarray]]) -> float:
        calls.append(1)
        return float(sum(len(o) for d in r for o in d))  # every drop pays

    out, val = prune_looks(routes, cost, np.arange(3), deadline=0.0)  # long past
    assert [o.tolist() for o in out[0]] == [[1, 2, 1, 2, 1]] and val == 5.0 and len(calls) == 1
    out, val = prune_looks(routes, cost, np.arange(3))
    assert val < 5.0
