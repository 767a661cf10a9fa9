"""The core command: ``plan`` (the whole pipeline on a .plan); ``demo`` is in :mod:`lmpath.cli.demo`."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import click

from lmpath.cli.app import cli, echo_warnings
from lmpath.cli.export import apply_export_options, drone_option
from lmpath.cli.options import (
    apply_launch_options,
    apply_planner_options,
    apply_subject_options,
    config_option,
    env,
    load_params,
    planner_options,
    split_labels,
    subject_options,
)
from lmpath.params import Params
from lmpath.progress import tqdm_progress

log = logging.getLogger("lmpath")


def _services(params: Params, imagery: str | None) -> Any:
    from lmpath.cli.tiles import tile_token_from_env
    from lmpath.pipeline import Services

    return Services(
        llm_api_key=env("OPENAI_API_KEY") if params.labels.llm != "offline" else None,
        tile_token=None if imagery is None else tile_token_from_env(imagery),
        progress=tqdm_progress,
    )


def _user_cache(kind: str) -> Path:
    """``$XDG_CACHE_HOME/lmpath/KIND`` or ``~/.cache/lmpath/KIND``."""
    root = env("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "lmpath" / kind


@cli.command("plan")
@click.argument("plan_path", metavar="PLAN", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--target", required=True, help='What is searched for, e.g. "car".')
@click.option(
    "--imagery",
    default=None,
    help="Local raster (GeoTIFF, .mbtiles, z/x/y folder), provider (esri, mapbox, google) "
    "or an XYZ URL template.",
)
@click.option(
    "--prior",
    "prior_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Plan on this probability GeoTIFF instead (skips imagery, labels, segmentation).",
)
@click.option(
    "--context",
    default=None,
    help="Map context: osm (the Overpass API) or a .osm/.osm.pbf/.osm.bz2 map or a "
    ".geojson/.gpkg layer with a 'label' property; works without --imagery.",
)
@click.option(
    "--context-weight",
    type=float,
    default=None,
    help="With --imagery: fused = (1 - W) * image prior + W * map prior (default 0.5).",
)
@click.option(
    "--overpass-url", default=None, help="--context osm: the Overpass interpreter endpoint."
)
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path))
@click.option("--altitude", "altitude_m", type=float, default=None, help="Flight altitude (m AGL).")
@click.option("--speed", "speed_m_s", type=float, default=None, help="Cruise speed (m/s).")
@click.option("--camera", default=None, help="Camera preset (see docs; default dji-mavic-3e).")
@click.option(
    "--launch",
    multiple=True,
    help="Launch point LAT,LON (overrides plannedHomePosition); give it several times for one "
    "drone per launch point, flying at once.",
)
@click.option(
    "--labels", "labels_text", default=None, help='Context labels, e.g. "parking lot,road".'
)
@click.option("--llm", default=None, help="Label source: offline (default) or openai.")
@click.option("--model", "llm_model", default=None, help="LLM model name (openai backend).")
@click.option(
    "--base-url", default=None, help="OpenAI-compatible base URL (default: OPENAI_BASE_URL)."
)
@click.option(
    "--segmenter",
    default=None,
    help="default (offline), learned, context (a model file), sam3 or clipseg.",
)
@click.option(
    "--trigger",
    default=None,
    type=click.Choice(["photo", "distance"]),
    help="Camera: a photo at each waypoint (default) or a distance trigger.",
)
@click.option(
    "--segmenter-model",
    default=None,
    help="Segmenter weights: a local folder or hub id (sam3, clipseg), or the .npz that "
    "bench/train_context.py or bench/train_segmenter.py writes (context, learned).",
)
@click.option(
    "--fusion",
    default=None,
    type=click.Choice(["sum", "max", "weighted"]),
    help="Label fusion: sum (paper), max, or weighted by the label weights.",
)
@click.option(
    "--uniform-share",
    type=float,
    default=None,
    help="Share of the probability spread evenly over the area, for a prior you do not fully "
    "trust (default 0).",
)
@click.option(
    "--target-evidence",
    type=float,
    default=None,
    help="Weight in [0, 1] of the target itself seen in the image (compact objects of its size); "
    "for imagery taken just before the flight (default 0).",
)
@click.option(
    "--gsd", "gsd_m", type=float, default=None, help="Web tiles: ground resolution (m/px)."
)
@click.option("--zoom", type=int, default=None, help="Web tiles: zoom level (instead of --gsd).")
@click.option(
    "--tile-cache",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Web tiles: cache folder (default ~/.cache/lmpath/tiles).",
)
@click.option("--max-tiles", type=int, default=None, help="Web tiles: refuse mosaics needing more.")
@click.option(
    "--offline", is_flag=True, default=None, help="Web tiles and Overpass: use the cache alone."
)
@click.option(
    "--allow-missing", is_flag=True, default=None, help="Web tiles: leave failures as nodata."
)
@click.option(
    "--export",
    "export_formats",
    default=None,
    help="Also write the mission as these formats beside mission.plan, e.g. kmz,waypoints,kml "
    "(kmz: DJI WPML, waypoints: Mission Planner, kml: Google Earth, geojson).",
)
@drone_option
@planner_options
@subject_options
@config_option
def plan_cmd(
    plan_path: Path,
    target: str,
    imagery: str | None,
    prior_path: Path | None,
    context: str | None,
    context_weight: float | None,
    overpass_url: str | None,
    out_dir: Path,
    altitude_m: float | None,
    speed_m_s: float | None,
    camera: str | None,
    launch: tuple[str, ...],
    labels_text: str | None,
    llm: str | None,
    llm_model: str | None,
    base_url: str | None,
    segmenter: str | None,
    trigger: str | None,
    segmenter_model: str | None,
    fusion: str | None,
    uniform_share: float | None,
    target_evidence: float | None,
    gsd_m: float | None,
    zoom: int | None,
    tile_cache: Path | None,
    max_tiles: int | None,
    offline: bool | None,
    allow_missing: bool | None,
    export_formats: str | None,
    drone: str | None,
    config_path: Path | None,
    **planner_values: Any,
) -> None:
    """Plan a search mission for TARGET over the geofence of PLAN."""
    from lmpath.pipeline import check_outputs, run_plan, write_outputs

    # before any work; an input inside --out's output set (an earlier run's heatmap.tif as
    # --prior) would be replaced by this run's
    check_outputs(out_dir, input_plan=plan_path, inputs=(prior_path, imagery, context))
    params = load_params(config_path)
    params = params.replace("survey", altitude_m=altitude_m, speed_m_s=speed_m_s, camera=camera)
    params = params.replace(
        "labels",
        override=split_labels(labels_text),
        llm=llm,
        model=llm_model,
        base_url=base_url or env("OPENAI_BASE_URL"),
    )
    if params.labels.llm != "offline" and params.labels.cache_dir is None:
        from lmpath.cli.labels import default_cache_dir

        # LLM answers are cached so that re-planning is offline and reproducible.
        params = params.replace("labels", cache_dir=str(default_cache_dir()))
    params = params.replace(
        "prior",
        segmenter=segmenter,
        model=segmenter_model,
        fusion=fusion,
        uniform_share=uniform_share,
        target_evidence=target_evidence,
    )
    if zoom is not None:
        params = params.replace("imagery", zoom=zoom)
    params = params.replace(
        "imagery",
        gsd_m=gsd_m,
        max_tiles=max_tiles,
        offline=offline or None,
        allow_missing=allow_missing or None,
        cache_dir=str(tile_cache or params.imagery.cache_dir or _user_cache("tiles")),
    )
    params = params.replace("mission", trigger=trigger)
    params = params.replace(
        "context",
        source=context,
        weight=context_weight,
        overpass_url=overpass_url,
        offline=offline or None,
        cache_dir=params.context.cache_dir or str(_user_cache("osm")),
    )
    params = apply_planner_options(params, planner_values)
    params = apply_subject_options(params, planner_values)
    params = apply_export_options(params, export_formats, drone)
    params, launch_lonlat = apply_launch_options(params, launch)
    outcome = run_plan(
        plan_path,
        target,
        params,
        imagery=imagery,
        prior=prior_path,
        launch_lonlat=launch_lonlat,
        services=_services(params, imagery),
        context=params.context.source or None,
    )
    paths = write_outputs(outcome, out_dir, input_plan=plan_path)
    _report_done(outcome, paths)


def _report_done(outcome: Any, paths: dict[str, Path]) -> None:
    r = outcome.route
    covered = float(outcome.waypoints.p[r.order].sum()) if len(r.order) else 0.0
    click.echo(
        f"{r.planner}: {len(r.order)} of {len(outcome.waypoints)} waypoints "
        f"({100 * covered:.0f} % of the probability), path {r.path_length_m:.0f} m, "
        f"expected time to find {r.expected_time_s:.0f} s"
        + (f" (gap {100 * r.gap:.2f} %)" if r.gap is not None else "")
        + (
            f"; {outcome.unreachable_cells} cell(s) unreachable "
            f"({100 * outcome.unreachable_mass:.1f} % of the probability, left out)"
            if outcome.unreachable_cells
            else ""
        )
    )
    echo_warnings(outcome.warnings)
    click.echo(
        f"outputs in {paths['summary'].parent}/: " + ", ".join(p.name for p in paths.values())
    )
