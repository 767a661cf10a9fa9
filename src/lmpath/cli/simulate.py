"""``lmpath simulate``: plan with several planners on one prior and fly them over targets.

The first planner run is the baseline (so its route can size the budget planner's default
budget); the others re-plan on the same waypoints and travel model. Writes
``DIR/simulation.json`` and ``DIR/report.html``.
"""

from __future__ import annotations

import dataclasses
import logging
from pathlib import Path
from typing import Any

import click
import numpy as np

from lmpath.cli.app import cli
from lmpath.cli.options import apply_planner_options, config_option, load_params
from lmpath.errors import ConfigError, SimulationError
from lmpath.params import Params

log = logging.getLogger("lmpath")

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


def load_targets(
    area: Any,
    *,
    points: Path | None,
    raster: Path | None,
    class_id: int | None,
    per: str,
    n: int | None,
    seed: int,
) -> tuple[np.ndarray, dict[str, Any]]:
    """Targets in the area's local frame, restricted to the searchable area, and their description."""
    from lmpath.simulation import load_target_points
    from lmpath.simulation.scenarios import pick_targets
    from lmpath.simulation.targets import inside_area

    if (points is None) == (raster is None):
        raise ConfigError("give exactly one of --targets POINTS.geojson or --target-raster")
    if points is not None:
        xy = load_target_points(points, area.frame)
        if n is not None:
            xy = pick_targets(xy, n, rng=seed)
        info: dict[str, Any] = {"source": str(points), "kind": "points"}
    else:
        assert raster is not None
        if class_id is None:
            raise ConfigError("--target-raster needs --target-class N")
        xy = _sample_raster(area, raster, class_id, per, 50 if n is None else n, seed)
        info = {"source": str(raster), "kind": "class-raster", "class": class_id, "per": per}
    inside = inside_area(area, xy)
    if not inside.all():
        log.warning(
            "%d of %d targets lie outside the searchable area: left out", (~inside).sum(), len(xy)
        )
    if not inside.any():
        raise SimulationError("no target lies inside the searchable area", path=points or raster)
    info.update(n_outside_area_left_out=int((~inside).sum()), seed=seed)
    return xy[inside], info


def _sample_raster(area: Any, path: Path, class_id: int, per: str, n: int, seed: int) -> np.ndarray:
    from lmpath.errors import ImageryError
    from lmpath.raster_io import read_geotiff
    from lmpath.simulation.targets import sample_classes_in_area

    try:
        classes = read_geotiff(path)
        return sample_classes_in_area(classes, area, class_id, n, per=per, rng=seed)
    except (ImageryError, SimulationError) as exc:
        raise SimulationError(exc.message, path=path) from None


def build_report_context(
    outcome: Any,
    evaluation: Any | None = None,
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
        notes=notes,
    )


@cli.command("simulate")
@click.argument("plan_path", metavar="PLAN", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--prior",
    "prior_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Probability GeoTIFF to plan on.",
)
@click.option(
    "--imagery", default=None, help="Or plan from imagery (a raster path, provider or URL)."
)
@click.option("--target", default="car", show_default=True, help="Target word (with --imagery).")
@click.option(
    "--targets",
    "points_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Ground-truth target points (GeoJSON, WGS84).",
)
@click.option(
    "--target-raster",
    "raster_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Ground-truth class raster (GeoTIFF) to draw targets from.",
)
@click.option("--target-class", "class_id", type=int, default=None, help="Class id of the target.")
@click.option(
    "--per",
    type=click.Choice(["object", "pixel"]),
    default="object",
    show_default=True,
    help="Draw one target per connected object of the class, or per pixel.",
)
@click.option(
    "--planners",
    "planners_text",
    default=None,
    help=f"Comma-separated planners (default: {','.join(DEFAULT_PLANNERS)}).",
)
@click.option("--baseline", default="coverage-tsp", show_default=True)
@click.option(
    "--n-targets", type=int, default=None, help="Targets to draw (default 50; all points)."
)
@click.option(
    "--seed", type=int, default=0, show_default=True, help="Seed of targets, looks, planners."
)
@click.option(
    "--mode", type=click.Choice(["waypoint", "sweep"]), default="waypoint", show_default=True
)
@click.option(
    "--p-detect", type=float, default=1.0, show_default=True, help="Detection probability per look."
)
@click.option("--altitude", "altitude_m", type=float, default=None, help="Flight altitude (m AGL).")
@click.option("--speed", "speed_m_s", type=float, default=None, help="Cruise speed (m/s).")
@click.option("--camera", default=None, help="Camera preset.")
@click.option(
    "--time-limit", "time_limit_s", type=float, default=None, help="Solver time limit (s)."
)
@click.option("--threshold", type=float, default=None, help="threshold planner: drop p_i < RHO.")
@click.option(
    "--keep-mass",
    type=float,
    default=None,
    help=f"threshold planner (default {DEFAULT_KEEP_MASS}).",
)
@click.option(
    "--budget-m",
    type=float,
    default=None,
    help="budget planner (default: half the baseline's path).",
)
@click.option(
    "--budget-s", type=float, default=None, help="budget planner: flight-time budget (s)."
)
@click.option("--dwell-s", type=float, default=None, help="Hover time at each waypoint (s).")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path))
@config_option
def simulate_cmd(
    plan_path: Path,
    prior_path: Path | None,
    imagery: str | None,
    target: str,
    points_path: Path | None,
    raster_path: Path | None,
    class_id: int | None,
    per: str,
    planners_text: str | None,
    baseline: str,
    n_targets: int | None,
    seed: int,
    mode: str,
    p_detect: float,
    altitude_m: float | None,
    speed_m_s: float | None,
    camera: str | None,
    out_dir: Path,
    config_path: Path | None,
    **planner_values: Any,
) -> None:
    """Compare planners on PLAN by flying them over ground-truth targets."""
    run_simulation(
        plan_path,
        out_dir,
        prior=prior_path,
        imagery=imagery,
        target=target,
        points=points_path,
        raster=raster_path,
        class_id=class_id,
        per=per,
        planners_text=planners_text,
        baseline=baseline,
        n_targets=n_targets,
        seed=seed,
        mode=mode,
        p_detect=p_detect,
        params=_params(config_path, altitude_m, speed_m_s, camera, seed, planner_values),
    )


def _params(
    config_path: Path | None,
    altitude_m: float | None,
    speed_m_s: float | None,
    camera: str | None,
    seed: int,
    planner_values: dict[str, Any],
) -> Params:
    params = load_params(config_path)
    params = params.replace("survey", altitude_m=altitude_m, speed_m_s=speed_m_s, camera=camera)
    return apply_planner_options(params, {**planner_values, "seed": seed})


def run_simulation(
    plan_path: Path,
    out_dir: Path,
    *,
    params: Params,
    prior: Path | None,
    imagery: str | None,
    target: str,
    points: Path | None,
    raster: Path | None,
    class_id: int | None,
    per: str,
    planners_text: str | None,
    baseline: str,
    n_targets: int | None,
    seed: int,
    mode: str,
    p_detect: float,
) -> dict[str, Path]:
    """The command's work, callable from Python (the bench uses it)."""
    from lmpath.atomic import write_json
    from lmpath.geo.area import build_search_area
    from lmpath.mission import read_plan
    from lmpath.pipeline import run_plan
    from lmpath.planning import plan_route
    from lmpath.progress import tqdm_progress
    from lmpath.report import write_report
    from lmpath.simulation.evaluate import FlightModel, evaluate_routes
    from lmpath.waypoints.lattice import lattice_angle

    if n_targets is not None and n_targets < 1:
        raise ConfigError(f"--n-targets must be >= 1, got {n_targets}")
    names = parse_planners(planners_text, baseline)
    # Targets first (cheap, and user errors surface before any planning).
    area = build_search_area(read_plan(plan_path))
    xy, info = load_targets(
        area, points=points, raster=raster, class_id=class_id, per=per, n=n_targets, seed=seed
    )
    outcome = run_plan(
        plan_path, target, planner_settings(params, baseline, None), prior=prior, imagery=imagery
    )
    routes = {baseline: outcome.route}
    settings = {baseline: dataclasses.asdict(outcome.params.planner)}
    for name in names[1:]:
        p = planner_settings(params, name, outcome.route.path_length_m)
        routes[name] = plan_route(outcome.problem, p.planner, progress=tqdm_progress)
        settings[name] = dataclasses.asdict(p.planner)
    if params.planner.turn_penalty_s > 0:
        log.warning("the simulator does not model the planners' turn penalty")
    fp = outcome.footprint
    flight = FlightModel(
        params.survey.speed_m_s,
        (fp.side_m, fp.front_m),
        params.planner.dwell_s,
        lattice_angle(outcome.area.area),
        mode,
        p_detect,
    )
    ev = evaluate_routes(routes, xy, flight, baseline=baseline, seed=seed)
    record = ev.to_dict() | {"targets": info, "planner_settings": settings, "plan": str(plan_path)}
    out_dir.mkdir(parents=True, exist_ok=True)
    notes = (
        f"{len(xy)} targets from {info['source']} ({info['kind']}); flight: "
        f"{mode} mode, p_detect {p_detect}, {params.survey.speed_m_s} m/s.",
    )
    ctx = build_report_context(outcome, ev, notes, show=names[1] if len(names) > 1 else None)
    paths = {
        "simulation": write_json(out_dir / "simulation.json", record),
        "report": write_report(out_dir / "report.html", context=ctx),
    }
    for name, rec in record["planners"].items():
        click.echo(
            f"{name:>14}: mean {_s(rec['mean_time_s'])}, found {rec['found_fraction']:.0%}, "
            f"win rate vs {baseline} {rec['win_rate_vs_baseline']:.0%}"
        )
    click.echo(f"outputs in {out_dir}/: simulation.json, report.html")
    return paths


def _s(v: float | None) -> str:
    return "-" if v is None else f"{v:.0f} s"
