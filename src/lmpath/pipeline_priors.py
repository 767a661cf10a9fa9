"""The pipeline's prior sources: a given heatmap file, the image prior, the map-context prior.

Each step composes stage packages in a fixed order (imagery -> labels -> segmentation, or labels ->
map features) and returns the pieces :func:`lmpath.pipeline.run_plan` carries on with (heatmap on
the area's grid, searchable mask, warnings, what the prior was made from). Split out of
``pipeline.py`` to keep that module to the order of the stages.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from lmpath.errors import ConfigError
from lmpath.geo.rasterize import area_mask
from lmpath.raster_io import read_geotiff
from lmpath.types import GeoRaster, LabelSet, SearchArea

if TYPE_CHECKING:
    from lmpath.params import Params
    from lmpath.pipeline import Services, StageTimer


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


def prior_from_file(path: Path, area: SearchArea) -> tuple[GeoRaster, np.ndarray, list[str]]:
    """A given probability GeoTIFF on the area's grid: checked, masked and normalised."""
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


def image_prior(
    source: str,
    target: str,
    area: SearchArea,
    params: Params,
    services: Services,
    timer: StageTimer,
    given_labels: LabelSet | None = None,
) -> dict[str, Any]:
    """Imagery -> labels -> segmentation: the image prior and what it was made from."""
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
            target,
            params.labels,
            client=services.llm_http,
            api_key=services.llm_api_key,
            progress=services.progress,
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


def context_prior(
    spec: str,
    target: str,
    area: SearchArea,
    params: Params,
    services: Services,
    timer: StageTimer,
    image_extra: dict[str, Any] | None,
    given_labels: LabelSet | None = None,
) -> dict[str, Any]:
    """The map prior of ``--context`` alone, or fused with the image prior in ``image_extra``."""
    from lmpath.context import fence_grid, fuse_priors, map_prior

    if image_extra is None:
        with timer.stage("labels"):
            from lmpath.labels import get_labels

            labels = given_labels or get_labels(
                target,
                params.labels,
                client=services.llm_http,
                api_key=services.llm_api_key,
                progress=services.progress,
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
    # the per-label masks, for a subject's find-share context (lmpath.subjects.find_context)
    labelled = {
        "map_masks": {k: np.asarray(v.data) for k, v in prior.per_label.items()},
        "map_weights": dict(prior.label_weights),
    }
    if image_extra is None:
        return {
            "labels": labels,
            "heatmap": heat,
            "mask": mask,
            "warnings": warnings,
            "attribution": prior.attribution,
            "prior_info": {"context": info},
            "map_prior": heat,
            **labelled,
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
        **labelled,
    }
