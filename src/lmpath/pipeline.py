"""The one module that knows the order of the stages.

plan -> searchable area -> imagery -> labels -> prior (segmentation + fusion) -> heatmap ->
waypoints (lattice + Voronoi probabilities) -> route -> mission. ``--prior HEATMAP.tif`` skips
imagery, labels and segmentation and plans on a given probability raster.

Stages talk only through the value types of :mod:`lmpath.types` and the public function of each
stage package; clients (HTTP, LLM, models) come in through :class:`Services`.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from lmpath import __version__
from lmpath.errors import ConfigError
from lmpath.geo.area import build_search_area
from lmpath.geo.rasterize import area_mask
from lmpath.mission import build_mission, read_plan, write_plan
from lmpath.mission.model import PlanFile
from lmpath.params import Params
from lmpath.progress import ProgressFactory, log_stage
from lmpath.raster_io import read_geotiff, write_geotiff
from lmpath.subjects.prior import blank_grid, resolve_subject, subject_labels, subject_prior
from lmpath.types import GeoRaster, LabelSet, Route, SearchArea, Waypoints
from lmpath.waypoints import (
    Footprint,
    effective_cells,
    footprint,
    get_camera,
    search_waypoints,
)

if TYPE_CHECKING:
    import httpx

    from lmpath.planning import PlanningProblem
    from lmpath.planning.fleet_route import FleetRoutes

log = logging.getLogger("lmpath")


@dataclass(frozen=True)
class Services:
    """Injected clients and credentials (the CLI builds these; tests pass loopback clients)."""

    http: httpx.Client | None = None
    llm_http: httpx.Client | None = None
    llm_api_key: str | None = None
    tile_token: str | None = None
    progress: ProgressFactory | None = None


@dataclass(frozen=True, eq=False)
class PlanOutcome:
    """Everything one planning run produced, in memory."""

    plan: PlanFile
    area: SearchArea
    heatmap: GeoRaster
    mask: np.ndarray
    footprint: Footprint
    waypoints: Waypoints
    problem: PlanningProblem
    route: Route
    mission: dict[str, Any]
    params: Params
    target: str
    image: GeoRaster | None = None
    labels: LabelSet | None = None
    attribution: str | None = None
    imagery_source: str | None = None
    prior_info: dict[str, Any] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    stage_seconds: dict[str, float] = field(default_factory=dict)
    image_prior: GeoRaster | None = None  # with --context: the two priors before fusion
    map_prior: GeoRaster | None = None
    fleet: FleetRoutes | None = None  # the fleet mode's missions (issue 14), else None
    missions: tuple[dict[str, Any], ...] = ()  # one .plan object per fleet mission
    unreachable_cells: int = 0
    unreachable_mass: float = 0.0
    moved_cells: int = 0


class _Timer:
    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        t0 = time.perf_counter()
        log.info("stage %s ...", name)
        try:
            yield
        finally:
            self.seconds[name] = round(time.perf_counter() - t0, 3)
        log_stage(name, self.seconds[name])  # off a terminal: a line for a long stage


def fence_bounds_lonlat(area: SearchArea) -> tuple[float, float, float, float]:
    """(min lon, min lat, max lon, max lat) of the fence; across the antimeridian max lon runs past
    180 (see :func:`lmpath.imagery.mercator.check_bounds_lonlat`)."""
    ring = np.asarray(shapely.get_coordinates(area.fence))
    ll = area.frame.to_wgs84(ring)
    if np.ptp(ll[:, 0]) > 180:  # a fence a few km wide spans 360 degrees only across 180
        ll[:, 0] = np.where(ll[:, 0] < 0, ll[:, 0] + 360, ll[:, 0])
    return (
        float(ll[:, 0].min()),
        float(ll[:, 1].min()),
        float(ll[:, 0].max()),
        float(ll[:, 1].max()),
    )


def to_local_grid(raster: GeoRaster, area: SearchArea) -> GeoRaster:
    """``raster`` in the area's local frame (warped only when its CRS differs)."""
    if raster.crs == area.frame.crs:
        return raster
    from lmpath.imagery import reproject_raster
    from lmpath.imagery.mercator import MERCATOR_180, across_antimeridian

    if raster.crs == "EPSG:3857":
        shifted = across_antimeridian(raster.transform, raster.width)
        if shifted is not None:  # a web mosaic across 180 degrees: warp it from a seamless CRS
            raster = GeoRaster(raster.data, shifted, MERCATOR_180, raster.valid)

    return reproject_raster(raster, area.frame.crs)


def normalise_heatmap(heat: GeoRaster, mask: np.ndarray) -> tuple[GeoRaster, list[str]]:
    """Zero outside ``mask``, rescale to sum 1 over it; uniform (with a warning) when it holds no mass."""
    warnings: list[str] = []
    data = np.where(mask, np.nan_to_num(np.asarray(heat.data, dtype=np.float32), nan=0.0), 0.0)
    data = np.clip(data, 0.0, None).astype(np.float32)
    total = float(data.sum(dtype=np.float64))
    if total <= 0:
        warnings.append(
            "the prior holds no probability inside the searchable area: using a uniform prior"
        )
        data = mask.astype(np.float32)
        total = float(data.sum())
    return heat.with_data((data / total).astype(np.float32)), warnings


def check_prior_values(data: np.ndarray, valid: np.ndarray | None, path: Path) -> list[str]:
    """Refuse infinite or negative probabilities; NaN reads as no probability, with a warning.

    >>> check_prior_values(np.array([[0.0, np.nan], [1.0, 2.0]]), None, Path("h.tif"))
    ['1 of 4 prior pixels (25 %) are NaN: read as no probability (h.tif)']
    """
    data = data if valid is None else data[valid]
    n_inf = int(np.isinf(data).sum())
    n_neg = int((data < 0).sum()) - int(np.isneginf(data).sum())
    if n_inf or n_neg:
        what = [f"{n} {word}" for n, word in ((n_inf, "infinite"), (n_neg, "negative")) if n]
        raise ConfigError(
            f"the prior holds {' and '.join(what)} pixel value(s) of {data.size}; a probability "
            "raster needs finite values >= 0 (NaN or nodata for no data)",
            path=path,
        )
    n_nan = int(np.isnan(data).sum())
    if n_nan:
        share = 100 * n_nan / data.size
        return [f"{n_nan} of {data.size} prior pixels ({share:.2g} %) are NaN: read as no "
                f"probability ({path})"]  # fmt: skip
    return []


def _prior_from_file(path: Path, area: SearchArea) -> tuple[GeoRaster, np.ndarray, list[str]]:
    raw = read_geotiff(path)
    if raw.data.ndim != 2:
        raise ConfigError(
            f"a prior heatmap must have one band, found {raw.data.shape[2]}", path=path
        )
    warnings = check_prior_values(np.asarray(raw.data, dtype=np.float64), raw.valid, path)
    heat = to_local_grid(raw.with_data(raw.data.astype(np.float32)), area)
    mask = area_mask(heat, area.area)
    if heat.valid is not None:
        mask &= heat.valid
    if not mask.any():
        raise ConfigError(
            "the prior raster holds no valid pixel inside the searchable area: it does not "
            "overlap the plan's fence",
            path=path,
        )
    covered = mask.sum() * heat.pixel_area / area.area.area
    if covered < 0.99:
        warnings.append(
            f"the prior raster covers only {100 * covered:.1f} % of the searchable area"
        )
    heat, more = normalise_heatmap(heat, mask)
    return heat, mask, warnings + more


def _image_prior(
    source: str,
    target: str,
    area: SearchArea,
    params: Params,
    services: Services,
    timer: _Timer,
    given_labels: LabelSet | None = None,
) -> dict[str, Any]:
    from lmpath.imagery import load_imagery
    from lmpath.labels import get_labels
    from lmpath.prior import build_prior

    with timer.stage("imagery"):
        imagery = load_imagery(
            source,
            fence_bounds_lonlat(area),
            params.imagery,
            client=services.http,
            token=services.tile_token,
            progress=services.progress,
        )
        image = to_local_grid(imagery.raster, area)
    with timer.stage("labels"):
        labels = given_labels or get_labels(
            target, params.labels, client=services.llm_http, api_key=services.llm_api_key
        )
    with timer.stage("prior"):
        mask = area_mask(image, area.area)
        if image.valid is not None:
            mask &= image.valid
        if not mask.any():
            from lmpath.errors import ImageryError

            raise ImageryError(
                "the imagery holds no valid pixel inside the searchable area", path=source
            )
        prior = build_prior(image, labels, params.prior, mask=mask, progress=services.progress)
        heat, warn = normalise_heatmap(prior.heatmap, mask)
    info = {
        "segmenter": params.prior.segmenter,
        "fusion": params.prior.fusion,
        "window_m": params.prior.window_m,
        "overlap": params.prior.overlap,
        "n_windows": prior.n_windows,
        "unsupported_labels": list(prior.unsupported),
        "weights_used": dict(prior.weights_used),
    }
    if prior.evidence:
        info["target_evidence"] = dict(prior.evidence)
    return {
        "image": image,
        "labels": labels,
        "heatmap": heat,
        "mask": mask,
        "warnings": [*labels.warnings, *prior.warnings, *warn],
        "attribution": imagery.attribution,
        "imagery_source": imagery.source,
        "prior_info": info,
    }


def _context_prior(
    spec: str,
    target: str,
    area: SearchArea,
    params: Params,
    services: Services,
    timer: _Timer,
    image_extra: dict[str, Any] | None,
    given_labels: LabelSet | None = None,
) -> dict[str, Any]:
    """The map prior of ``--context`` alone, or fused with the image prior in ``image_extra``."""
    from lmpath.context import fence_grid, fuse_priors, map_prior

    if image_extra is None:
        with timer.stage("labels"):
            from lmpath.labels import get_labels

            labels = given_labels or get_labels(
                target, params.labels, client=services.llm_http, api_key=services.llm_api_key
            )
        grid = fence_grid(area, params.context.gsd_m)
        mask = area_mask(grid, area.area)
    else:
        labels, grid, mask = image_extra["labels"], image_extra["heatmap"], image_extra["mask"]
    with timer.stage("context"):
        prior = map_prior(  # the labels combine by the image prior's rule
            spec, labels, params.context, grid=grid, mask=mask, client=services.http,
            fusion=params.prior.fusion,
        )  # fmt: skip
        heat, warn = normalise_heatmap(prior.heatmap, mask)
    weight = params.context.weight if image_extra is not None else 1.0
    info = {
        "source": spec,
        "features": prior.source,
        "feature_counts": prior.feature_counts,
        "unsupported_labels": list(prior.unsupported),
        "fusion": params.prior.fusion,
        "weight": weight,
        "combination": "(1 - weight) * image prior + weight * map prior"
        if image_extra is not None
        else "map prior alone",
        "gsd_m": round(grid.pixel_size[0], 4),
        "attribution": prior.attribution,
    }
    warnings = [*prior.warnings, *warn]
    if image_extra is None:
        return {
            "labels": labels,
            "heatmap": heat,
            "mask": mask,
            "warnings": warnings,
            "attribution": prior.attribution,
            "prior_info": {"context": info},
            "map_prior": heat,
        }
    image_heat = image_extra["heatmap"]
    fused = fuse_priors(np.asarray(image_heat.data), np.asarray(heat.data), weight, mask)
    credits = [c for c in (image_extra.get("attribution"), prior.attribution) if c]
    return {
        **image_extra,
        "heatmap": image_heat.with_data(fused.astype(np.float32)),
        "warnings": [*image_extra["warnings"], *warnings],
        "attribution": "; ".join(credits) or None,
        "prior_info": {**image_extra["prior_info"], "context": info},
        "image_prior": image_heat,
        "map_prior": heat,
    }


def run_plan(
    plan: str | Path | PlanFile,
    target: str,
    params: Params,
    *,
    imagery: str | None = None,
    prior: str | Path | None = None,
    launch_lonlat: tuple[float, float] | None = None,
    services: Services | None = None,
    context: str | None = None,
) -> PlanOutcome:
    """Plan a search mission for ``target`` over ``plan``'s fence.

    Parameters
    ----------
    plan
        A ``.plan`` path or an already parsed :class:`PlanFile`.
    target
        The target word, e.g. ``"car"``.
    params
        All stage settings.
    imagery
        A local raster path, a tile provider name or an XYZ URL template.
    prior
        A probability GeoTIFF; skips imagery, labels and segmentation.
    launch_lonlat
        Override of the plan's home position (lon, lat).
    services
        Injected clients and credentials.
    context
        Map context: ``"osm"`` (Overpass) or a map/vector file; alone (no imagery needed) or
        fused with the image prior by ``params.context.weight``.
    """
    services = services or Services()
    subject = resolve_subject(target, params.subject)
    image_like = imagery is not None or context is not None
    if (image_like and prior is not None) or not (image_like or prior or subject):
        raise ConfigError(
            "give exactly one prior source: --imagery (a raster, provider or URL) and/or "
            "--context (osm or a map file), or --prior HEATMAP.tif alone"
            " (or none with --subject, for the distance ring alone)"
        )
    ignored = [
        f"--{key.replace('_', '-')} ([planner] {key}) is ignored by the {params.planner.name} "
        f"planner"
        for key in params.planner.ignored()
    ]
    for w in ignored:
        log.info("%s", w)  # the CLI prints the run's warnings with its result
    timer = _Timer()
    with timer.stage("plan"):
        plan_file = plan if isinstance(plan, PlanFile) else read_plan(plan)
        area = build_search_area(
            plan_file, launch_lonlat=None if launch_lonlat is None else np.asarray(launch_lonlat)
        )
    extra: dict[str, Any]
    if not image_like and prior is None:
        grid, grid_mask = blank_grid(area)
        extra = {"heatmap": grid, "mask": grid_mask, "warnings": [], "prior_info": {}}
    elif prior is not None:
        with timer.stage("prior"):
            heat, mask, warnings = _prior_from_file(Path(prior), area)
        extra = {
            "heatmap": heat,
            "mask": mask,
            "warnings": warnings,
            "prior_info": {"source": str(prior)},
        }
    else:
        given = subject_labels(subject, params.labels)
        extra = (
            {}
            if imagery is None
            else _image_prior(imagery, target, area, params, services, timer, given)
        )
        if context is not None:
            extra = _context_prior(
                context, target, area, params, services, timer, extra if imagery else None, given
            )
    if subject is not None:
        with timer.stage("subject"):
            heat, info, warn = subject_prior(
                subject,
                extra["heatmap"],
                extra["mask"],
                area,
                params.subject,
                use_context=image_like or prior is not None,
            )
        extra["heatmap"] = heat
        extra["warnings"] = [*extra["warnings"], *warn]
        extra["prior_info"] = {**extra["prior_info"], "subject": info}
    if params.prior.uniform_share > 0:
        from lmpath.prior.fusion import mix_uniform

        data = mix_uniform(
            np.asarray(extra["heatmap"].data), extra["mask"], params.prior.uniform_share
        )
        extra["heatmap"] = extra["heatmap"].with_data(data)
        extra["prior_info"] = {**extra["prior_info"], "uniform_share": params.prior.uniform_share}
    with timer.stage("waypoints"):
        fp = footprint(
            get_camera(params.survey.camera),
            altitude_m=params.survey.altitude_m,
            front_overlap=params.survey.front_overlap,
            side_overlap=params.survey.side_overlap,
        )
        from lmpath.planning import TravelGraph, build_problem, plan_route
        from lmpath.planning.estimate import check_memory

        # refuse before the cells and matrices (the lattice has about area / cell cells)
        check_memory(
            int(area.area.area / (fp.trigger_distance_m * fp.line_spacing_m)), params.planner
        )
        graph = TravelGraph(area, params.planner.safety_margin_m)
        site = search_waypoints(
            area.area,
            graph.reachable_region(),
            fp,
            extra["heatmap"],
            extra["mask"],
            weighting=params.survey.cell_weighting,
        )
    with timer.stage("route"):
        started = time.perf_counter()  # --time-limit covers the whole stage
        problem = build_problem(
            site.waypoints,
            area,
            params.planner,
            speed_m_s=params.survey.speed_m_s,
            line_spacing_m=fp.line_spacing_m,
            footprint_m=(fp.side_m, fp.front_m),
            graph=graph,
        )
        site = site.without(problem.dropped) if len(problem.dropped) else site
        waypoints = problem.waypoints
        lost = site.unreachable_warning()
        # into the run's warnings (the CLI prints them once, summary.json keeps them)
        extra["warnings"] = [*extra["warnings"], *site.warnings, *([lost] if lost else [])]
        fleet = None
        if params.fleet.active:
            from lmpath.planning.fleet_route import plan_fleet_routes

            fleet = plan_fleet_routes(
                problem, params.planner, params.fleet, progress=services.progress, started=started
            )
            route = fleet.route
        else:
            route = plan_route(problem, params.planner, progress=services.progress, started=started)
    with timer.stage("mission"):

        def _mission(r: Route) -> dict[str, Any]:
            return build_mission(
                plan_file,
                area.frame.to_wgs84(r.path_xy),
                r.path_is_waypoint,
                altitude_m=params.survey.altitude_m,
                speed_m_s=params.survey.speed_m_s,
                trigger=params.mission.trigger,
                photo_dwell_s=params.planner.dwell_s,
                trigger_distance_m=fp.trigger_distance_m,
            )

        missions = () if fleet is None else tuple(_mission(m.route) for m in fleet.missions)
        mission = missions[0] if missions else _mission(route)
    return PlanOutcome(
        plan=plan_file,
        area=area,
        footprint=fp,
        waypoints=waypoints,
        problem=problem,
        route=route,
        mission=mission,
        params=params,
        fleet=fleet,
        missions=missions,
        target=target,
        image=extra.get("image"),
        labels=extra.get("labels"),
        heatmap=extra["heatmap"],
        mask=extra["mask"],
        attribution=extra.get("attribution"),
        imagery_source=extra.get("imagery_source"),
        prior_info=extra.get("prior_info", {}),
        warnings=(*ignored, *extra["warnings"]),
        stage_seconds=timer.seconds,
        image_prior=extra.get("image_prior"),
        map_prior=extra.get("map_prior"),
        unreachable_cells=site.unreachable_cells,
        unreachable_mass=site.unreachable_mass,
        moved_cells=site.moved_cells,
    )


def summary(outcome: PlanOutcome) -> dict[str, Any]:
    """The ``summary.json`` record of a run."""
    from lmpath.outputs_fleet import fleet_summary

    r, fp, p = outcome.route, outcome.footprint, outcome.params
    labels = outcome.labels

    def num(x: float | None) -> float | None:
        return None if x is None or not np.isfinite(x) else round(float(x), 6)

    return {
        "lmpath_version": __version__,
        "target": outcome.target,
        "labels": []
        if labels is None
        else [
            {
                "label": lab.label,
                "weight": lab.weight,
                "rationale": lab.rationale,
                **({"osm_tags": list(lab.osm_tags)} if lab.osm_tags else {}),
            }
            for lab in labels.labels
        ],
        "label_source": None if labels is None else labels.source,
        "n_waypoints": len(outcome.waypoints),
        "n_waypoints_visited": len(r.order),
        "planner": r.planner,
        "expected_time_to_find_s": num(r.expected_time_s),
        "probability_covered": num(
            float(outcome.waypoints.p[r.order].sum()) if len(r.order) else 0.0
        ),
        "prior_effective_cells": num(effective_cells(outcome.waypoints.p)),
        "unreachable_cells": outcome.unreachable_cells,
        "unreachable_mass": num(outcome.unreachable_mass),
        "cells_moved": outcome.moved_cells,
        "path_length_m": num(r.path_length_m),
        "flight_time_s": num(_flight_time(r, outcome)),
        "objective": num(r.objective),
        "bound": num(r.bound),
        "gap": num(r.gap),
        "solver_seconds": num(r.solver_seconds),
        "seed": p.planner.seed,
        "tsp_solver": p.planner.tsp_solver,
        "time_limit_s": p.planner.time_limit_s,
        "camera": {
            "name": p.survey.camera,
            "altitude_m": fp.altitude_m,
            "gsd_cm": round(fp.gsd_cm, 4),
            "footprint_m": [round(fp.side_m, 3), round(fp.front_m, 3)],
            "line_spacing_m": round(fp.line_spacing_m, 3),
            "trigger_distance_m": round(fp.trigger_distance_m, 3),
        },
        "speed_m_s": p.survey.speed_m_s,
        "dwell_s": p.planner.dwell_s,
        "cell_weighting": p.survey.cell_weighting,
        "crs": outcome.area.frame.crs,
        "searchable_area_m2": round(float(outcome.area.area.area), 1),
        "imagery": {"source": outcome.imagery_source, "attribution": outcome.attribution},
        "prior": outcome.prior_info,
        "warnings": list(outcome.warnings),
        "stage_seconds": outcome.stage_seconds,
        **(
            {}
            if outcome.fleet is None
            else fleet_summary(outcome.fleet, p.fleet, outcome.waypoints.p)
        ),
    }


def _flight_time(route: Route, outcome: PlanOutcome) -> float:
    n_photo = int(route.path_is_waypoint.sum())
    return (
        route.path_length_m / outcome.params.survey.speed_m_s
        + n_photo * outcome.params.planner.dwell_s
    )


def write_outputs(
    outcome: PlanOutcome,
    out_dir: str | Path,
    *,
    input_plan: str | Path | None = None,
    extra: Callable[[Path], dict[str, Path]] | None = None,
) -> dict[str, Path]:
    """Write the mission and its layers into ``out_dir`` as one set; returns name -> path.

    The set is staged beside ``out_dir`` and swapped in whole (:func:`lmpath.atomic.output_set`):
    an interrupted run leaves the old set, a rerun never mixes old and new files. ``extra(folder)``
    writes more outputs (the demo's report) into the staging folder before the swap.
    """
    from lmpath.atomic import output_set
    from lmpath.outputs import route_geojson, waypoints_geojson, write_geojson
    from lmpath.outputs_fleet import fleet_geojson, write_fleet
    from lmpath.report import write_overview

    final = Path(out_dir)
    check_outputs(final, input_plan=input_plan)
    t0 = time.perf_counter()
    frame = outcome.area.frame
    # before writing anything: a refused format stops here
    exports = _render_exports(outcome, final)
    fleet = outcome.fleet
    with output_set(final) as out:
        paths = (
            {"mission": write_plan(out / "mission.plan", outcome.mission)}
            if fleet is None
            else write_fleet(outcome, out)
        )
        paths |= {
            "heatmap": write_geotiff(out / "heatmap.tif", outcome.heatmap),
            "waypoints": write_geojson(
                out / "waypoints.geojson",
                waypoints_geojson(outcome.waypoints, frame, outcome.route),
            ),
            "route": write_geojson(
                out / "route.geojson",
                route_geojson(outcome.route, frame)
                if fleet is None
                else fleet_geojson(fleet, frame),
            ),
            "overview": write_overview(
                out / "overview.png",
                area=outcome.area,
                heatmap=outcome.heatmap,
                image=outcome.image,
                waypoints=outcome.waypoints,
                route=outcome.route,
                title=f"lmpath: {outcome.target!r}, planner {outcome.route.planner}",
                attribution=outcome.attribution,
                missions=None if fleet is None else [(m.uav, m.route) for m in fleet.missions],
            ),
        }
        from lmpath.atomic import write_json
        from lmpath.export import write_rendered

        for path in write_rendered([(out / p.relative_to(final), d) for p, d in exports]):
            paths[f"export {path.name}"] = path
        record = summary(outcome)  # the outcome stays as run_plan made it; the record adds outputs
        record["stage_seconds"] = {
            **outcome.stage_seconds,
            "outputs": round(time.perf_counter() - t0, 3),
        }
        paths["summary"] = write_json(out / "summary.json", record)
        if extra is not None:
            paths.update(extra(out))
    return {name: final / p.relative_to(out) for name, p in paths.items()}


def check_outputs(out_dir: str | Path, *, input_plan: str | Path | None = None) -> None:
    """Refuse, before any work, an ``--out`` that cannot be written or would replace the input.

    Raises
    ------
    OutputError
        ``out_dir`` is a file, or a folder lmpath cannot write in.
    PlanFileError
        ``out_dir/mission.plan`` is the input plan.
    """
    from lmpath.atomic import check_output_dir
    from lmpath.errors import PlanFileError
    from lmpath.mission.writer import same_file

    out = check_output_dir(out_dir)
    if input_plan is not None and same_file(out / "mission.plan", Path(input_plan)):
        raise PlanFileError(
            f"refusing to overwrite the input plan {input_plan}; choose another --out",
            path=out / "mission.plan",
        )


def _render_exports(outcome: PlanOutcome, out: Path) -> list[tuple[Path, bytes]]:
    """``[export] formats`` of the run's mission, rendered (``mission.kmz``, ... beside the plan)."""
    ex = outcome.params.export
    if not ex.formats:
        return []
    from lmpath.export import ExportOptions, mission_from_objects, render_exports
    from lmpath.outputs import waypoints_geojson

    options = ExportOptions(drone=ex.drone, rc_lost_action=ex.rc_lost_action)
    if outcome.fleet is not None:  # issue 14: missions/uav<k>_sortie<j>.kmz ... beside each .plan
        pending = []
        for m, obj in zip(outcome.fleet.missions, outcome.missions, strict=True):
            layer = waypoints_geojson(outcome.waypoints, outcome.area.frame, m.route)
            one = mission_from_objects(obj, layer, name=m.name)
            pending += render_exports([one], out / "missions", ex.formats, options, stem=m.name)
        return pending
    layer = waypoints_geojson(outcome.waypoints, outcome.area.frame, outcome.route)
    mission = mission_from_objects(outcome.mission, layer, name="mission")
    return render_exports([mission], out, ex.formats, options)
