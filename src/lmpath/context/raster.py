"""The pure core of the context stage: map features -> per-label masks -> the map prior.

Each label's mask ``M_l`` is 1 on the pixels its features cover (areas filled, lines buffered by
:func:`~lmpath.context.rules.line_width_m`, points as discs), optionally spread by a distance
kernel ``exp(-d / near_m)``. The map prior combines them by the image prior's fusion rules
(``weighted``: ``S = sum_l w_l M_l`` with the label weights, ``sum``: every label weighs 1, ``max``),
zeroed outside the search mask and normalised to sum 1 over it (uniform, with a warning, when no
label has a feature there).

Examples
--------
>>> from affine import Affine
>>> from shapely.geometry import LineString
>>> from lmpath.context.rules import rule_for
>>> from lmpath.geo.frame import LocalFrame
>>> grid = GeoRaster(np.zeros((10, 10), np.float32), Affine(1, 0, 500000, 0, -1, 10), "EPSG:32633")
>>> line = LineString(LocalFrame(grid.crs).to_wgs84([[500000, 5], [500010, 5]]))
>>> feats = MapFeatures((line,), ({"highway": "footway"},), ("line",), "doc")
>>> masks, counts = label_masks(feats, [rule_for("footpath")], grid)
>>> int(masks["footpath"].sum()), counts["footpath"]
(20, 1)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import shapely
from pyproj import CRS, Transformer
from rasterio.features import rasterize
from scipy.ndimage import distance_transform_edt
from shapely.geometry.base import BaseGeometry

from lmpath.context.base import MapFeatures
from lmpath.context.rules import LabelRule, label_rule, line_width_m, vector_rule
from lmpath.errors import ContextError
from lmpath.types import GeoRaster, LabelSet


@dataclass(frozen=True, eq=False)
class MapPrior:
    """The prior drawn from map features on one grid.

    Attributes
    ----------
    heatmap
        float32 (H, W), sums to 1 over the search mask, 0 outside it.
    per_label
        Each served label's mask M_l, float32 in [0, 1].
    feature_counts
        Features that served each label inside the grid.
    unsupported
        Labels no rule serves (they got no mask).
    warnings
        Recoverable oddities (no feature in the area, unknown labels in a file).
    source, attribution
        Where the features came from and the credit they require.
    label_weights
        The weight of each served label (the key of ``per_label``), summed over labels one rule
        serves.
    """

    heatmap: GeoRaster
    per_label: dict[str, GeoRaster]
    feature_counts: dict[str, int]
    unsupported: tuple[str, ...]
    warnings: tuple[str, ...]
    source: str
    attribution: str | None
    label_weights: dict[str, float] = field(default_factory=dict)


def project(features: MapFeatures, crs: str) -> np.ndarray:
    """The features' geometries in ``crs`` (a metric CRS), as a shapely array."""
    t = Transformer.from_crs("EPSG:4326", crs, always_xy=True)
    geoms = np.asarray(features.geoms, dtype=object)
    if not len(geoms):
        return geoms

    def fwd(xy: np.ndarray) -> np.ndarray:
        x, y = t.transform(xy[:, 0], xy[:, 1])
        return np.column_stack([x, y])

    return shapely.transform(geoms, fwd)


def _shapes(
    rule: LabelRule, features: MapFeatures, local: np.ndarray, inside: np.ndarray
) -> list[BaseGeometry]:
    shapes: list[BaseGeometry] = []
    for i in np.flatnonzero(inside):
        tags, kind, geom = features.tags[i], features.kinds[i], local[i]
        if not rule.matches(tags, kind):
            continue
        if kind == "line":
            shapes.append(shapely.buffer(geom, line_width_m(tags) / 2.0))
        elif kind == "point":
            shapes.append(shapely.buffer(geom, rule.point_radius_m))
        elif rule.edge_m > 0:
            shapes.append(shapely.buffer(geom.boundary, rule.edge_m / 2.0))
        else:
            shapes.append(geom)
    return shapes


def label_masks(
    features: MapFeatures,
    rules: Sequence[LabelRule],
    grid: GeoRaster,
    *,
    local: np.ndarray | None = None,
) -> tuple[dict[str, np.ndarray], dict[str, int]]:
    """Each rule's mask M_l on ``grid`` (float32 in [0, 1]) and the features that drew it."""
    sx, sy = grid.pixel_size
    if not CRS.from_user_input(grid.crs).is_projected:
        raise ContextError(f"the context grid needs a metric CRS, got {grid.crs}; warp it first")
    if abs(sx - sy) > 1e-6 * max(sx, sy):
        raise ContextError(f"the context grid needs square pixels, got {sx} x {sy}")
    if local is None:
        local = project(features, grid.crs)
    shape = (grid.height, grid.width)
    x0, y0, x1, y1 = grid.bounds
    pad = 4 * max((r.near_m for r in rules), default=0.0) + 60.0  # wide lines reach in from outside
    inside = (
        shapely.intersects(local, shapely.box(x0 - pad, y0 - pad, x1 + pad, y1 + pad))
        if len(local)
        else np.zeros(0, dtype=bool)
    )
    masks: dict[str, np.ndarray] = {}
    counts: dict[str, int] = {}
    for rule in rules:
        shapes = [s for s in _shapes(rule, features, local, inside) if not s.is_empty]
        counts[rule.label] = len(shapes)
        m = np.zeros(shape, dtype=np.float32)
        if shapes:
            burnt = rasterize(
                shapes, out_shape=shape, transform=grid.transform, fill=0, dtype="uint8"
            )
            m = burnt.astype(np.float32)
            if rule.near_m > 0 and burnt.any():
                d = distance_transform_edt(burnt == 0) * sx
                m = np.exp(-d / rule.near_m).astype(np.float32)
        masks[rule.label] = m
    return masks, counts


def build_map_prior(
    features: MapFeatures,
    labels: LabelSet,
    grid: GeoRaster,
    mask: np.ndarray | None = None,
    *,
    fusion: str = "weighted",
) -> MapPrior:
    """The map prior of ``labels`` on ``grid`` (see the module docstring).

    Parameters
    ----------
    features
        Map features in lon/lat (any source).
    labels
        The labels and their weights.
    grid
        A raster on a metric CRS (the image's grid, or :func:`~lmpath.context.grid.fence_grid`).
    mask
        (H, W) bool, the searchable pixels; all pixels when None.
    fusion
        ``weighted`` (label weights), ``sum`` (each label 1) or ``max``.
    """
    if fusion not in ("weighted", "sum", "max"):
        raise ContextError(f"unknown fusion rule {fusion!r}; choose one of: max, sum, weighted")
    shape = (grid.height, grid.width)
    search = np.ones(shape, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    if search.shape != shape:
        raise ContextError(f"search mask has shape {search.shape}, the grid {shape}")
    rules, weights, unsupported = [], [], []
    for lab in labels.labels:
        rule = label_rule(lab.label, lab.osm_tags)
        if rule is None:
            if not any(t.get("label") for t in features.tags):
                unsupported.append(lab.label)
                continue
            rule = vector_rule(lab.label)
        rules.append(rule)
        weights.append(lab.weight)
    masks, counts = label_masks(features, rules, grid)
    label_weights: dict[str, float] = {}
    for rule, w in zip(rules, weights, strict=True):
        label_weights[rule.label] = label_weights.get(rule.label, 0.0) + float(w)
    score = np.zeros(shape, dtype=np.float32)
    for rule, w in zip(rules, weights, strict=True):
        if fusion == "max":
            np.maximum(score, masks[rule.label], out=score)
        else:
            score += np.float32(w if fusion == "weighted" else 1.0) * masks[rule.label]
    warnings = list(features.warnings)
    if unsupported:
        warnings.append(f"no map rule for label(s) {', '.join(unsupported)}: they were skipped")
    heat = _normalise(score, search)
    if heat is None:
        warnings.append(
            f"no mapped feature of {', '.join(r.label for r in rules) or 'any label'} in the "
            f"searchable area ({features.source}): the map prior is uniform"
        )
        heat = np.where(search, np.float32(1.0 / max(int(search.sum()), 1)), np.float32(0.0))
    return MapPrior(
        heatmap=grid.with_data(heat.astype(np.float32), valid=None),
        per_label={k: grid.with_data(v, valid=None) for k, v in masks.items()},
        feature_counts=counts,
        unsupported=tuple(unsupported),
        warnings=tuple(warnings),
        source=features.source,
        attribution=features.attribution,
        label_weights=label_weights,
    )


def _normalise(score: np.ndarray, mask: np.ndarray) -> np.ndarray | None:
    s = np.where(mask, score, np.float32(0.0)).astype(np.float32)
    total = float(s.sum(dtype=np.float64))
    if not np.isfinite(total) or total <= 0:
        return None
    return (s / np.float32(total)).astype(np.float32)


def fuse_priors(image: np.ndarray, map_: np.ndarray, weight: float, mask: np.ndarray) -> np.ndarray:
    """``(1 - weight) * image + weight * map`` over ``mask``: an arithmetic mixture of two priors.

    Both inputs sum to 1 over ``mask``, so the result does too; a pixel either prior favours keeps
    probability (a geometric mixture would zero every pixel one of them misses).

    Examples
    --------
    >>> m = np.array([[True, True, False]])
    >>> fuse_priors(np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]), 0.25, m).tolist()
    [[0.75, 0.25, 0.0]]
    """
    if not 0 <= weight <= 1:
        raise ContextError(f"context weight must be in [0, 1], got {weight}")
    out = np.where(mask, (1 - weight) * image + weight * map_, 0.0)
    return out.astype(np.asarray(image).dtype)
