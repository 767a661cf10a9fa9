"""A generator of realistic fences for property tests and ``bench/robustness.py``.

:func:`random_site` draws, from one seed, what real sites look like (issue 11): a fence of one to
three inclusion shapes (concave star polygons and circles, overlapping or apart), 0-15 no-fly zones
(polygons and circles of random shapes), some straddling the fence edge, some touching or
overlapping another zone, some pairs leaving a corridor narrower than twice the safety margin,
and a launch point inside the searchable area, often a few metres from a zone. Sizes scale with
the camera footprint at the drawn altitude (15-120 m), so the lattice stays at a few dozen to a
few hundred cells whatever the altitude. :func:`sites` wraps it as a hypothesis strategy (over the
seed: examples are reproducible from the seed the failure prints).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
import shapely.affinity
from affine import Affine
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry

from lmpath.geo.frame import LocalFrame
from lmpath.geo.rasterize import area_mask
from lmpath.params import PlannerParams
from lmpath.planning import PlanningProblem, TravelGraph, build_problem
from lmpath.types import GeoRaster, SearchArea
from lmpath.waypoints import WaypointSet, footprint, get_camera, search_waypoints

FRAME = LocalFrame("EPSG:32632")
CAMERA = "sony-ilce-qx1"


@dataclass(frozen=True)
class Site:
    """One generated site: the area, the altitude and the safety margin to plan it at."""

    seed: int
    area: SearchArea
    altitude_m: float
    margin_m: float


def _star(rng: np.random.Generator, c: np.ndarray, r: float, k: int, jag: float) -> Polygon:
    """A star-shaped (often concave) polygon of ``k`` vertices round ``c``, radius about ``r``."""
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    rad = r * rng.uniform(1 - jag, 1 + jag * 0.3, k)
    pts = c + np.column_stack([np.cos(ang), np.sin(ang)]) * rad[:, None]
    return shapely.make_valid(Polygon(pts)).buffer(0)


def _shape(rng: np.random.Generator, c: np.ndarray, r: float) -> BaseGeometry:
    kind = rng.integers(3)
    if kind == 0:
        return Point(c).buffer(r, quad_segs=8)
    if kind == 1:
        w, h = r * rng.uniform(0.4, 1.6, 2)
        box = shapely.box(c[0] - w, c[1] - h, c[0] + w, c[1] + h)
        return shapely.affinity.rotate(box, float(rng.uniform(0, 180)), origin=(c[0], c[1]))
    return _star(rng, c, r, int(rng.integers(4, 9)), 0.5)


def _largest(g: BaseGeometry) -> BaseGeometry:
    parts = [p for p in shapely.get_parts(g) if isinstance(p, Polygon)]
    return max(parts, key=lambda p: p.area) if parts else Polygon()


def random_site(seed: int, altitude_m: float | None = None) -> Site:
    """A realistic site from ``seed`` (see the module docstring); ``altitude_m`` fixes the
    altitude (the same seed then gives the same shapes scaled to that altitude's footprint)."""
    rng = np.random.default_rng(seed)
    drawn = float(rng.choice([15, 20, 30, 40, 60, 90, 120]))
    altitude = drawn if altitude_m is None else float(altitude_m)
    margin = float(rng.choice([0.0, 2.0, 5.0]))
    fp = footprint(get_camera(CAMERA), altitude_m=altitude)
    cell = float(np.sqrt(fp.side_m * fp.front_m))
    scale = cell * rng.uniform(2.5, 5.0)  # the fence's radius: about 20-80 cells in all
    shapes = []
    for k in range(int(rng.integers(1, 4))):
        c = np.zeros(2) if k == 0 else rng.uniform(-1.2, 1.2, 2) * scale
        r = scale * rng.uniform(0.5, 1.0)
        if rng.random() < 0.3:
            shapes.append(Point(c).buffer(r, quad_segs=16))
        else:
            shapes.append(_star(rng, c, r, int(rng.integers(5, 14)), 0.6))
    fence = shapely.union_all(shapes)
    if not isinstance(fence, Polygon):
        fence = shapely.make_valid(fence)
    zones: list[BaseGeometry] = []
    edge = fence.boundary
    for _ in range(int(rng.integers(0, 16))):
        r = cell * rng.uniform(0.15, 0.8)
        roll = rng.random()
        if roll < 0.3:  # straddling the fence edge
            p = edge.interpolate(float(rng.uniform(0, edge.length)))
            c = np.array([p.x, p.y])
        elif roll < 0.55 and zones:  # touching or overlapping another zone
            z = zones[int(rng.integers(len(zones)))]
            zc = np.array([z.centroid.x, z.centroid.y])
            zr = float(np.sqrt(z.area / np.pi))
            a = rng.uniform(0, 2 * np.pi)
            c = zc + (zr + r) * rng.uniform(0.7, 1.05) * np.array([np.cos(a), np.sin(a)])
        elif roll < 0.75 and zones:  # a corridor narrower than twice the margin
            z = zones[int(rng.integers(len(zones)))]
            gap = rng.uniform(0.2, 2.0) * max(margin, 1.0)
            d = float(rng.uniform(0, 2 * np.pi))
            # the zone's copy moved along d until it is ``gap`` from the original
            lo, hi = 0.0, 1000.0
            for _ in range(30):
                mid = (lo + hi) / 2
                moved = shapely.affinity.translate(z, np.cos(d) * mid, np.sin(d) * mid)
                lo, hi = (mid, hi) if moved.distance(z) < gap else (lo, mid)
            zones.append(shapely.affinity.translate(z, np.cos(d) * hi, np.sin(d) * hi))
            continue
        else:
            x0, y0, x1, y1 = fence.bounds
            c = rng.uniform([x0, y0], [x1, y1])
        zones.append(_shape(rng, c, r))
    zones = [z for z in zones if not z.is_empty and z.intersects(fence)]
    area = fence.difference(shapely.union_all(zones)) if zones else fence
    if area.area < 0.05 * fence.area:  # zones swallowed the fence: keep the first few
        zones = zones[:2]
        area = fence.difference(shapely.union_all(zones)) if zones else fence
    launch = _launch(rng, area, zones)
    return Site(
        seed=seed,
        area=SearchArea(FRAME, fence, tuple(zones), area, launch),
        altitude_m=altitude,
        margin_m=margin,
    )


def _launch(rng: np.random.Generator, area: BaseGeometry, zones: list[BaseGeometry]) -> np.ndarray:
    """A point of the largest piece of the area, half the time a few metres from a zone."""
    piece = _largest(area)
    if zones and rng.random() < 0.5:
        z = zones[int(rng.integers(len(zones)))]
        ring = z.buffer(float(rng.uniform(1.0, 4.0))).boundary.intersection(piece)
        if not ring.is_empty and ring.length > 0:
            p = ring.interpolate(float(rng.uniform(0, ring.length)))
            if piece.contains(p):
                return np.array([p.x, p.y])
    x0, y0, x1, y1 = piece.bounds
    for _ in range(200):
        q = rng.uniform([x0, y0], [x1, y1])
        if piece.contains(Point(q)):
            return q
    p = piece.representative_point()
    return np.array([p.x, p.y])


def uniform_prior(area: SearchArea, seed: int = 0) -> tuple[GeoRaster, np.ndarray]:
    """A random prior (4 m pixels, gamma noise over 40 m blocks) and its area mask, normalised."""
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = area.fence.bounds
    w, h = int((x1 - x0) // 4) + 3, int((y1 - y0) // 4) + 3
    blocks = rng.gamma(0.7, size=(h // 10 + 1, w // 10 + 1)).astype(np.float32)
    data = np.kron(blocks, np.ones((10, 10), np.float32))[:h, :w] + 1e-3
    raster = GeoRaster(data, Affine(4, 0, x0 - 4, 0, -4, y1 + 4), FRAME.crs)
    mask = area_mask(raster, area.area)
    d = np.where(mask, raster.data, 0.0).astype(np.float32)
    return raster.with_data(d / max(float(d.sum()), 1e-30)), mask


def site_problem(site: Site) -> tuple[WaypointSet, PlanningProblem]:
    """The site's waypoints and travel model, as the pipeline builds them."""
    fp = footprint(get_camera(CAMERA), altitude_m=site.altitude_m)
    graph = TravelGraph(site.area, site.margin_m)
    heat, mask = uniform_prior(site.area, site.seed)
    ws = search_waypoints(site.area.area, graph.reachable_region(), fp, heat, mask)
    problem = build_problem(
        ws.waypoints,
        site.area,
        PlannerParams(safety_margin_m=site.margin_m),
        speed_m_s=10.0,
        line_spacing_m=fp.line_spacing_m,
        footprint_m=(fp.side_m, fp.front_m),
        graph=graph,
    )
    if len(problem.dropped):
        ws = ws.without(problem.dropped)
    return ws, problem


def sites() -> st.SearchStrategy[Site]:
    """Hypothesis strategy over :func:`random_site` seeds."""
    return st.integers(min_value=0, max_value=2**31 - 1).map(random_site)
