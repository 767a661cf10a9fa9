"""The one module that knows the order of the stages.

plan -> searchable area -> imagery -> labels -> prior (segmentation + fusion) -> heatmap ->
waypoints (lattice + Voronoi probabilities) -> route -> mission. ``--prior HEATMAP.tif`` skips
imagery, labels and segmentation and plans on a given probability raster.

Stages talk only through the value types of :mod:`lmpath.types` and the public function of each
stage package; clients (HTTP, LLM, models) come in through :class:`Services`. The prior sources
(a heatmap file, imagery, map context) are in :mod:`lmpath.pipeline_priors`, the summary record
and the output set in :mod:`lmpath.pipeline_outputs`.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from lmpath.errors import ConfigError
from lmpath.geo.area import build_search_area
from lmpath.mission import build_mission, read_plan
from lmpath.mission.model import PlanFile
from lmpath.params import Params
from lmpath.pipeline_outputs import check_outputs, summary, write_outputs
from lmpath.pipeline_priors import (
    check_prior_values,
    context_prior,
    fence_bounds_lonlat,
    image_prior,
    normalise_heatmap,
    prior_from_file,
    to_local_grid,
)
from lmpath.progress import ProgressFactory, log_stage
from lmpath.subjects.prior import blank_grid, resolve_subject, subject_labels, subject_prior
from lmpath.types import GeoRaster, LabelSet, Route, SearchArea, Waypoints
from lmpath.waypoints import Footprint, footprint, get_camera, search_waypoints

if TYPE_CHECKING:
    import httpx

    from lmpath.planning import PlanningProblem
    from lmpath.planning.fleet_route import FleetRoutes

__all__ = [
    "PlanOutcome",
    "Services",
    "StageTimer",
    "check_outputs",
    "check_prior_values",
    "fence_bounds_lonlat",
    "normalise_heatmap",
    "run_plan",
    "summary",
    "to_local_grid",
    "write_outputs",
]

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


class StageTimer:
    """Seconds per stage, logged as each ends."""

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
    from lmpath.params_search import check_fleet_planner

    check_fleet_planner(params.planner.name, params.fleet)  # before any work (issue 14)
    params.planner.check_needs()  # a threshold/budget planner without its option: before the prior
    from lmpath.planning import planners

    planners.get(params.planner.name)  # an unknown name lists the choices, before any work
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
    timer = StageTimer()
    with timer.stage("plan"):
        plan_file = plan if isinstance(plan, PlanFile) else read_plan(plan)
        launches = params.fleet.launches  # issue 14: the first is the launch, one drone each
        if launches and launch_lonlat is None:
            launch_lonlat = (launches[0][1], launches[0][0])
        area = build_search_area(
            plan_file, launch_lonlat=None if launch_lonlat is None else np.asarray(launch_lonlat)
        )
        launches_xy: np.ndarray | None = None
        if len(launches) > 1:
            from lmpath.planning.fleet_launch import launch_points

            launches_xy = launch_points(plan_file, area, launches)[1:]
    extra: dict[str, Any]
    if not image_like and prior is None:
        grid, grid_mask = blank_grid(area)
        extra = {"heatmap": grid, "mask": grid_mask, "warnings": [], "prior_info": {}}
    elif prior is not None:
        with timer.stage("prior"):
            heat, mask, warnings = prior_from_file(Path(prior), area)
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
            else image_prior(imagery, target, area, params, services, timer, given)
        )
        if context is not None:
            extra = context_prior(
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
                map_masks=extra.get("map_masks"),
                map_weights=extra.get("map_weights"),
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
        from lmpath.planning.estimate import check_memory, every_pair_tested

        # refuse before the cells and matrices (the lattice has about area / cell cells)
        check_memory(
            int(area.area.area / (fp.trigger_distance_m * fp.line_spacing_m)),
            params.planner,
            dense=params.fleet.active,  # the fleet plans on the matrices at any size
            every_pair=every_pair_tested(area),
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
                problem, params.planner, params.fleet, progress=services.progress, started=started,
                launches_xy=launches_xy,
            )  # fmt: skip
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
