from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lmpath.planning.latency import Tour, extend, latency_cost


def _instance(seed: int, n: int, count_return: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = rng.uniform(1, 10, (n, n))  # asymmetric on purpose
    np.fill_diagonal(t, 0)
    w = rng.uniform(0, 1, n)
    te, we, end = extend(t, w, 0, count_return)
    seq = np.r_[0, rng.permutation(np.arange(1, n)), end]
    return te, we, seq


def _cost(te: np.ndarray, we: np.ndarray, seq: np.ndarray) -> float:
    return latency_cost(te, we, seq[1:], int(seq[0]))


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(4, 12), st.booleans())
def test_every_move_price_matches_a_full_evaluation(seed: int, n: int, ret: bool) -> None:
    te, we, seq = _instance(seed, n, ret)
    tour = Tour(te, we, seq)
    assert tour.cost == pytest.approx(_cost(te, we, seq))
    m = tour.n
    i, j = np.triu_indices(m - 1, 1)
    i, j = i + 1, j + 1
    for kind in ("two_opt", "swap"):
        fn = tour.best_two_opt if kind == "two_opt" else tour.best_swap
        d, a, b = fn(i, j)
        t2 = Tour(te, we, seq)
        t2.apply(kind, a, b)
        assert t2.cost - tour.cost == pytest.approx(d, abs=1e-9)
        assert t2.cost == pytest.approx(_cost(te, we, t2.seq))
    for size in (1, 2, 3):
        ii, pp = np.meshgrid(np.arange(1, m - size + 1), np.arange(m), indexing="ij")
        ii, pp = ii.ravel(), pp.ravel()
        ok = (pp < ii - 1) | (pp >= ii + size)
        if not ok.any():
            continue
        d, a, b = tour.best_or_opt(ii[ok], pp[ok], size)
        t2 = Tour(te, we, seq)
        t2.apply("or", a, b, size)
        assert sorted(t2.seq.tolist()) == sorted(seq.tolist())
        assert t2.cost - tour.cost == pytest.approx(d, abs=1e-9)


def test_return_counts_only_when_asked() -> None:
    t = np.array([[0, 2, 9], [2, 0, 3], [9, 3, 0]], float)
    w = np.array([0, 1, 1.0])
    te, we, end = extend(t, w, 0, False)
    assert Tour(te, we, np.array([0, 1, 2, end])).cost == 2 + 5
    te, we, end = extend(t, w, 0, True)
    assert Tour(te, we, np.array([0, 1, 2, end])).cost == 2 + 5 + 14


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from(["two_opt", "swap", "or1", "or2", "or3"]))
def test_moves_on_disjoint_spans_keep_their_prices(seed: int, kind: str) -> None:
    from lmpath.planning.latency import permute
    from lmpath.planning.search import Neighbours, _deltas, _independent

    te, we, seq = _instance(seed, 40, bool(seed % 2))
    tour = Tour(te, we, seq)
    nb = Neighbours(te, seq[1:-1], 0)
    delta, move, i, j, size = _deltas(tour, nb, kind)
    rng = np.random.default_rng(seed)
    noisy = delta - rng.uniform(0, 1, len(delta)) * np.abs(delta).max()  # many "improving"
    picks = _independent(noisy, move, i, j, size, tour.n, 0.0)
    s = tour.seq.copy()
    for m in picks:
        permute(s, move, int(i[m]), int(j[m]), size)
    assert sorted(s.tolist()) == sorted(seq.tolist())
    assert _cost(te, we, s) - tour.cost == pytest.approx(delta[picks].sum(), abs=1e-7)
    assert len(picks) >= 1
