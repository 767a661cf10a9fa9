from __future__ import annotations

import numpy as np
import pytest

from lmpath.planning.exact import solve_paper_ilp


@pytest.mark.parametrize("m", [1, 3, 5, 6])
@pytest.mark.parametrize("count_return", [False, True])
def test_paper_ilp_matches_brute_force(instance, brute, m: int, count_return: bool) -> None:
    times, weights = instance(m, 30 + m, asymmetric=m == 5)
    res = solve_paper_ilp(times, weights, 0, count_return=count_return)
    assert res.method == "paper-ilp"
    assert sorted(res.order.tolist()) == list(range(1, m + 1))
    assert res.objective == pytest.approx(brute(times, weights, 0, count_return))
    assert res.proven_optimal
    assert res.bound == pytest.approx(res.objective, rel=1e-5)


def test_paper_ilp_honours_the_time_limit(instance) -> None:
    times, weights = instance(11, 7)
    res = solve_paper_ilp(times, weights, 0, time_limit_s=1.0)
    assert res.seconds < 5.0
    assert sorted(res.order.tolist()) == list(range(1, 12))
    assert res.bound is not None and res.gap is not None
    assert 0.0 <= res.bound < res.objective
    assert res.gap > 0.0 and not res.proven_optimal
    assert res.gap == pytest.approx((res.objective - res.bound) / res.objective)


def test_paper_ilp_start_elsewhere(instance, brute) -> None:
    times, weights = instance(5, 2)
    res = solve_paper_ilp(times, np.roll(weights, 2), 3)
    assert 3 not in res.order.tolist()
    w = np.roll(weights, 2)
    w[3] = 0.0
    assert res.objective == pytest.approx(brute(times, w, 3))
