"""The granular inter-route moves: nearest lists, candidate pairs and their prices."""

from __future__ import annotations

import numpy as np
import pytest

from lmpath.planning.fleet import _extended
from lmpath.planning.fleet_moves import (
    apply_move,
    candidate_pairs,
    cross_deltas,
    nearest,
    pair_deltas,
    relocate_deltas,
    swap_deltas,
)
from lmpath.planning.latency import Tour


def _tours(seed: int, n: int) -> tuple[Tour, Tour, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 100, (n, 2))
    t = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) + rng.uniform(0, 3, (n, n))
    np.fill_diagonal(t, 0)
    te, we = _extended(t, rng.uniform(0, 1, n), np.array([0, 1]))
    perm = rng.permutation(np.arange(2, n))
    cut = int(rng.integers(1, len(perm)))
    a = np.r_[0, perm[:cut], n].astype(np.int64)
    b = np.r_[1, perm[cut:], n].astype(np.int64)
    return Tour(te, we, a), Tour(te, we, b), t, nearest(t, 6)


def test_nearest_is_the_sorted_symmetric_neighbourhood() -> None:
    _, _, t, _ = _tours(0, 40)
    got = nearest(t, 5)
    s = t + t.T
    np.fill_diagonal(s, np.inf)
    want = np.argsort(s, axis=1, kind="stable")[:, :5]
    assert np.allclose(np.take_along_axis(s, got, 1), np.take_along_axis(s, want, 1))
    assert not (got == np.arange(40)[:, None]).any()


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("kind", ["relocate", "swap", "cross"])
def test_candidate_prices_are_the_dense_ones_and_the_moves_keep_the_routes(
    seed: int, kind: str
) -> None:
    a_t, b_t, _, near = _tours(seed, 30 + seed)
    dense = {"relocate": relocate_deltas, "swap": swap_deltas, "cross": cross_deltas}[kind](
        a_t, b_t
    )
    i, j = candidate_pairs(a_t, b_t, near, kind)
    assert len(i) > 0
    assert (i >= 0).all() and (j >= 0).all()
    assert (i < dense.shape[0]).all() and (j < dense.shape[1]).all()
    assert np.allclose(pair_deltas(a_t, b_t, kind, i, j), dense[i, j], rtol=0, atol=1e-9)
    base = a_t.cost + b_t.cost
    for k in range(0, len(i), 7):  # a move priced from the candidates is the move applied
        na, nb = apply_move(a_t.seq, b_t.seq, kind, int(i[k]), int(j[k]))
        new = Tour(a_t.t, a_t.w, na).cost + Tour(a_t.t, a_t.w, nb).cost
        assert new - base == pytest.approx(dense[i[k], j[k]], abs=1e-9)


def test_candidates_make_a_near_edge() -> None:
    a_t, b_t, _, near = _tours(3, 40)
    i, j = candidate_pairs(a_t, b_t, near, "swap")
    u = a_t.seq[i + 1]
    ok = np.zeros(len(i), dtype=bool)
    for d in (-1, 0, 1):  # v near u, or v's neighbour on B near u
        w = b_t.seq[np.clip(j + 1 + d, 0, b_t.n)]
        ok |= (near[u] == w[:, None]).any(axis=1)
    assert ok.all()
    assert len(i) < (a_t.n - 1) * (b_t.n - 1)  # fewer than the dense array
