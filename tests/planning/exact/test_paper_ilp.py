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


def test_ctrl_c_stops_the_solve_at_once(instance) -> None:
    import _thread
    import threading
    import time

    times, weights = instance(25, 3)  # far from proven within the limit
    timer = threading.Timer(1.0, _thread.interrupt_main)  # Ctrl-C one second in
    t0 = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            solve_paper_ilp(times, weights, 0, time_limit_s=20.0)
    finally:
        timer.cancel()
    # was: HiGHS ran in the main thread, where Python sees no signal, until the 20 s limit
    assert time.perf_counter() - t0 < 5.0
    solver = [t for t in threading.enumerate() if t.name == "lmpath-highs"]
    for t in solver:  # it has stopped; its thread ends a moment after saying so
        t.join(1.0)
    assert not any(t.is_alive() for t in solver)
