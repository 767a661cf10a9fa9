"""``lmpath replan``: the posterior after a flown part of the search, then the next mission(s)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from lmpath.geo.area import build_search_area
from lmpath.mission import read_plan
from lmpath.params import Params
from lmpath.raster_io import write_geotiff
from lmpath.replan.flown import photos_lonlat
from lmpath.replan.posterior import posterior
from lmpath.waypoints import footprint, get_camera
from lmpath.waypoints.lattice import lattice_angle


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
) -> tuple[Any, Path, int]:
    """Write ``out_dir/posterior.tif`` and plan on it; returns (outcome, posterior path, photos).

    The photos of ``flown`` discount the prior with ``params.fleet.p_detect`` (the camera and
    altitude of ``params.survey`` give their footprints); the next missions start from
    ``launch_lonlat`` (default: the plan's home) and are planned for the same P.
    """
    import numpy as np

    from lmpath.pipeline import run_plan
    from lmpath.pipeline_priors import prior_from_file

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
    post = posterior(
        heat, xy, (fp.side_m, fp.front_m), lattice_angle(area.area), p_detect=params.fleet.p_detect
    )
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    post_path = write_geotiff(out / "posterior.tif", post)
    outcome = run_plan(
        plan, "replan", params, prior=post_path, launch_lonlat=launch_lonlat, services=services
    )
    return outcome, post_path, len(photos)
