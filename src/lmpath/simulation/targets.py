"""Where the targets are: ground-truth points, or samples from a density or a class raster.

Every sampler takes a seed or generator and returns (n, 2) points in the raster's CRS.

Class rasters
-------------
``per="pixel"`` draws targets uniformly over the pixels of the class (each at a uniform position
inside its pixel). ``per="object"`` treats each 8-connected component of the class as one object
(a car is an object, not 2,000 pixels) and places each target at an object's centroid, drawing
objects uniformly: without replacement while there are enough objects, with replacement beyond
(50 targets over the 4 cars of the Potsdam crop repeat those 4 cars). Fewer objects than targets
logs a warning: for an area class (one connected road network is one object) ``per="pixel"`` is
the meaningful choice.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from pyproj import Transformer
from scipy import ndimage

from lmpath.errors import SimulationError
from lmpath.geo.frame import LocalFrame
from lmpath.geo.rasterize import area_mask
from lmpath.types import GeoRaster, SearchArea

PER_CHOICES = ("pixel", "object")
log = logging.getLogger("lmpath")


def load_target_points(path: str | Path, frame: LocalFrame) -> np.ndarray:
    """Point and MultiPoint features of a GeoJSON file (WGS84 lon/lat) as (n, 2) local coordinates.

    Raises
    ------
    SimulationError
        The file is missing, not GeoJSON, or holds no points or a point out of range.
    """
    p = Path(path)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise SimulationError(f"cannot read target points: {exc.strerror}", path=p) from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise SimulationError(f"target points are not JSON: {exc}", path=p) from None
    if not isinstance(doc, dict):
        raise SimulationError("not a GeoJSON FeatureCollection or Feature", path=p)
    feats = [doc] if doc.get("type") == "Feature" else doc.get("features")
    if not isinstance(feats, list):
        raise SimulationError("not a GeoJSON FeatureCollection or Feature", path=p)
    pts: list[list[float]] = []
    for i, f in enumerate(feats):
        geom = f.get("geometry") if isinstance(f, dict) else None
        if not isinstance(geom, dict):
            continue
        coords: Any = geom.get("coordinates")
        kind = geom.get("type")
        try:
            if kind == "Point":
                pts.append([float(coords[0]), float(coords[1])])
            elif kind == "MultiPoint":
                pts.extend([float(c[0]), float(c[1])] for c in coords)
        except (TypeError, ValueError, IndexError):
            raise SimulationError(f"feature {i} has malformed point coordinates", path=p) from None
    if not pts:
        raise SimulationError("no Point or MultiPoint features: no targets", path=p)
    ll = np.asarray(pts, dtype=np.float64)
    bad = ~np.isfinite(ll).all(axis=1) | (np.abs(ll[:, 0]) > 180) | (np.abs(ll[:, 1]) > 90)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise SimulationError(
            f"target {i} has coordinates out of range (lon {ll[i, 0]}, lat {ll[i, 1]}); "
            "GeoJSON points are (lon, lat) in WGS84",
            path=p,
        )
    return frame.to_local(ll)


def _pixel_points(raster: GeoRaster, flat: np.ndarray, gen: np.random.Generator) -> np.ndarray:
    """Uniform points inside the pixels with flat (row-major) indices ``flat``."""
    rows, cols = np.divmod(flat, raster.width)
    u = gen.random((flat.size, 2))
    t = raster.transform
    c = cols + u[:, 0]
    r = rows + u[:, 1]
    return np.column_stack([t.a * c + t.b * r + t.c, t.d * c + t.e * r + t.f])


def _within(raster: GeoRaster, within: np.ndarray | None) -> np.ndarray:
    ok = np.ones((raster.height, raster.width), bool) if raster.valid is None else raster.valid
    if within is not None:
        if within.shape != ok.shape:
            raise SimulationError(f"mask shape {within.shape} differs from the raster's {ok.shape}")
        ok = ok & within
    return ok


def _check_n(n: int) -> None:
    if n < 1:
        raise SimulationError(f"number of targets must be >= 1, got {n}")


def sample_from_density(
    raster: GeoRaster,
    n: int,
    *,
    rng: np.random.Generator | int = 0,
    within: np.ndarray | None = None,
) -> np.ndarray:
    """Draw ``n`` targets with probability proportional to the raster's values (e.g. the heatmap).

    ``within`` is an optional (H, W) bool mask (e.g. the searchable area) outside which no target
    is drawn; invalid pixels never hold targets.

    Examples
    --------
    >>> from affine import Affine
    >>> r = GeoRaster(np.array([[0.0, 1.0], [0.0, 0.0]]), Affine(1, 0, 0, 0, -1, 2), "EPSG:32633")
    >>> pts = sample_from_density(r, 3, rng=1)
    >>> bool(((pts[:, 0] >= 1) & (pts[:, 1] >= 1)).all())
    True
    """
    _check_n(n)
    if raster.data.ndim != 2:
        raise SimulationError("a density raster must have one band")
    d = np.asarray(raster.data, dtype=np.float64)
    ok = _within(raster, within)
    vals = np.where(ok, d, 0.0).ravel()
    if not np.isfinite(vals).all() or (vals < 0).any():
        raise SimulationError("density raster holds NaN, infinite or negative values")
    total = vals.sum()
    if total <= 0:
        raise SimulationError("density raster has no positive mass where targets may lie")
    gen = np.random.default_rng(rng)
    flat = gen.choice(vals.size, size=n, p=vals / total)
    return _pixel_points(raster, flat, gen)


def sample_from_classes(
    raster: GeoRaster,
    class_id: int,
    n: int,
    *,
    per: str = "pixel",
    rng: np.random.Generator | int = 0,
    within: np.ndarray | None = None,
) -> np.ndarray:
    """Draw ``n`` targets on the pixels of class ``class_id`` (see the module notes for ``per``).

    Examples
    --------
    >>> from affine import Affine
    >>> cls = np.zeros((6, 6), np.uint8); cls[0:2, 0:2] = 5; cls[4:6, 4:6] = 5
    >>> r = GeoRaster(cls, Affine(1, 0, 0, 0, -1, 6), "EPSG:32633")
    >>> sorted(map(tuple, sample_from_classes(r, 5, 2, per="object").tolist()))
    [(1.0, 5.0), (5.0, 1.0)]
    """
    _check_n(n)
    if per not in PER_CHOICES:
        raise SimulationError(f"unknown target sampling {per!r}; choose one of: pixel, object")
    if raster.data.ndim != 2:
        raise SimulationError("a class raster must have one band")
    mask = (raster.data == class_id) & _within(raster, within)
    if not mask.any():
        present = ", ".join(str(v) for v in np.unique(raster.data)[:20])
        raise SimulationError(f"class {class_id} has no pixels here (classes present: {present})")
    gen = np.random.default_rng(rng)
    if per == "pixel":
        flat = np.flatnonzero(mask.ravel())
        return _pixel_points(raster, gen.choice(flat, size=n), gen)
    return _object_centroids(raster, mask, n, gen, class_id)


def _object_centroids(
    raster: GeoRaster, mask: np.ndarray, n: int, gen: np.random.Generator, class_id: int
) -> np.ndarray:
    labels, k = ndimage.label(mask, structure=np.ones((3, 3), bool))
    if k < n:
        log.warning(
            "class %d has %d object(s) here for %d targets: every target is drawn from the "
            "same %d place(s); for an area class (roads, grass) use per pixel (--per pixel)",
            class_id,
            k,
            n,
            k,
        )
    rc = np.asarray(ndimage.center_of_mass(mask, labels, np.arange(1, k + 1)), dtype=np.float64)
    pick = gen.choice(k, size=n, replace=n > k)
    t = raster.transform
    c = rc[pick, 1] + 0.5  # pixel centres
    r = rc[pick, 0] + 0.5
    return np.column_stack([t.a * c + t.b * r + t.c, t.d * c + t.e * r + t.f])


def count_objects(raster: GeoRaster, class_id: int) -> int:
    """Number of 8-connected objects of class ``class_id``."""
    _, k = ndimage.label(raster.data == class_id, structure=np.ones((3, 3), bool))
    return int(k)


def sample_classes_in_area(
    classes: GeoRaster,
    area: SearchArea,
    class_id: int,
    n: int,
    *,
    per: str = "object",
    rng: np.random.Generator | int = 0,
) -> np.ndarray:
    """Targets on class ``class_id`` inside ``area``, returned in the area's local frame.

    The class raster may be in any CRS: the area is carried into the raster's CRS for the mask and
    the sampled points are carried back, so class ids are never resampled.
    """
    to_raster = Transformer.from_crs(area.frame.crs, classes.crs, always_xy=True)

    def carry(xy: np.ndarray) -> np.ndarray:
        return np.column_stack(to_raster.transform(xy[:, 0], xy[:, 1]))

    within = area_mask(classes, shapely.transform(area.area, carry))
    xy = sample_from_classes(classes, class_id, n, per=per, rng=rng, within=within)
    back = Transformer.from_crs(classes.crs, area.frame.crs, always_xy=True)
    x, y = back.transform(xy[:, 0], xy[:, 1])
    return np.column_stack([x, y])


def inside_area(area: SearchArea, xy: np.ndarray) -> np.ndarray:
    """(n,) bool: which points lie in the searchable area (fence minus no-fly zones)."""
    return np.asarray(shapely.contains_xy(area.area, xy[:, 0], xy[:, 1]), dtype=bool)


def seeable_targets(
    targets_xy: np.ndarray,
    *,
    reach: Any,
    area: Any,
    angle: float,
    footprint_m: tuple[float, float],
) -> np.ndarray:
    """(n,) True for the targets some photo from a reachable point can see.

    The *seeable* region (:func:`lmpath.waypoints.cover.seeable_region`): inside the searchable
    ``area`` and seen, with the slack to spare, by a footprint (``(across, along)``, turned by
    ``angle``, the lattice's) centred where photo points may sit (``reach`` as
    ``TravelGraph.reachable_region`` gives it, ``INSET_M`` inside). Coverage planners find every
    seeable target at ``p_detect`` 1.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> seeable_targets(np.array([[5.0, 5.0], [40.0, 5.0]]), reach=box(0, 0, 10, 10),
    ...                 area=box(0, 0, 50, 10), angle=0.0, footprint_m=(20.0, 20.0)).tolist()
    [True, False]
    """
    from lmpath.waypoints.cover import intersection, seeable_region
    from lmpath.waypoints.placement import INSET_M

    xy = np.asarray(targets_xy, dtype=np.float64).reshape(-1, 2)
    inner = reach.buffer(-INSET_M) if not reach.is_empty else reach
    see = intersection(seeable_region(inner, angle, footprint_m), area)
    return np.asarray(shapely.contains_xy(see, xy[:, 0], xy[:, 1]), dtype=bool)
