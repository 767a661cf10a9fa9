"""The context stage's entry point: a ``--context`` value, a search area and labels -> a map prior.

:func:`map_prior` opens the source the value names (:func:`~lmpath.context.base.source_kind`),
loads the features of the grid's bounding box and draws the prior on that grid: the image's grid
when there is imagery, else :func:`fence_grid`, a north-up grid over the fence.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from affine import Affine
from pyproj import Transformer

from lmpath.context.base import Bounds, ContextSource, context_sources, source_kind
from lmpath.context.raster import MapPrior, build_map_prior
from lmpath.context.rules import LabelRule, label_rule
from lmpath.errors import ContextError
from lmpath.params import ContextParams
from lmpath.types import GeoRaster, LabelSet, SearchArea

if TYPE_CHECKING:
    import httpx

#: The largest grid drawn without imagery; a larger fence gets coarser pixels (with a log line).
MAX_GRID_PIXELS = 16_000_000


def fence_grid(area: SearchArea, gsd_m: float) -> GeoRaster:
    """A float32 zero grid in the area's frame covering its fence, pixels of ``gsd_m`` (or coarser).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> from lmpath.geo.frame import LocalFrame
    >>> a = SearchArea(LocalFrame("EPSG:32633"), box(0, 0, 100, 50), (), box(0, 0, 100, 50), [1, 1])
    >>> g = fence_grid(a, 2.0)
    >>> (g.height, g.width), g.pixel_size
    ((25, 50), (2.0, 2.0))
    """
    x0, y0, x1, y1 = area.fence.bounds
    gsd = float(gsd_m)
    if (x1 - x0) * (y1 - y0) / gsd**2 > MAX_GRID_PIXELS:
        gsd = math.sqrt((x1 - x0) * (y1 - y0) / MAX_GRID_PIXELS)
    w, h = max(1, math.ceil((x1 - x0) / gsd)), max(1, math.ceil((y1 - y0) / gsd))
    transform = Affine(gsd, 0.0, x0, 0.0, -gsd, y0 + h * gsd)
    return GeoRaster(np.zeros((h, w), np.float32), transform, area.frame.crs)


def grid_bounds_lonlat(grid: GeoRaster, margin_m: float = 50.0) -> Bounds:
    """(min lon, min lat, max lon, max lat) of ``grid`` widened by ``margin_m``."""
    x0, y0, x1, y1 = grid.bounds
    xs = np.linspace(x0 - margin_m, x1 + margin_m, 9)
    ys = np.linspace(y0 - margin_m, y1 + margin_m, 9)
    gx, gy = np.meshgrid(xs, ys)
    t = Transformer.from_crs(grid.crs, "EPSG:4326", always_xy=True)
    lon, lat = t.transform(gx.ravel(), gy.ravel())
    return float(np.min(lon)), float(np.min(lat)), float(np.max(lon)), float(np.max(lat))


def open_source(
    spec: str,
    params: ContextParams,
    *,
    client: httpx.Client | None = None,
    sleep: Callable[[float], None] = time.sleep,
) -> ContextSource:
    """The source a ``--context`` value names (``osm`` or a file path)."""
    kind = source_kind(spec)
    if kind == "osm":
        return context_sources.create(kind, params=params, client=client, sleep=sleep)
    return context_sources.create(kind, spec)


def map_prior(
    spec: str,
    labels: LabelSet,
    params: ContextParams,
    *,
    area: SearchArea | None = None,
    grid: GeoRaster | None = None,
    mask: np.ndarray | None = None,
    client: httpx.Client | None = None,
    sleep: Callable[[float], None] = time.sleep,
    fusion: str = "weighted",
) -> MapPrior:
    """The map prior of ``labels`` from the source ``spec`` on ``grid`` (or a grid over ``area``).

    Parameters
    ----------
    spec
        ``"osm"`` (Overpass) or a map/vector file path.
    labels
        Labels and weights (from :mod:`lmpath.labels` or ``--labels``).
    params
        The ``[context]`` settings.
    area, grid
        The search area (a grid is made over its fence at ``params.gsd_m``) or a given grid.
    mask
        The searchable pixels of the grid; every pixel when None.
    client, sleep
        Injected HTTP client and wait function (Overpass only).
    fusion
        How the label masks combine: ``weighted``, ``sum`` or ``max``.
    """
    if grid is None:
        if area is None:
            raise ContextError("map_prior needs a search area or a grid")
        grid = fence_grid(area, params.gsd_m)
    rules: list[LabelRule] = [
        r for r in (label_rule(lab.label, lab.osm_tags) for lab in labels.labels) if r
    ]
    source = open_source(spec, params, client=client, sleep=sleep)
    features = source.load(grid_bounds_lonlat(grid), rules)
    return build_map_prior(features, labels, grid, mask, fusion=fusion)
