"""``lmpath demo``: plan over an embedded synthetic scene (the town, or the wilderness), offline."""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import click

from lmpath.cli.app import cli
from lmpath.cli.commands_core import _report_done, _services
from lmpath.cli.export import apply_export_options, drone_option
from lmpath.cli.options import apply_planner_options, config_option, load_params, planner_options
from lmpath.errors import ConfigError

log = logging.getLogger("lmpath")

DEMO_RESTARTS = 3
#: Survey altitude of the wilderness demo (m AGL).
WILDERNESS_ALTITUDE_M = 80.0
#: the planners' time limit in the wilderness demo (s): a cap, not the stop. min-time's ~400 cells
#: end on the search's iteration limits in 70-120 s here, and the coverage-tsp baseline's LKH on
#: its trials in ~46 s, so the mission and the comparison are the same on every machine; the
#: default 30 s stopped both on the clock (a faster machine, another mission).
WILDERNESS_TIME_LIMIT_S = 900.0
DEMO_GSD_M = 0.5  # make_town's default resolution, which the demo uses


@cli.command("demo")
@click.option(
    "--out",
    "out_dir",
    default="demo-out",
    show_default=True,
    type=click.Path(file_okay=False, path_type=Path),
)
@click.option(
    "--layout", default="grid", show_default=True, help="Town layout (grid, suburb, industrial)."
)
@click.option(
    "--scene",
    type=click.Choice(["town", "wilderness"]),
    default="town",
    show_default=True,
    help="town: cars in a synthetic town; wilderness: lost hikers in a park (--subject hiker).",
)
@click.option(
    "--target", default=None, help="What is searched for (town: car, wilderness: lost hiker)."
)
@click.option(
    "--size",
    "size_text",
    default=None,
    help="Scene size WIDTHxHEIGHT in metres (town 600x400, wilderness 2400x1800): each side "
    "200-4000 m, at most 4.5 km^2 in all (a few minutes on 2 cores).",
)
@click.option(
    "--export", "export_formats", default=None, help="Also write these formats, e.g. kmz,kml."
)
@drone_option
@planner_options
@config_option
def demo_cmd(
    out_dir: Path,
    layout: str,
    scene: str,
    target: str | None,
    size_text: str | None,
    export_formats: str | None,
    drone: str | None,
    config_path: Path | None,
    **planner_values: Any,
) -> None:
    """Plan a search over an embedded synthetic scene (no network, no downloads)."""
    from lmpath.demo import make_town
    from lmpath.pipeline import check_outputs

    check_outputs(out_dir)  # before any work
    if scene == "wilderness":
        if layout != "grid":
            log.warning("--layout %s is ignored with --scene wilderness (towns only)", layout)
        planner_values = {**planner_values, "export_formats": export_formats, "drone": drone}
        _demo_wilderness(out_dir, target or "lost hiker", size_text, config_path, planner_values)
        return
    target = target or "car"
    size_text = size_text or "600x400"
    params = load_params(config_path)
    if (
        planner_values.get("restarts") is None
        and config_path is None
        and planner_values.get("planner") in (None, "min-time", "budget")
    ):
        # Three restarts finish on the iteration limit well inside the time limit, so the demo's
        # mission is the same on every machine (ten gain < 1 % on this scene).
        params = params.replace("planner", restarts=DEMO_RESTARTS)
    params = apply_planner_options(params, planner_values)
    params = apply_export_options(params, export_formats, drone)
    from lmpath.params_search import check_fleet_planner

    check_fleet_planner(params.planner.name, params.fleet)  # before the town is made
    # --seed seeds both the synthetic town and the planner: same seed, same scene, same mission.
    town = make_town(params.planner.seed, layout=layout, size_m=_parse_size(size_text))
    with _scene_folder(out_dir) as scene_dir:
        _demo_town_run(out_dir, scene_dir, town, target, params)


def _demo_town_run(out_dir: Path, scene_dir: Path, town: Any, target: str, params: Any) -> None:
    """Plan over the written town and write the output set, its ``scene/`` folder included."""
    from lmpath.demo import write_town

    files = write_town(town, scene_dir)
    note = (
        "Targets: the {n} ground-truth cars of the synthetic town inside the searchable "
        "area (placement rule in lmpath.demo.cars), each searched for in turn."
    )
    cars = town.frame.to_wgs84(town.cars_xy)
    _plan_scene(out_dir, scene_dir, files, target, params, cars, note, "cars")


def _parse_size(text: str) -> tuple[float, float]:
    try:
        w, h = (float(v) for v in text.lower().split("x"))
    except ValueError:
        raise ConfigError(
            f"--size must be WIDTHxHEIGHT in metres, e.g. 600x400, got {text!r}"
        ) from None
    from lmpath.demo.scene import MAX_PIXELS

    # the demo has no resolution option, so the pixel cap is a cap on the town's area
    max_m2 = MAX_PIXELS * DEMO_GSD_M**2
    if w * h > max_m2:
        raise ConfigError(
            f"--size {text} is too large: the demo town is drawn at {DEMO_GSD_M:g} m/px and holds "
            f"at most {MAX_PIXELS:,} pixels, so WIDTH x HEIGHT must stay within "
            f"{max_m2 / 1e6:g} km^2 (e.g. 4000x2500)"
        )
    if w * h > DEMO_MAX_M2:
        raise ConfigError(
            f"--size {text} is too large for the demo: {w * h / 1e6:g} km^2 means a "
            f"{w * h / DEMO_GSD_M**2 / 1e6:.0f}-Mpx town and ~{_demo_windows(w, h):,} prior windows "
            f"(the default 4.3 km^2 wilderness takes ~{_demo_windows(2400, 1800):,}); the demo "
            f"takes at most {DEMO_MAX_M2 / 1e6:g} km^2 (e.g. 2400x1800). For a larger area run "
            "`lmpath plan` on your own plan and imagery"
        )
    return w, h


#: The demo's largest scene: the town is drawn and segmented in a few minutes on 2 cores (issue 17:
#: 3000x3000 ran past 10 min, most of it drawing the town and segmenting ~11,600 windows).
DEMO_MAX_M2 = 4.5e6


def _demo_windows(w: float, h: float) -> int:
    """Sliding windows the default prior segments over a ``w`` x ``h`` m scene."""
    from lmpath.params import PriorParams

    prior = PriorParams()
    stride = prior.window_m * (1 - prior.overlap)

    def n(side: float) -> int:
        return max(1, math.ceil(max(0.0, side - prior.window_m) / stride - 1e-9) + 1)

    return n(w) * n(h)


#: Planners the demo compares against its own route (coverage-tsp is the paper's baseline).
DEMO_COMPARED = ("coverage-tsp", "lawnmower", "threshold")


def _demo_wilderness(
    out_dir: Path,
    target: str,
    size_text: str | None,
    config_path: Path | None,
    planner_values: dict[str, Any],
) -> None:
    """``lmpath demo --scene wilderness``: lost hikers around the trailhead (issue 16)."""
    from lmpath.demo.wilderness import make_wilderness

    params = load_params(config_path)
    if config_path is None:
        if planner_values.get("restarts") is None:
            params = params.replace("planner", restarts=DEMO_RESTARTS)
        if planner_values.get("time_limit_s") is None:
            params = params.replace("planner", time_limit_s=WILDERNESS_TIME_LIMIT_S)
    params = apply_planner_options(params, planner_values)
    params = apply_export_options(
        params, planner_values.get("export_formats"), planner_values.get("drone")
    )
    size = _parse_size(size_text) if size_text else (2400.0, 1800.0)
    wild = make_wilderness(params.planner.seed, size_m=size)
    with _scene_folder(out_dir) as scene_dir:
        _demo_wilderness_run(out_dir, scene_dir, wild, target, params, config_path)


def _demo_wilderness_run(
    out_dir: Path, scene_dir: Path, wild: Any, target: str, params: Any, config_path: Path | None
) -> None:
    """Plan over the written wilderness and write the output set, ``scene/`` included."""
    from lmpath.demo.wilderness import ECO, TERRAIN, write_wilderness

    files = write_wilderness(wild, scene_dir)
    # the find-location shares weigh the context labels; the ring is centred on the car park
    params = params.replace("prior", fusion="weighted")
    if config_path is None:  # 80 m AGL: a 2.4 km park in ~450 photo cells (40 m: ~1,800)
        params = params.replace("survey", altitude_m=WILDERNESS_ALTITUDE_M)
    params = params.replace(
        "subject",
        name=params.subject.name or "hiker",
        terrain=TERRAIN,
        eco=ECO,
        ipp=params.subject.ipp or wild.ipp_latlon,
    )
    note = (
        "Targets: the {n} lost hikers of the wilderness scene inside the searchable area, placed "
        "by ISRID's hiker distance rings and find-location shares around the car park (rule in "
        "lmpath.demo.wilderness), each searched for in turn."
    )
    hikers = wild.frame.to_wgs84(wild.hikers_xy)
    _plan_scene(out_dir, scene_dir, files, target, params, hikers, note, "hikers")


def _plan_scene(
    out_dir: Path,
    scene_dir: Path,
    files: dict[str, Path],
    target: str,
    params: Any,
    targets_lonlat: Any,
    note: str,
    what: str,
) -> None:
    """Plan over a written demo scene with its image and its own map (map.osm) as context, then
    write the output set: mission, layers, the report against the baselines, ``scene/``."""
    from lmpath.pipeline import run_plan, write_outputs

    outcome = run_plan(
        files["plan"],
        target,
        params,
        imagery=str(files["image"]),
        services=_services(params, None),
        context=str(files["map"]),
    )
    paths = write_outputs(
        outcome,
        out_dir,
        input_plan=files["plan"],
        extra=lambda folder: {
            "report": _demo_report(outcome, targets_lonlat, note, folder / "report.html"),
            "scene": _move_scene(scene_dir, folder),
        },
    )
    _report_done(outcome, paths)
    click.echo(f"scene (image, classes, {what}, plan, map.osm) in {out_dir / 'scene'}/")
    log.debug("summary: %s", json.dumps(outcome.stage_seconds))


@contextmanager
def _scene_folder(out_dir: Path) -> Iterator[Path]:
    """A scratch folder beside ``out_dir`` for the demo's scene, removed unless moved into the set.

    The scene is written before planning (the pipeline reads its files) and then moved into the
    output set's staging folder, so a rerun or an interrupted run never leaves one run's scene
    beside another run's mission.
    """
    parent = out_dir.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", suffix=".scene", dir=parent))
    try:
        yield scratch / "scene"
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _move_scene(scene_dir: Path, folder: Path) -> Path:
    """Move the written scene into the staging ``folder`` of the output set."""
    return Path(shutil.move(str(scene_dir), str(folder / "scene")))


def _demo_report(outcome: Any, targets_lonlat: Any, note: str, path: Path) -> Path:
    """Fly the demo's route and the baselines over the targets; write ``report.html``."""
    from lmpath.planning import plan_route
    from lmpath.report import write_report
    from lmpath.simulation.evaluate import evaluate_routes
    from lmpath.simulation.runner import build_report_context, flight_model, planner_settings
    from lmpath.simulation.targets import inside_area

    routes = {outcome.route.planner: outcome.route}
    for name in DEMO_COMPARED:
        if name not in routes:
            settings = planner_settings(outcome.params, name, outcome.route.path_length_m)
            routes[name] = plan_route(outcome.problem, settings.planner)
    frame = outcome.area.frame
    cars = frame.to_local(targets_lonlat)
    cars = cars[inside_area(outcome.area, cars)]
    evaluation = evaluate_routes(
        routes,
        cars,
        flight_model(outcome),
        baseline="coverage-tsp",
        seed=outcome.params.planner.seed,
    )
    notes = (note.format(n=len(cars)),)
    ctx = build_report_context(outcome, evaluation, notes)
    if outcome.image_prior is not None and outcome.map_prior is not None:
        w = outcome.params.context.weight
        subject = outcome.prior_info.get("subject", {})
        ring = " x distance ring" if subject else ""
        fused = f"fused ({1 - w:g} image + {w:g} map){ring}"
        if str(subject.get("context", "")).startswith("map find shares"):
            fused = "distance ring x map find shares (the map wins over the image)"
        ctx = dataclasses.replace(
            ctx,
            priors=(
                ("image prior", outcome.image_prior),
                ("map prior (map.osm)", outcome.map_prior),
                (fused, outcome.heatmap),
            ),
        )
    return write_report(path, context=ctx)
