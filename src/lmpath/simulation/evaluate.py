"""Fly several planners' routes over the same targets and compare them with a baseline.

Every route sees the same targets and the same detection draws (common random numbers: target
``i`` needs the same number of looks under every planner), so differences come from the routes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from lmpath.errors import SimulationError
from lmpath.simulation.compare import Comparison, compare
from lmpath.simulation.simulate import SimResult, simulate
from lmpath.types import Route


@dataclass(frozen=True)
class FlightModel:
    """How the routes are flown and looked at (see :func:`~lmpath.simulation.simulate`)."""

    speed_m_s: float
    footprint_m: tuple[float, float]
    dwell_s: float = 0.0
    line_angle_rad: float = 0.0
    mode: str = "waypoint"
    p_detect: float = 1.0
    yaw: str = "fixed"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready settings."""
        return {
            "speed_m_s": self.speed_m_s,
            "footprint_m": [float(self.footprint_m[0]), float(self.footprint_m[1])],
            "dwell_s": self.dwell_s,
            "line_angle_deg": float(np.degrees(self.line_angle_rad)),
            "mode": self.mode,
            "p_detect": self.p_detect,
            "yaw": self.yaw,
        }


@dataclass(frozen=True, eq=False)
class Evaluation:
    """The routes, what each found and their comparison."""

    routes: dict[str, Route]
    results: dict[str, SimResult]
    comparison: Comparison
    targets_xy: np.ndarray
    flight: FlightModel
    seeable: np.ndarray | None = None  # (n,) targets a reachable photo can see, if known

    def to_dict(self) -> dict[str, Any]:
        """``comparison`` records plus each route's own figures and the flight model; with
        ``seeable``, each planner's ``found_fraction_seeable`` (over those targets)."""
        out = self.comparison.to_dict()
        see = self.seeable
        for name, rec in out["planners"].items():
            if see is not None:
                found = self.results[name].found[see]
                rec["found_fraction_seeable"] = float(found.mean()) if len(found) else None
            r = self.routes[name]
            rec["route_path_length_m"] = float(r.path_length_m)
            rec["route_expected_time_s"] = float(r.expected_time_s)
            rec["n_waypoints_visited"] = len(r.order)
        out["flight"] = self.flight.to_dict()
        out["n_targets"] = len(self.targets_xy)
        if see is not None:
            out["n_seeable_targets"] = int(see.sum())
        return out


def evaluate_routes(
    routes: Mapping[str, Route],
    targets_xy: np.ndarray,
    flight: FlightModel,
    *,
    baseline: str,
    seed: int = 0,
    n_boot: int = 1000,
    seeable: np.ndarray | None = None,
) -> Evaluation:
    """Simulate every route over ``targets_xy`` and score each against ``routes[baseline]``.

    ``seeable`` (n,) marks the targets some reachable photo can see
    (:func:`lmpath.simulation.targets.seeable_targets`); the record then gives each planner's
    found fraction over them too.

    Examples
    --------
    >>> from lmpath.types import Route
    >>> def r(name, wp):
    ...     path = np.vstack([[0, 0], wp, [0, 0]]).astype(float)
    ...     return Route(name, np.arange(len(wp)), path, np.r_[False, [True] * len(wp), False],
    ...                  np.zeros(len(wp)), 0.0, 0.0)
    >>> routes = {"near-first": r("near-first", [[10, 0], [50, 0]]),
    ...           "far-first": r("far-first", [[50, 0], [10, 0]])}
    >>> ev = evaluate_routes(routes, np.array([[10.0, 0]]), FlightModel(10.0, (5.0, 5.0)),
    ...                      baseline="far-first", n_boot=0)
    >>> ev.comparison.score("near-first").win.rate
    1.0
    """
    if not routes:
        raise SimulationError("no routes to evaluate")
    if baseline not in routes:
        raise SimulationError(
            f"baseline planner {baseline!r} has no route; have: {', '.join(routes)}"
        )
    targets = np.asarray(targets_xy, dtype=np.float64)
    if targets.ndim != 2 or targets.shape[1] != 2 or len(targets) == 0:
        raise SimulationError(f"need at least one target as an (n, 2) array, got {targets.shape}")
    results = {
        name: simulate(
            route,
            targets,
            speed_m_s=flight.speed_m_s,
            footprint_m=flight.footprint_m,
            dwell_s=flight.dwell_s,
            mode=flight.mode,
            p_detect=flight.p_detect,
            rng=seed,  # the same draws for every planner
            line_angle_rad=flight.line_angle_rad,
            yaw=flight.yaw,
        )
        for name, route in routes.items()
    }
    comp = compare(results, baseline=baseline, n_boot=n_boot, seed=seed)
    see = None if seeable is None else np.asarray(seeable, dtype=bool).reshape(len(targets))
    return Evaluation(dict(routes), results, comp, targets, flight, see)
