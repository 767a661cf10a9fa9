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
from lmpath.cli.options import (
    apply_launch_options,
    apply_planner_options,
    config_option,
    load_params,
)
from lmpath.errors import ConfigError, SimulationError
from lmpath.params import FleetParams, Params
from lmpath.simulation.runner import (
    DEFAULT_KEEP_MASS,
    DEFAULT_PLANNERS,
    build_report_context,
    flight_model,
    parse_planners,
    plan_all,
)

log = logging.getLogger("lmpath")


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
    help="Draw one target per connected object of the class (cars, boats), or per pixel: "
    "'pixel' is meant for area classes (roads, grass), where one connected network is one object.",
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
@click.option(
    "--yaw",
    type=click.Choice(["fixed", "heading"]),
    default="fixed",
    show_default=True,
    help="Camera yaw: fixed along the survey lines, or turning with each leg.",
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
@click.option("--uavs", type=int, default=None, help="Drones flying at once (fleet mode).")
@click.option(
    "--battery-s", type=float, default=None, help="Flight time per battery (s, fleet mode)."
)
@click.option("--swap-s", type=float, default=None, help="Battery swap time (s, default 120).")
@click.option(
    "--launch",
    "launch_texts",
    multiple=True,
    metavar="LAT,LON",
    help="Launch point instead of the plan's; repeated: one drone per launch (fleet mode).",
)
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
    yaw: str,
    altitude_m: float | None,
    speed_m_s: float | None,
    camera: str | None,
    out_dir: Path,
    config_path: Path | None,
    **planner_values: Any,
) -> None:
    """Compare planners on PLAN by flying them over ground-truth targets."""
    from lmpath.atomic import check_output_dir, output_set, write_json
    from lmpath.geo.area import build_search_area
    from lmpath.mission import read_plan
    from lmpath.progress import tqdm_progress
    from lmpath.report import write_report
    from lmpath.simulation.evaluate import evaluate_routes

    # before any work; an input inside --out's output set would be replaced by this run's
    check_output_dir(out_dir, inputs=(plan_path, prior_path, points_path, raster_path, imagery))
    if n_targets is not None and n_targets < 1:
        raise ConfigError(f"--n-targets must be >= 1, got {n_targets}")
    if not 0 < p_detect <= 1:
        raise ConfigError(f"--p-detect must be in (0, 1], got {p_detect}")
    fleet_values = {k: planner_values.pop(k) for k in ("uavs", "battery_s", "swap_s")}
    launch_texts: tuple[str, ...] = planner_values.pop("launch_texts")
    params = _params(config_path, altitude_m, speed_m_s, camera, seed, planner_values)
    params = params.replace("fleet", **fleet_values)
    params, launch_lonlat = apply_launch_options(params, launch_texts)
    fleet = params.fleet
    if fleet.launches:  # [fleet] launches: the first is the launch, one drone each
        launch_lonlat = (fleet.launches[0][1], fleet.launches[0][0])
    fleet_mode = fleet.uavs > 1 or fleet.battery_s is not None or len(fleet.launches) > 1
    if fleet_mode:
        # fleet mode: min-time's fleet plan against the split coverage baseline (issue 14)
        _check_fleet_planners(params.planner.name, fleet, planners_text, baseline)
        names = ["coverage-tsp"]
        params = dataclasses.replace(params, fleet=FleetParams())
    else:
        names = parse_planners(planners_text, baseline)
    # Targets first (cheap, and user errors surface before any planning).
    plan_file = read_plan(plan_path)
    area = build_search_area(plan_file)
    if len(fleet.launches) > 1:  # each launch checked before any work, named when wrong
        from lmpath.planning.fleet_launch import launch_points

        launch_points(plan_file, area, fleet.launches)
    xy, info = load_targets(
        area,
        points=points_path,
        raster=raster_path,
        class_id=class_id,
        per=per,
        n=n_targets,
        seed=seed,
    )
    planned = plan_all(
        plan_path,
        params,
        names,
        target=target,
        prior=prior_path,
        imagery=imagery,
        progress=tqdm_progress,
        launch_lonlat=launch_lonlat,
    )
    if params.planner.turn_penalty_s > 0:
        log.warning("the simulator does not model the planners' turn penalty")
    flight = flight_model(planned.outcome, mode=mode, p_detect=p_detect, yaw=yaw)
    if names == ["coverage-tsp"] and fleet_mode:
        _fleet_done(planned.outcome, fleet, xy, flight, seed, out_dir, info)
        return
    from lmpath.simulation.targets import seeable_targets

    outcome = planned.outcome
    seeable = seeable_targets(
        xy,
        reach=outcome.problem.graph.reachable_region(),
        area=outcome.area.area,
        angle=flight.line_angle_rad,
        footprint_m=flight.footprint_m,
    )
    ev = evaluate_routes(planned.routes, xy, flight, baseline=baseline, seed=seed, seeable=seeable)
    record = ev.to_dict() | {
        "targets": info,
        "planner_settings": planned.settings,
        "plan": str(plan_path),
    }
    notes = (
        f"{len(xy)} targets from {info['source']} ({info['kind']}); flight: "
        f"{mode} mode, p_detect {p_detect}, {yaw} yaw, {params.survey.speed_m_s} m/s.",
    )
    show = names[1] if len(names) > 1 else None
    ctx = build_report_context(planned.outcome, ev, notes, show=show)
    with output_set(out_dir) as staging:  # both files appear together, or neither
        write_json(staging / "simulation.json", record)
        write_report(staging / "report.html", context=ctx)
    for name, rec in record["planners"].items():
        seen = rec.get("found_fraction_seeable")
        click.echo(
            f"{name:>14}: mean {_s(rec['mean_time_s'])}, found {rec['found_fraction']:.0%}"
            + (f" ({seen:.0%} of the seeable)" if seen is not None else "")
            + f", win rate vs {baseline} {rec['win_rate_vs_baseline']:.0%}"
        )
    click.echo(f"outputs in {out_dir}/: simulation.json, report.html")


def _fleet_done(
    outcome: Any, fleet: Any, xy: Any, flight: Any, seed: int, out_dir: Path, info: Any
) -> None:
    from lmpath.atomic import write_json
    from lmpath.simulation.fleet_eval import evaluate_fleet

    launches_xy = None
    if len(fleet.launches) > 1:
        from lmpath.planning.fleet_launch import launch_points

        launches_xy = launch_points(outcome.plan, outcome.area, fleet.launches)[1:]
    record = evaluate_fleet(outcome, fleet, xy, flight, seed=seed, launches_xy=launches_xy)
    record |= {"targets": info}
    write_json(out_dir / "simulation.json", record)
    base = record["baseline"]
    for name, rec in record["planners"].items():
        click.echo(
            f"{name:>18}: mean {_s(rec['mean_time_s'])}, found {rec['found_fraction']:.0%}, "
            f"penalised mean {_s(rec['penalised_mean_time_s'])}, "
            f"win rate vs {base} {rec['win_rate_vs_baseline']:.0%}"
        )
    click.echo(f"outputs in {out_dir}/: simulation.json (fleet mode writes no report.html)")


def _check_fleet_planners(
    planner: str, fleet: FleetParams, planners_text: str | None, baseline: str
) -> None:
    """Fleet mode flies min-time's fleet plan and the split coverage tour, nothing else."""
    from lmpath.params_search import check_fleet_planner

    check_fleet_planner(planner, fleet)
    others = [n for n in parse_planners(planners_text, baseline) if n not in FLEET_FLOWN]
    if planners_text is not None and others:
        raise ConfigError(
            f"--planners {','.join(others)}: with --uavs, --battery-s or several --launch, "
            "simulate flies min-time's fleet plan against the split coverage-tsp tour only"
        )
    if baseline != "coverage-tsp":
        raise ConfigError(
            f"--baseline {baseline}: with --uavs, --battery-s or several --launch, the "
            "baseline is the coverage-tsp tour split between the drones"
        )


FLEET_FLOWN = ("min-time", "coverage-tsp")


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


def _s(v: float | None) -> str:
    return "-" if v is None else f"{v:.0f} s"
