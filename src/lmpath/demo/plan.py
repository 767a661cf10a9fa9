"""The demo town's QGroundControl ``.plan``: an inclusion fence, two no-fly zones and a launch point."""

from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np
import shapely
from rasterio.features import geometry_mask
from scipy import ndimage
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.geometry.polygon import orient

from lmpath.demo.blueprint import Blueprint
from lmpath.demo.render import Grid
from lmpath.errors import PlanningError
from lmpath.geo.frame import LocalFrame
from lmpath.vocabulary import SurfaceClass

log = logging.getLogger("lmpath")

#: Launch altitude (AMSL, metres) written as ``plannedHomePosition``'s third value.
HOME_ALT_M = 250.0
#: Clearance of the launch point from the fence, the no-fly zones and from buildings, trees, water.
LAUNCH_CLEARANCE_M = 12.0


def fence_polygon(bp: Blueprint, rng: np.random.Generator) -> Polygon:
    """The inclusion fence: the image inset by a margin, one corner cut off as operators draw them."""
    w, h = bp.width_m, bp.height_m
    m = max(15.0, 0.04 * min(w, h))
    corners = [(m, m), (w - m, m), (w - m, h - m), (m, h - m)]
    k = int(rng.integers(0, 4))
    cut = float(rng.uniform(0.08, 0.18)) * min(w, h)
    pts: list[tuple[float, float]] = []
    for i, (x, y) in enumerate(corners):
        if i != k:
            pts.append((x, y))
            continue
        px, py = corners[i - 1]
        nx, ny = corners[(i + 1) % 4]
        for ax, ay in ((px, py), (nx, ny)):
            d = float(np.hypot(ax - x, ay - y))
            pts.append((x + (ax - x) * cut / d, y + (ay - y) * cut / d))
    return orient(Polygon(pts), sign=-1.0)  # clockwise, as QGC draws them


def _no_fly(bp: Blueprint, fence: Polygon) -> tuple[Polygon, tuple[float, float, float]]:
    """The layout's no-fly site and helipad; in towns too small to hold them, the biggest roofs."""
    inner = fence.buffer(-5.0)
    poly = None
    if bp.no_fly_polygon is not None:
        cut = bp.no_fly_polygon.intersection(inner)
        if isinstance(cut, Polygon) and cut.area >= 100.0:
            poly = cut
    roofs = sorted(bp.roofs, key=lambda r: -r.footprint().area)
    inside = [r for r in roofs if inner.contains(r.footprint())]
    if poly is None:
        if not inside:
            raise PlanningError("demo town has no building inside its fence for a no-fly zone")
        poly = inside[0].footprint().buffer(8.0, join_style="mitre").intersection(inner)
        log.info("demo layout's no-fly site lies outside the fence; using the largest roof")
    heli = bp.helipad
    if heli is None or not fence.buffer(-10.0).contains(Point(heli[0], heli[1])):
        spare = [r for r in inside if not poly.buffer(10.0).contains(Point(r.cx, r.cy))]
        if not spare:
            spare = [r for r in roofs if fence.buffer(-25.0).contains(Point(r.cx, r.cy))] or roofs
        r = spare[0]
        heli = (r.cx, r.cy, max(20.0, math.hypot(r.length, r.width) / 2 + 5.0))
        log.info("demo layout's helipad lies outside the fence; using a large roof")
    return orient(poly.simplify(0.2), sign=-1.0), heli


def launch_point(
    bp: Blueprint,
    grid: Grid,
    classes: np.ndarray,
    fence: Polygon,
    keep_out: BaseGeometry,
    rng: np.random.Generator,
) -> tuple[float, float]:
    """An open spot (lawn, lot or bare ground) near a random corner of the fence, clear of obstacles.

    The clearance from the fence, the no-fly zones and from buildings, trees and water is
    :data:`LAUNCH_CLEARANCE_M`, relaxed step by step in towns too cramped for it.
    """
    fx = np.array(fence.exterior.coords)[:-1]
    corner = fx[int(rng.integers(0, len(fx)))]
    blocked = np.isin(classes, [SurfaceClass.BUILDING, SurfaceClass.TREES, SurfaceClass.WATER])
    dist = ndimage.distance_transform_edt(~blocked) * grid.gsd
    for clearance in (LAUNCH_CLEARANCE_M, LAUNCH_CLEARANCE_M / 2, 2.0):
        region = fence.buffer(-clearance).difference(keep_out.buffer(clearance))
        if region.is_empty:
            continue
        inside = geometry_mask([region], grid.shape, grid.transform, invert=True)
        rows, cols = np.nonzero(inside & (dist >= clearance))
        if len(rows):
            x, y = grid.centres(rows, cols)
            i = int(np.argmin(np.hypot(x - corner[0], y - corner[1])))
            return float(x[i]), float(y[i])
    raise PlanningError("the demo town leaves no open ground for a launch point")


def _latlon(frame: LocalFrame, origin: tuple[float, float], xy: np.ndarray) -> list[list[float]]:
    ll = frame.to_wgs84(np.asarray(xy, np.float64).reshape(-1, 2) + np.asarray(origin))
    return [[round(float(lat), 9), round(float(lon), 9)] for lon, lat in ll]


def make_plan(
    bp: Blueprint,
    grid: Grid,
    classes: np.ndarray,
    frame: LocalFrame,
    origin: tuple[float, float],
    rng: np.random.Generator,
) -> dict[str, Any]:
    """The QGC plan JSON object of the town; ``origin`` is the UTM (x, y) of the image's SW corner."""
    fence = fence_polygon(bp, rng)
    nf_poly, (hx, hy, hr) = _no_fly(bp, fence)
    circle = Point(hx, hy).buffer(hr)
    lx, ly = launch_point(bp, grid, classes, fence, shapely.union(nf_poly, circle), rng)
    home = _latlon(frame, origin, np.array([[lx, ly]]))[0]

    def poly_json(p: Polygon, inclusion: bool) -> dict[str, Any]:
        coords = np.array(p.exterior.coords)[:-1]
        return {"inclusion": inclusion, "polygon": _latlon(frame, origin, coords), "version": 1}

    return {
        "fileType": "Plan",
        "geoFence": {
            "circles": [
                {
                    "circle": {
                        "center": _latlon(frame, origin, np.array([[hx, hy]]))[0],
                        "radius": hr,
                    },
                    "inclusion": False,
                    "version": 1,
                }
            ],
            "polygons": [poly_json(fence, True), poly_json(nf_poly, False)],
            "version": 2,
        },
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": 15,
            "firmwareType": 12,
            "globalPlanAltitudeMode": 1,
            "hoverSpeed": 5,
            "items": [],
            "plannedHomePosition": [home[0], home[1], HOME_ALT_M],
            "vehicleType": 2,
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    }
