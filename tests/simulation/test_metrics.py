from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import SimulationError
from lmpath.simulation.metrics import (
    auc_found,
    bootstrap_ci,
    found_curve,
    found_within,
    time_stats,
    win_rate,
)

INF = np.inf


def test_win_rate_counts_wins_losses_ties_and_both_unfound() -> None:
    a = np.array([1.0, 5.0, 3.0, INF, 2.0, INF])
    b = np.array([2.0, 4.0, 3.0, INF, INF, 1.0])
    w = win_rate(a, b)
    assert (w.wins, w.losses, w.ties, w.both_unfound, w.n) == (2, 2, 2, 1, 6)
    assert w.rate == pytest.approx(2 / 6)
    assert w.ci is None


def test_win_rate_is_antisymmetric_up_to_ties() -> None:
    rng = np.random.default_rng(0)
    a = np.round(rng.exponential(10, 500))
    b = np.round(rng.exponential(10, 500))
    ab, ba = win_rate(a, b), win_rate(b, a)
    assert ab.wins == ba.losses and ab.ties == ba.ties
    assert ab.rate + ba.rate + ab.ties / ab.n == pytest.approx(1.0)


def test_win_rate_bootstrap_interval_holds_the_rate_and_is_seeded() -> None:
    rng = np.random.default_rng(1)
    a, b = rng.exponential(5, 200), rng.exponential(10, 200)
    w = win_rate(a, b, n_boot=500, rng=3)
    assert w.ci is not None
    assert w.ci[0] < w.rate < w.ci[1]
    assert win_rate(a, b, n_boot=500, rng=3).ci == w.ci


def test_win_rate_needs_paired_targets() -> None:
    with pytest.raises(SimulationError, match="paired"):
        win_rate(np.ones(3), np.ones(4))


def test_time_stats_over_found_targets_and_penalised_mean() -> None:
    t = np.array([10.0, 20.0, 30.0, 40.0, INF])
    s = time_stats(t, penalty_s=200.0)
    assert s.found_fraction == 0.8
    assert s.mean_s == 25.0 and s.median_s == 25.0
    assert s.p90_s == pytest.approx(37.0)
    assert s.penalised_mean_s == pytest.approx((100 + 200) / 5)


def test_time_stats_with_nothing_found() -> None:
    s = time_stats(np.full(3, INF), penalty_s=50.0)
    assert s.found_fraction == 0.0 and s.mean_s is None and s.penalised_mean_s == 50.0


def test_time_stats_rejects_bad_times_and_penalty() -> None:
    with pytest.raises(SimulationError, match="NaN"):
        time_stats(np.array([1.0, np.nan]), penalty_s=1.0)
    with pytest.raises(SimulationError, match="no targets"):
        time_stats(np.array([]), penalty_s=1.0)
    with pytest.raises(SimulationError, match="penalty"):
        time_stats(np.array([1.0]), penalty_s=INF)


def test_found_curve_is_monotone_and_keeps_unfound_in_the_total() -> None:
    t = np.random.default_rng(2).exponential(10, 1000)
    t[::4] = INF
    grid = np.linspace(0, 100, 50)
    f = found_curve(t, grid)
    assert (np.diff(f) >= 0).all()
    assert f[-1] <= 0.75 and f[-1] > 0.7
    assert found_within(t, 1e9) == pytest.approx(0.75)


def test_auc_equals_one_minus_truncated_mean_over_horizon() -> None:
    t = np.array([0.0, 3.0, 7.0, INF])
    h = 10.0
    grid = np.linspace(0, h, 100_001)
    numeric = np.trapezoid(found_curve(t, grid), grid) / h
    assert auc_found(t, h) == pytest.approx(numeric, abs=1e-4)
    assert auc_found(t, h) == pytest.approx(1 - (0 + 3 + 7 + 10) / 4 / h)
    with pytest.raises(SimulationError, match="horizon"):
        auc_found(t, 0.0)


def test_bootstrap_ci_covers_the_mean_and_narrows_with_n() -> None:
    rng = np.random.default_rng(4)
    small = bootstrap_ci(rng.normal(5, 1, 50), np.mean, rng=0)
    big = bootstrap_ci(rng.normal(5, 1, 5000), np.mean, rng=0)
    assert small[0] < 5 < small[1] and big[0] < 5 < big[1]
    assert big[1] - big[0] < small[1] - small[0]
    with pytest.raises(SimulationError, match="level"):
        bootstrap_ci(np.ones(3), np.mean, level=1.0)
