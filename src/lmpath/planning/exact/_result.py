"""Turn an order and a proven bound into a :class:`~lmpath.planning.result.LatencyResult`."""

from __future__ import annotations

import math
import time

import numpy as np

from lmpath.planning.exact._instance import Instance, route_objective
from lmpath.planning.result import LatencyResult

# Relative slack under which a solver's bound counts as meeting the objective (float noise).
_TOL = 1e-9


def make_result(
    inst: Instance, order: np.ndarray, bound: float, t0: float, method: str
) -> LatencyResult:
    """Evaluate ``order`` on ``inst`` and report it against ``bound`` (clipped to [0, objective])."""
    order = np.asarray(order, dtype=np.int64)
    objective = route_objective(inst, order)
    b = 0.0 if not math.isfinite(bound) else max(0.0, float(bound))
    if b > objective * (1 + 1e-6) + 1e-9:
        raise AssertionError(f"{method}: bound {b} above objective {objective}")  # a solver bug
    b = min(b, objective)
    gap = 0.0 if objective <= 0 else (objective - b) / objective
    if gap < _TOL:
        gap = 0.0
    return LatencyResult(order, objective, b, gap, time.perf_counter() - t0, method)
