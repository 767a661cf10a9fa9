"""The subject stage of a plan: the distance ring around the IPP fused with a context prior.

:func:`subject_prior` takes any context heatmap on a grid of the area's local frame (the image
prior, a given ``--prior`` raster, or map context) and returns H = ring x context (the fusion of
:func:`lmpath.subjects.ring.fuse_ring`) with what ``summary.json`` records, ``fence_mass_of_ring``
(the share of the ring's probability the searchable area holds) among it. :func:`blank_grid` gives
the grid for the ring alone.

With a map (``--context``) and ``[subject] context_rule = "shares"`` (the default) or
``"ring-shares"`` the context is the map's per-label masks read by
:func:`lmpath.subjects.find_context.find_share_context`: each find feature holds its share of the
finds, and the map (exact where it is mapped) wins over the image prior (a segmentation, the
fallback when there is no map). ``"weights"`` keeps the given context prior (image and/or map,
labels weighted per pixel), the rule before.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from affine import Affine

from lmpath.errors import ConfigError
from lmpath.geo.rasterize import area_mask
from lmpath.subjects.base import get_profile
from lmpath.subjects.find_context import find_share_context
from lmpath.subjects.ring import fence_mass, fuse_ring, ring_density, ring_grid
from lmpath.subjects.words import find_labels, profile_for_target
from lmpath.types import GeoRaster, LabelSet, SearchArea

if TYPE_CHECKING:
    from lmpath.params import LabelParams, SubjectParams

#: The ring-alone grid: at most this many pixels over the fence's bounding box, never finer than 2 m.
MAX_BLANK_PIXELS = 4_000_000


@dataclass(frozen=True)
class Subject:
    """The subject a run searches for: profile name and where it came from."""

    name: str
    source: str  # "--subject" or "target word"


def resolve_subject(target: str, params: SubjectParams) -> Subject | None:
    """``[subject] name`` if set, else the profile the target word names, else ``None``.

    Examples
    --------
    >>> from lmpath.params import SubjectParams
    >>> resolve_subject("lost hiker", SubjectParams())
    Subject(name='hiker', source='target word')
    >>> resolve_subject("car", SubjectParams()) is None
    True
    """
    if params.name:
        get_profile(params.name)  # a ConfigError lists the profiles
        return Subject(params.name.strip().lower(), "--subject")
    found = profile_for_target(target)
    return None if found is None else Subject(found, "target word")


def subject_labels(subject: Subject | None, params: LabelParams) -> LabelSet | None:
    """The subject's find-location labels, unless ``--labels`` or an LLM gives the labels."""
    if subject is None or params.override or params.llm != "offline":
        return None
    return find_labels(get_profile(subject.name).find_shares(), target=subject.name)


def blank_grid(area: SearchArea) -> tuple[GeoRaster, np.ndarray]:
    """A grid of ones over the area's bounds (local frame) and its searchable mask."""
    x0, y0, x1, y1 = area.area.bounds
    cell = max(2.0, math.sqrt((x1 - x0) * (y1 - y0) / MAX_BLANK_PIXELS))
    w, h = max(1, math.ceil((x1 - x0) / cell)), max(1, math.ceil((y1 - y0) / cell))
    grid = GeoRaster(
        np.ones((h, w), np.float32),
        Affine(cell, 0.0, x0, 0.0, -cell, y0 + h * cell),
        area.frame.crs,
    )
    return grid, area_mask(grid, area.area)


def subject_prior(
    subject: Subject,
    context: GeoRaster,
    mask: np.ndarray,
    area: SearchArea,
    params: SubjectParams,
    *,
    use_context: bool = True,
    map_masks: Mapping[str, np.ndarray] | None = None,
    map_weights: Mapping[str, float] | None = None,
) -> tuple[GeoRaster, dict[str, Any], list[str]]:
    """H = ring(distance from the IPP) x context over ``mask``; (heatmap, info, warnings).

    ``context`` must be on a grid of ``area.frame.crs``; ``use_context=False`` gives the ring
    alone on that grid. ``map_masks`` (each map label's mask on that grid) and ``map_weights``
    (its weight, read as its share of finds) give the ``shares`` context of the module docstring.
    """
    if context.crs != area.frame.crs:
        raise ConfigError(f"context prior in {context.crs}, expected {area.frame.crs}")
    warnings: list[str] = []
    if params.ipp is None:
        ipp_xy = np.asarray(area.launch_xy, np.float64)
        warnings.append("no --ipp given: the plan's launch point is taken as the IPP")
    else:
        lat, lon = params.ipp
        ipp_xy = area.frame.to_local(np.array([[lon, lat]]))[0]
    ring = get_profile(subject.name).ring(params.terrain, params.eco)
    dist = ring_grid((context.height, context.width), context.transform, (ipp_xy[0], ipp_xy[1]))
    sx, sy = context.pixel_size
    density = ring_density(dist, ring, params.ring_model, r_min_m=min(sx, sy) / 2)
    held = fence_mass(density, mask, context.pixel_area)
    if held < 0.5:
        warnings.append(
            f"the searchable area holds {100 * held:.1f} % of the {subject.name}'s distance ring "
            f"(95 % of finds lie within {ring.quartiles_km[3]:g} km of the IPP)"
        )
    ctx = np.asarray(context.data) if use_context else None
    rule = "prior"
    masks = dict(map_masks or {})
    mapped = any(np.asarray(m)[mask].any() for m in masks.values())
    # a map with nothing in the area leaves the given prior (the image's) as the context
    if ctx is not None and params.context_rule != "weights" and mapped and map_weights:
        per_ring = params.context_rule == "ring-shares"
        ctx = find_share_context(masks, map_weights, dist, ring, mask, per_ring=per_ring)
        rule = "map find shares" + (" per ring" if per_ring else "")
    heat = fuse_ring(density, ctx, mask, params.context_weight)
    lon_lat = area.frame.to_wgs84(ipp_xy.reshape(1, 2))[0]
    info = {
        "name": subject.name,
        "source": subject.source,
        "terrain": params.terrain,
        "eco": params.eco,
        "table_row": ring.source,
        "distance_km_25_50_75_95": list(ring.quartiles_km),
        "ring_model": params.ring_model,
        "context": "none" if ctx is None else rule,
        "context_weight": params.context_weight if ctx is not None else 0.0,
        "ipp_lat_lon": [round(float(lon_lat[1]), 7), round(float(lon_lat[0]), 7)],
        "ipp_from": "launch point" if params.ipp is None else "--ipp",
        "fence_mass_of_ring": round(held, 6),
    }
    return context.with_data(heat), info, warnings
