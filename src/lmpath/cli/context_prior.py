"""``lmpath prior --context``: the map prior alone (over a plan's fence) or fused with an image's."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np
from pyproj import CRS

from lmpath.cli.app import echo_warnings
from lmpath.errors import ConfigError
from lmpath.params import Params
from lmpath.types import GeoRaster, LabelSet


def metric_image(image: GeoRaster) -> GeoRaster:
    """``image`` on a metric grid: as it is when projected, else warped to its UTM zone."""
    if CRS.from_user_input(image.crs).is_projected:
        return image
    from lmpath.geo.frame import LocalFrame
    from lmpath.imagery import reproject_raster

    x0, y0, x1, y1 = image.bounds
    crs = image.crs
    lon, lat = (x0 + x1) / 2, (y0 + y1) / 2
    if crs not in ("EPSG:4326", "OGC:CRS84"):
        from pyproj import Transformer

        lon, lat = Transformer.from_crs(crs, "EPSG:4326", always_xy=True).transform(lon, lat)
    return reproject_raster(image, LocalFrame.for_lonlat(lon, lat).crs)


def context_prior(
    spec: str,
    labels: LabelSet,
    params: Params,
    *,
    plan_path: Path | None,
    image_heat: GeoRaster | None,
    mask: np.ndarray | None,
    per_label_dir: Path | None,
) -> tuple[GeoRaster, list[Path]]:
    """The heatmap of ``--context`` (fused with ``image_heat`` when given) and per-label files."""
    from lmpath.context import fence_grid, fuse_priors, map_prior
    from lmpath.geo.area import build_search_area
    from lmpath.geo.rasterize import area_mask
    from lmpath.mission import read_plan
    from lmpath.prior.output import label_filename
    from lmpath.raster_io import write_geotiff

    if image_heat is None:
        if plan_path is None:
            raise click.UsageError(
                "--context without an IMAGE needs --plan (its fence is the grid)"
            )
        area = build_search_area(read_plan(plan_path))
        grid = fence_grid(area, params.context.gsd_m)
        mask = area_mask(grid, area.area)
    else:
        grid = image_heat
    prior = map_prior(
        spec, labels, params.context, grid=grid, mask=mask, fusion=params.prior.fusion
    )
    echo_warnings(prior.warnings)
    counts = ", ".join(f"{k} {v}" for k, v in prior.feature_counts.items())
    click.echo(f"map features: {counts or '-'} ({prior.attribution or prior.source})")
    paths: list[Path] = []
    if per_label_dir is not None:
        for label, raster in prior.per_label.items():
            paths.append(write_geotiff(per_label_dir / f"map_{label_filename(label)}.tif", raster))
    if image_heat is None:
        return prior.heatmap, paths
    search = np.ones((grid.height, grid.width), bool) if mask is None else mask
    if not np.asarray(image_heat.data)[search].sum() > 0:
        raise ConfigError("the image prior holds no probability: nothing to fuse")
    w = params.context.weight
    fused = fuse_priors(np.asarray(image_heat.data), np.asarray(prior.heatmap.data), w, search)
    click.echo(f"fused: {1 - w:g} x image prior + {w:g} x map prior")
    return image_heat.with_data(fused.astype(np.float32)), paths
