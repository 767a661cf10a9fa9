"""Compare planners flown over the same targets: the records ``simulation.json`` holds."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from lmpath.errors import SimulationError
from lmpath.simulation.metrics import TimeStats, WinRate, auc_found, time_stats, win_rate
from lmpath.simulation.simulate import SimResult


@dataclass(frozen=True)
class PlannerScore:
    """One planner's scores against the baseline."""

    planner: str
    stats: TimeStats
    win: WinRate
    auc: float
    mission_s: float

    def to_dict(self) -> dict[str, Any]:
        """Flat JSON-ready record (``None`` where a value is undefined)."""
        s = self.stats
        return {
            "planner": self.planner,
            "n_targets": s.n,
            "mean_time_s": s.mean_s,
            "median_time_s": s.median_s,
            "p90_time_s": s.p90_s,
            "mean_time_ci95_s": None if s.mean_ci is None else list(s.mean_ci),
            "found_fraction": s.found_fraction,
            "penalised_mean_time_s": s.penalised_mean_s,
            "win_rate_vs_baseline": self.win.rate,
            "win_rate_ci95": None if self.win.ci is None else list(self.win.ci),
            "wins": self.win.wins,
            "losses": self.win.losses,
            "ties": self.win.ties,
            "both_unfound": self.win.both_unfound,
            "auc_found_vs_time": self.auc,
            "mission_s": self.mission_s,
        }


@dataclass(frozen=True)
class Comparison:
    """Every planner's scores, the baseline they are paired against and the common horizon."""

    baseline: str
    horizon_s: float
    scores: tuple[PlannerScore, ...]

    def score(self, planner: str) -> PlannerScore:
        """The scores of one planner."""
        for s in self.scores:
            if s.planner == planner:
                return s
        raise SimulationError(f"no simulation result for planner {planner!r}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``{"baseline": ..., "horizon_s": ..., "planners": {name: record}}``."""
        return {
            "baseline": self.baseline,
            "horizon_s": self.horizon_s,
            "unfound_penalty": "penalised_mean_time_s charges unfound targets horizon_s",
            "planners": {s.planner: s.to_dict() for s in self.scores},
        }


def compare(
    results: Mapping[str, SimResult],
    *,
    baseline: str,
    horizon_s: float | None = None,
    n_boot: int = 1000,
    seed: int = 0,
) -> Comparison:
    """Score every result against ``results[baseline]`` on the same targets.

    ``horizon_s`` (the penalty for unfound targets and the AUC horizon) defaults to the longest
    mission among the results, so every planner is charged the same.

    Examples
    --------
    >>> import numpy as np
    >>> a = SimResult("a", np.array([1.0, 2.0]), np.array([1.0, 2.0]), 10.0)
    >>> b = SimResult("b", np.array([3.0, np.inf]), np.array([3.0, np.inf]), 20.0)
    >>> c = compare({"a": a, "b": b}, baseline="b", n_boot=0)
    >>> c.score("a").win.rate, c.score("b").stats.penalised_mean_s
    (1.0, 11.5)
    """
    if baseline not in results:
        raise SimulationError(
            f"baseline {baseline!r} was not simulated; have: {', '.join(results) or '(none)'}"
        )
    base = results[baseline]
    sizes = {r.n_targets for r in results.values()}
    if len(sizes) != 1:
        raise SimulationError(f"planners were flown over different target sets: sizes {sizes}")
    horizon = max(r.mission_s for r in results.values()) if horizon_s is None else horizon_s
    horizon = max(horizon, 1e-9)
    scores = []
    for i, (name, r) in enumerate(results.items()):
        scores.append(
            PlannerScore(
                name,
                time_stats(r.times_s, penalty_s=horizon, n_boot=n_boot, rng=seed + i),
                win_rate(r.times_s, base.times_s, n_boot=n_boot, rng=seed + 1000 + i),
                auc_found(r.times_s, horizon),
                r.mission_s,
            )
        )
    return Comparison(baseline, float(horizon), tuple(scores))
