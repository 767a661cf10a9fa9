"""Search-effectiveness evaluation: fly routes over targets, score planners against a baseline."""

from lmpath.simulation.compare import Comparison, PlannerScore, compare
from lmpath.simulation.evaluate import Evaluation, FlightModel, evaluate_routes
from lmpath.simulation.metrics import (
    TimeStats,
    WinRate,
    auc_found,
    bootstrap_ci,
    found_curve,
    found_within,
    time_stats,
    win_rate,
)
from lmpath.simulation.simulate import MODES, SimResult, simulate
from lmpath.simulation.targets import (
    count_objects,
    load_target_points,
    sample_from_classes,
    sample_from_density,
)

__all__ = [
    "MODES",
    "Comparison",
    "Evaluation",
    "FlightModel",
    "PlannerScore",
    "SimResult",
    "TimeStats",
    "WinRate",
    "auc_found",
    "bootstrap_ci",
    "compare",
    "count_objects",
    "evaluate_routes",
    "found_curve",
    "found_within",
    "load_target_points",
    "sample_from_classes",
    "sample_from_density",
    "simulate",
    "time_stats",
    "win_rate",
]
