"""Search-effectiveness metrics over simulated times-to-find.

How targets that are never found count
--------------------------------------
- ``mean/median/p90`` are over the targets that were found, always reported beside
  ``found_fraction`` (a planner that skips half the area must not look fast).
- ``penalised_mean_s`` counts every unfound target at a penalty time (by default the mission's
  duration: it was at least not found before the drone landed), so it is a lower bound on the true
  mean; with the penalty as horizon it equals ``horizon * (1 - auc)`` of the found-vs-time curve.
- The win rate of A over B counts a target as a win only when A finds it strictly sooner (a target
  A finds and B never does is a win); ties (equal times, both unfound included) are not wins, and
  every target stays in the denominator. Ties and both-unfound are reported separately.

Examples
--------
>>> a = np.array([1.0, 2.0, np.inf, 5.0])
>>> b = np.array([2.0, 2.0, np.inf, 4.0])
>>> w = win_rate(a, b)
>>> (w.wins, w.ties, w.both_unfound, w.losses, w.rate)
(1, 2, 1, 1, 0.25)
>>> float(found_within(a, 2.0))
0.5
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from lmpath.errors import SimulationError


def _times(name: str, t: np.ndarray) -> np.ndarray:
    a = np.asarray(t, dtype=np.float64).reshape(-1)
    if a.size == 0:
        raise SimulationError(f"{name}: no targets to score")
    if np.isnan(a).any() or (a < 0).any():
        raise SimulationError(f"{name}: times must be >= 0 or inf, got NaN or a negative value")
    return a


@dataclass(frozen=True)
class WinRate:
    """Paired comparison of two planners over the same targets (see module notes).

    Attributes
    ----------
    wins, losses, ties
        Targets A finds strictly sooner / strictly later / at the same time as B.
    both_unfound
        Ties where neither finds the target (included in ``ties``).
    n
        Targets compared.
    rate
        ``wins / n``.
    ci
        95 % bootstrap interval of ``rate`` (None when not computed).
    """

    wins: int
    losses: int
    ties: int
    both_unfound: int
    n: int
    rate: float
    ci: tuple[float, float] | None = None


def win_rate(
    times_a: np.ndarray,
    times_b: np.ndarray,
    *,
    n_boot: int = 0,
    rng: np.random.Generator | int = 0,
) -> WinRate:
    """Share of targets A finds strictly sooner than B; ``n_boot > 0`` adds a bootstrap interval."""
    a, b = _times("planner A", times_a), _times("baseline", times_b)
    if a.shape != b.shape:
        raise SimulationError(f"win rate needs paired targets, got {a.size} and {b.size} times")
    win = a < b
    loss = a > b
    tie = ~win & ~loss  # equal times, inf == inf included
    both = np.isinf(a) & np.isinf(b)
    ci = None
    if n_boot > 0:
        ci = bootstrap_ci(win.astype(np.float64), np.mean, n_boot=n_boot, rng=rng)
    return WinRate(
        int(win.sum()),
        int(loss.sum()),
        int(tie.sum()),
        int(both.sum()),
        a.size,
        float(win.mean()),
        ci,
    )


@dataclass(frozen=True)
class TimeStats:
    """Time-to-find summary of one planner (seconds; see module notes for unfound targets)."""

    n: int
    found_fraction: float
    mean_s: float | None
    median_s: float | None
    p90_s: float | None
    penalised_mean_s: float
    penalty_s: float
    mean_ci: tuple[float, float] | None = None


def time_stats(
    times_s: np.ndarray,
    *,
    penalty_s: float,
    n_boot: int = 0,
    rng: np.random.Generator | int = 0,
) -> TimeStats:
    """Mean, median and p90 over the found targets, the found fraction and the penalised mean.

    ``penalty_s`` is the time charged to each unfound target in ``penalised_mean_s`` (e.g. the
    mission duration); ``n_boot > 0`` adds a bootstrap interval of the mean over found targets.

    Examples
    --------
    >>> s = time_stats(np.array([10.0, 20.0, np.inf]), penalty_s=100.0)
    >>> (s.mean_s, s.found_fraction, s.penalised_mean_s)
    (15.0, 0.6666666666666666, 43.333333333333336)
    """
    t = _times("time-to-find", times_s)
    if not (np.isfinite(penalty_s) and penalty_s >= 0):
        raise SimulationError(f"penalty must be a finite time >= 0, got {penalty_s}")
    f = t[np.isfinite(t)]
    pen = float(np.where(np.isfinite(t), t, penalty_s).mean())
    if f.size == 0:
        return TimeStats(t.size, 0.0, None, None, None, pen, penalty_s)
    ci = bootstrap_ci(f, np.mean, n_boot=n_boot, rng=rng) if n_boot > 0 else None
    return TimeStats(
        t.size,
        f.size / t.size,
        float(f.mean()),
        float(np.median(f)),
        float(np.percentile(f, 90)),
        pen,
        float(penalty_s),
        ci,
    )


def found_curve(values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Share of all targets found by each grid value (time or distance); unfound stay in the total.

    Examples
    --------
    >>> found_curve(np.array([1.0, 3.0, np.inf, 2.0]), np.array([0.0, 2.0, 10.0])).tolist()
    [0.0, 0.5, 0.75]
    """
    v = np.sort(_times("found curve", values))
    return np.searchsorted(v, np.asarray(grid, dtype=np.float64), side="right") / v.size


def found_within(times_s: np.ndarray, budget_s: float) -> float:
    """Share of targets found within ``budget_s`` (a time, or a distance with distances)."""
    return float(found_curve(times_s, np.array([budget_s]))[0])


def auc_found(times_s: np.ndarray, horizon_s: float) -> float:
    """Area under the found-vs-time curve on [0, horizon], divided by the horizon (1 = instant).

    Equals ``1 - mean(min(t, horizon)) / horizon``.

    Examples
    --------
    >>> auc_found(np.array([0.0, 5.0, np.inf]), 10.0)
    0.5
    """
    if not (np.isfinite(horizon_s) and horizon_s > 0):
        raise SimulationError(f"horizon must be a positive time, got {horizon_s}")
    t = _times("found curve", times_s)
    return float(1.0 - np.minimum(t, horizon_s).mean() / horizon_s)


def bootstrap_ci(
    values: np.ndarray,
    stat: Callable[[np.ndarray], float],
    *,
    n_boot: int = 1000,
    level: float = 0.95,
    rng: np.random.Generator | int = 0,
) -> tuple[float, float]:
    """Percentile bootstrap interval of ``stat`` over ``values`` (resampled with replacement).

    ``stat`` must accept ``axis=1`` on a (n_boot, n) array (numpy reductions do), so it is
    evaluated in one vectorised call.
    """
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    if v.size == 0:
        raise SimulationError("bootstrap needs at least one value")
    if not 0 < level < 1:
        raise SimulationError(f"confidence level must be in (0, 1), got {level}")
    gen = np.random.default_rng(rng)
    idx = gen.integers(0, v.size, size=(n_boot, v.size))
    stats = np.asarray(stat(v[idx], axis=1), dtype=np.float64)  # type: ignore[call-arg]
    alpha = (1 - level) / 2
    lo, hi = np.quantile(stats, [alpha, 1 - alpha])
    return float(lo), float(hi)
