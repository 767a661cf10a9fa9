"""What a planning run writes: the ``summary.json`` record and the output set.

:func:`write_outputs` stages every file beside ``--out`` and swaps the set in whole;
:func:`check_outputs` refuses an unusable ``--out`` before any work. Split out of ``pipeline.py``
to keep that module to the order of the stages.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from lmpath import __version__
from lmpath.mission import write_plan
from lmpath.raster_io import write_geotiff
from lmpath.types import Route
from lmpath.waypoints import effective_cells

if TYPE_CHECKING:
    from lmpath.pipeline import PlanOutcome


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


def check_outputs(
    out_dir: str | Path,
    *,
    input_plan: str | Path | None = None,
    inputs: Iterable[str | Path | None] = (),
) -> None:
    """Refuse, before any work, an ``--out`` that cannot be written or would replace an input.

    Raises
    ------
    OutputError
        ``out_dir`` is a file, a folder lmpath cannot write in, or one whose output set holds
        one of ``inputs`` (the run would replace it).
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
    check_output_dir(out_dir, inputs=[input_plan, *inputs])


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
