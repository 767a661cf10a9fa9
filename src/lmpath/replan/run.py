"""``lmpath replan``: the posterior after a flown part of the search, then the next mission(s)."""

from __future__ import annotations

import dataclasses
import logging
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from lmpath.errors import ConfigError
from lmpath.geo.area import build_search_area
from lmpath.mission import read_plan
from lmpath.params import Params
from lmpath.raster_io import write_geotiff
from lmpath.replan.flown import photos_lonlat
from lmpath.replan.posterior import posterior
from lmpath.waypoints import footprint, get_camera
from lmpath.waypoints.lattice import lattice_angle

log = logging.getLogger("lmpath")


def run_replan(
    plan: str | Path,
    prior: str | Path,
    flown: str | Path,
    params: Params,
    out_dir: str | Path,
    *,
    reached: int | None = None,
    launch_lonlat: tuple[float, float] | None = None,
    services: Any = None,
) -> tuple[Any, dict[str, Path], int]:
    """Plan on the posterior; write it and the plan's outputs into ``out_dir`` as one set.

    Returns (outcome, output name -> path, ``"posterior"`` included, number of photos).

    The photos of ``flown`` discount the prior with ``params.fleet.p_detect`` (the camera and
    altitude of ``params.survey`` give their footprints); the next missions start from
    ``launch_lonlat`` (default: the plan's home) and are planned for the same P.

    Raises
    ------
    ConfigError
        ``flown`` has photos but none of their footprints touches the fence (a record of
        another search area, or of the wrong site).
    """
    from lmpath.pipeline import check_outputs, run_plan, write_outputs
    from lmpath.pipeline_priors import prior_from_file

    # before any work; the prior or the flown mission inside --out's set would be replaced
    check_outputs(out_dir, input_plan=plan, inputs=(prior, flown))
    params.planner.check_needs()
    area = build_search_area(read_plan(plan))
    heat, _, _ = prior_from_file(Path(prior), area)
    photos = photos_lonlat(flown, reached=reached)
    xy = area.frame.to_local(photos) if len(photos) else np.empty((0, 2))
    s = params.survey
    fp = footprint(
        get_camera(s.camera),
        altitude_m=s.altitude_m,
        front_overlap=s.front_overlap,
        side_overlap=s.side_overlap,
    )
    notes = _photo_notes(xy, area.fence, fp.side_m, fp.front_m, Path(flown))
    post = posterior(
        heat, xy, (fp.side_m, fp.front_m), lattice_angle(area.area), p_detect=params.fleet.p_detect
    )
    with tempfile.TemporaryDirectory(prefix="lmpath-replan-") as tmp:
        # planned on from a scratch copy; the posterior joins the output set, swapped in whole
        outcome = run_plan(
            plan,
            "replan",
            params,
            prior=write_geotiff(Path(tmp) / "posterior.tif", post),
            launch_lonlat=launch_lonlat,
            services=services,
        )
    outcome = dataclasses.replace(
        outcome,
        # into the run's warnings: the CLI prints them, summary.json keeps them
        warnings=(*notes, *outcome.warnings),
        prior_info={**outcome.prior_info, "source": str(Path(out_dir) / "posterior.tif")},
    )
    paths = write_outputs(
        outcome,
        out_dir,
        input_plan=plan,
        extra=lambda d: {"posterior": write_geotiff(d / "posterior.tif", post)},
    )
    return outcome, paths, len(photos)


def _photo_notes(
    xy: np.ndarray, fence: Any, side_m: float, front_m: float, flown: Path
) -> list[str]:
    """Warnings on the flown photos; an error when every one of them misses the fence.

    A photo counts when its footprint (any yaw: the disc of its half-diagonal) touches the fence.
    """
    if not len(xy):
        return [f"{flown}: no photo was taken in what was flown; the posterior is the prior"]
    reach = 0.5 * float(np.hypot(side_m, front_m))
    dist = shapely.distance(fence, shapely.points(xy))
    off = dist > reach
    if off.all():
        raise ConfigError(
            f"none of its {len(xy)} photos touches the fence (the nearest is "
            f"{float(dist.min() - reach):.0f} m beyond a footprint's reach): a record of "
            "another search area?",
            path=flown,
        )
    if off.any():
        return [
            f"{flown}: {int(off.sum())} of {len(xy)} photos lie outside the fence and change "
            "nothing"
        ]
    return []
