"""Plan several planners on one mission and fly them over targets: what ``simulate`` and the bench share.

This is the one simulation module that drives the pipeline: :func:`plan_all` runs
:func:`lmpath.pipeline.run_plan` once with the baseline planner, then re-plans the same waypoints
and travel model with every other planner, so all routes are compared on equal terms.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lmpath.errors import ConfigError
from lmpath.params import Params
from lmpath.simulation.evaluate import Evaluation, FlightModel
from lmpath.types import Route

#: Planners compared when ``--planners`` is not given (those not installed are left out).
DEFAULT_PLANNERS = ("min-time", "threshold", "budget", "lawnmower", "coverage-tsp")
#: The threshold planner's default when neither --threshold nor --keep-mass is given.
DEFAULT_KEEP_MASS = 0.9
#: The budget planner's default distance budget, as a share of the baseline's path length.
DEFAULT_BUDGET_SHARE = 0.5


def parse_planners(text: str | None, baseline: str) -> list[str]:
    """Planner names to compare, the baseline first; unknown names raise :class:`ConfigError`."""
    from lmpath.planning import planners

    if text is None:
        names = [n for n in DEFAULT_PLANNERS if n in planners]
    else:
        names = [s.strip() for s in text.split(",") if s.strip()]
        if not names:
            raise ConfigError("--planners is empty")
        for n in names:
            planners.get(n)  # ConfigError listing the choices
    if baseline not in planners:
        planners.get(baseline)
    return [baseline, *(n for n in dict.fromkeys(names) if n != baseline)]


def planner_settings(params: Params, name: str, baseline_length_m: float | None) -> Params:
    """``params`` for planner ``name``, with defaults where that planner needs a setting."""
    p = dataclasses.replace(params.planner, name=name)
    if name == "threshold" and p.threshold is None and p.keep_mass is None:
        p = dataclasses.replace(p, keep_mass=DEFAULT_KEEP_MASS)
    if name == "budget" and p.budget_m is None and p.budget_s is None and baseline_length_m:
        p = dataclasses.replace(p, budget_m=DEFAULT_BUDGET_SHARE * baseline_length_m)
    return dataclasses.replace(params, planner=p)


@dataclass(frozen=True, eq=False)
class PlannedRoutes:
    """The pipeline outcome (baseline route) and every planner's route on the same problem."""

    outcome: Any
    routes: dict[str, Route]
    settings: dict[str, dict[str, Any]]


def plan_all(
    plan: Path,
    params: Params,
    names: list[str],
    *,
    target: str = "car",
    prior: Path | None = None,
    imagery: str | None = None,
    progress: Any = None,
    launch_lonlat: tuple[float, float] | None = None,
) -> PlannedRoutes:
    """Run the pipeline with ``names[0]`` (the baseline), then re-plan with the other planners.

    ``launch_lonlat``: the launch point instead of the plan's (``--launch``).
    """
    from lmpath.pipeline import run_plan
    from lmpath.planning import plan_route

    baseline = names[0]
    outcome = run_plan(
        plan,
        target,
        planner_settings(params, baseline, None),
        prior=prior,
        imagery=imagery,
        launch_lonlat=launch_lonlat,
    )
    routes = {baseline: outcome.route}
    settings = {baseline: dataclasses.asdict(outcome.params.planner)}
    for name in names[1:]:
        p = planner_settings(params, name, outcome.route.path_length_m)
        routes[name] = plan_route(outcome.problem, p.planner, progress=progress)
        settings[name] = dataclasses.asdict(p.planner)
    return PlannedRoutes(outcome, routes, settings)


def flight_model(
    outcome: Any, *, mode: str = "waypoint", p_detect: float = 1.0, yaw: str = "fixed"
) -> FlightModel:
    """How the outcome's routes are flown: its speed, dwell, camera footprint and lattice angle."""
    from lmpath.waypoints.lattice import lattice_angle

    fp = outcome.footprint
    p = outcome.params
    return FlightModel(
        p.survey.speed_m_s,
        (fp.side_m, fp.front_m),
        p.planner.dwell_s,
        lattice_angle(outcome.area.area),
        mode,
        p_detect,
        yaw,
    )


def spread_note(effective: float, m: int) -> str:
    """One sentence on how concentrated the prior is at the lattice's scale (1 / sum p_i^2 of m).

    Above half the cells the prior is called broad (a judgement): on the demo towns at 40 m, with
    60-76 effective cells of 96-98, min-time's mean time-to-find was 0.76-1.09 of coverage-tsp's
    whatever the quality of the segmentation (bench/RESULTS.md).

    Examples
    --------
    >>> spread_note(76.0, 98)[:60]
    'The waypoint probabilities are worth 76 equally likely cells'
    """
    text = (
        f"The waypoint probabilities are worth {effective:.0f} equally likely cells of {m} "
        "(1 / sum p_i^2)"
    )
    if m and effective > 0.5 * m:
        return (
            f"{text}: the prior is broad at this lattice's scale, so a prior-guided order has "
            "little room to beat a coverage tour. Smaller photo cells (a lower altitude or a "
            "narrower camera) or a target with rarer context let the prior pay off."
        )
    return f"{text}: the prior is concentrated enough for the search order to matter."


def build_report_context(
    outcome: Any,
    evaluation: Evaluation | None = None,
    notes: tuple[str, ...] = (),
    *,
    show: str | None = None,
) -> Any:
    """A :class:`~lmpath.report.ReportContext` from a pipeline outcome (and an evaluation).

    ``show`` names the evaluated planner whose route the map draws (default: the outcome's).
    """
    from lmpath.pipeline import summary
    from lmpath.report import ReportContext

    s = summary(outcome)
    r = outcome.route
    if evaluation is not None and show is not None:
        r = evaluation.routes[show]
    labels = tuple(s["labels"])
    key_numbers = {
        "planner": r.planner,
        "expected_time_to_find_s": r.expected_time_s,
        "path_length_m": r.path_length_m,
        "n_waypoints": s["n_waypoints"],
        "n_waypoints_visited": len(r.order),
        "prior_effective_cells": s["prior_effective_cells"],
        "solver_gap": r.gap,
        "solver_seconds": r.solver_seconds,
        "footprint_m": s["camera"]["footprint_m"],
        "searchable_area_m2": s["searchable_area_m2"],
    }
    return ReportContext(
        title=f"lmpath: search for {outcome.target!r}",
        target=outcome.target,
        crs=outcome.area.frame.crs,
        image=outcome.image,
        heatmap=outcome.heatmap,
        fence=outcome.area.fence,
        no_fly=tuple(outcome.area.no_fly),
        launch_xy=outcome.area.launch_xy,
        waypoints_xy=outcome.waypoints.xy,
        waypoints_p=outcome.waypoints.p,
        route_path_xy=r.path_xy,
        route_is_waypoint=r.path_is_waypoint,
        route_planner=r.planner,
        labels=labels,
        labels_source=s.get("label_source") or "",
        comparison=None if evaluation is None else evaluation.comparison.to_dict(),
        found_times={}
        if evaluation is None
        else {k: v.times_s for k, v in evaluation.results.items()},
        found_distances={}
        if evaluation is None
        else {k: v.distance_m for k, v in evaluation.results.items()},
        key_numbers=key_numbers,
        stage_seconds=dict(outcome.stage_seconds),
        attribution=outcome.attribution,
        notes=(
            *(f"Warning: {w}" for w in outcome.warnings),
            *notes,
            spread_note(s["prior_effective_cells"], s["n_waypoints"]),
        ),
    )
