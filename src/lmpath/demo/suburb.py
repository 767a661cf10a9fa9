"""The ``suburb`` layout: curving streets lined with houses, driveways and gardens, and a few sites.

Residential streets run east-west in parallel curves, one or two connectors cross them north-south.
Between the streets sit a school, a shopping centre (car park, mall, clinic with a roof helipad) and
a park with a pond; houses with a driveway, garden trees and now and then a pool fill the rest.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon
from shapely.geometry.base import BaseGeometry

from lmpath.demo.blueprint import (
    Blueprint,
    Road,
    Roof,
    parking_lot,
    pick_colour,
    rect,
    scatter_trees,
)
from lmpath.demo.sites import Box, bare_block, box, hospital_block, park_block, school_block
from lmpath.vocabulary import SurfaceClass

_STEP_M = 2.0


@dataclass(frozen=True)
class _Lot:
    """One house plot: everything it adds, and the outline that must not collide."""

    roof: Roof
    driveway: Polygon
    spot: tuple[float, float, float]
    pool: Polygon | None
    trees: tuple[tuple[float, float, float], ...]
    outline: BaseGeometry
    body: BaseGeometry


def _streets(
    rng: np.random.Generator, w: float, h: float
) -> tuple[list[Road], list[np.ndarray], list[np.ndarray]]:
    """East-west curves (parallel, so the bands between them keep their depth) and connectors."""
    k = max(2, round(h / 100.0))
    spacing = h / k
    lam, phase = float(rng.uniform(260, 460)), float(rng.uniform(0, 2 * math.pi))
    amp = float(rng.uniform(5.0, min(14.0, spacing * 0.12)))
    x = np.arange(-20.0, w + 20.0 + _STEP_M, _STEP_M)
    roads, curves, conns = [], [], []
    for i in range(k):
        c = (i + 0.5) * spacing + float(rng.uniform(-6, 6))
        y = c + amp * float(rng.uniform(0.85, 1.15)) * np.sin(2 * math.pi * x / lam + phase)
        curves.append(np.column_stack([x, y]))
        roads.append(Road(LineString(curves[-1]), 8.0, 1))
    n_conn = 1 if w < 450 else 2
    y = np.arange(-20.0, h + 20.0 + _STEP_M, _STEP_M)
    for j in range(n_conn):
        d = w * (j + 1) / (n_conn + 1) + float(rng.uniform(-30, 30))
        xs = d + float(rng.uniform(4, 12)) * np.sin(2 * math.pi * y / float(rng.uniform(300, 500)))
        conns.append(np.column_stack([xs, y]))
        roads.append(Road(LineString(conns[-1]), 12.0 if j == 0 else 9.0, 2 if j == 0 else 1))
    return roads, curves, conns


def _segments(w: float, h: float, curves: list[np.ndarray], conns: list[np.ndarray]) -> list[Box]:
    """Axis-aligned boxes free of streets between consecutive curves and between connectors."""
    edges = [np.column_stack([curves[0][:, 0], np.full(len(curves[0]), -1e3)])]
    edges += [*curves, np.column_stack([curves[0][:, 0], np.full(len(curves[0]), h + 1000.0)])]
    # x-intervals clear of the connectors (their whole sway, half width and a verge).
    spans = sorted((float(c[:, 0].min()) - 10.0, float(c[:, 0].max()) + 10.0) for c in conns)
    starts = [4.0] + [hi for _, hi in spans]
    ends = [lo for lo, _ in spans] + [w - 4.0]
    out: list[Box] = []
    for lo_c, hi_c in itertools.pairwise(edges):
        for a2, b2 in zip(starts, ends, strict=True):
            sel = (lo_c[:, 0] >= a2) & (lo_c[:, 0] <= b2)
            if not sel.any():
                continue
            lo = max(float(lo_c[sel, 1].max()) + 7.0, 4.0)
            hi = min(float(hi_c[sel, 1].min()) - 7.0, h - 4.0)
            if hi - lo >= 45.0 and b2 - a2 >= 60.0:
                out.append((a2, lo, b2, hi))
    return out


def _centre_site(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """Shopping centre: a big car park in front of a mall, a clinic with a roof helipad beside it."""
    minx, miny, maxx, maxy = b
    clinic_w = min(55.0, (maxx - minx) * 0.35)
    hospital_block(bp, rng, (maxx - clinic_w, miny, maxx, maxy))
    mx = maxx - clinic_w
    depth = maxy - miny
    mall_d = min(30.0, depth * 0.4)
    colour = pick_colour(rng, "white" if rng.random() < 0.6 else "grey")
    bp.roofs.append(
        Roof(
            (minx + mx) / 2, maxy - mall_d / 2 - 2, mx - minx - 6, mall_d, 0.0, colour, "flat", 9.0
        )
    )
    lot_d = depth - mall_d - 8.0
    parking_lot(bp, (minx + mx) / 2, miny + 2 + lot_d / 2, mx - minx - 6, lot_d, 0.0)


def _lot(
    rng: np.random.Generator, p: np.ndarray, t: np.ndarray, n: np.ndarray, road_w: float
) -> _Lot:
    """A house facing the street at point ``p`` (tangent ``t``, normal ``n`` pointing off the street)."""
    setback = float(rng.uniform(6.0, 9.0))
    ln, dp = float(rng.uniform(10.0, 15.0)), float(rng.uniform(8.0, 11.0))
    edge = road_w / 2
    c = p + n * (edge + setback + dp / 2)
    ang = math.degrees(math.atan2(t[1], t[0]))
    family = str(rng.choice(["terracotta", "grey", "brown"], p=[0.5, 0.3, 0.2]))
    roof = Roof(float(c[0]), float(c[1]), ln, dp, ang, pick_colour(rng, family), "gable", 7.0)
    side = 1.0 if rng.random() < 0.5 else -1.0
    dc = p + t * side * (ln / 2 + 2.2) + n * (edge + (setback + dp * 0.6) / 2)
    n_ang = math.degrees(math.atan2(n[1], n[0]))
    drive = rect(float(dc[0]), float(dc[1]), setback + dp * 0.6 + 0.4, 3.2, n_ang)
    sp = p + t * side * (ln / 2 + 2.2) + n * (edge + 3.4)
    spot = (float(sp[0]), float(sp[1]), n_ang if rng.random() < 0.5 else (n_ang + 180.0) % 360)
    back = c + n * (dp / 2 + 7.0)
    pool = None
    if rng.random() < 0.15:
        pool = rect(float(back[0]), float(back[1]), 7.0, 3.5, ang)
    trees = []
    for _ in range(int(rng.integers(0, 3))):
        tp = back + t * float(rng.uniform(-ln / 2, ln / 2)) + n * float(rng.uniform(2.0, 6.0))
        trees.append((float(tp[0]), float(tp[1]), float(rng.uniform(2.0, 3.8))))
    parts = [roof.footprint()] + ([pool] if pool is not None else [])
    parts += [shapely.Point(x, y).buffer(r, quad_segs=4) for x, y, r in trees]
    body = shapely.union_all(parts)
    # The driveway meets its street, so only the rest of the plot is checked against streets.
    return _Lot(roof, drive, spot, pool, tuple(trees), shapely.union(body, drive), body)


def _house_candidates(rng: np.random.Generator, line: np.ndarray, road_w: float) -> list[_Lot]:
    """Plots every 20-26 m along both sides of one street (given as an (n, 2) polyline)."""
    ls = LineString(line)
    out: list[_Lot] = []
    for side in (1.0, -1.0):
        s = float(rng.uniform(5, 15))
        while s < ls.length - 5:
            a, b = ls.interpolate(s - 1.0), ls.interpolate(s + 1.0)
            t = np.array([b.x - a.x, b.y - a.y])
            t /= np.hypot(*t)
            n = side * np.array([-t[1], t[0]])
            p = np.array([(a.x + b.x) / 2, (a.y + b.y) / 2])
            out.append(_lot(rng, p, t, n, road_w))
            s += float(rng.uniform(20.0, 26.0))
    return out


def _place_lots(
    bp: Blueprint, rng: np.random.Generator, lots: list[_Lot], blocked: BaseGeometry
) -> None:
    """Keep the plots that hit no street or site and no earlier plot (in a random order)."""
    outlines = np.array([lot.outline for lot in lots], dtype=object)
    frame = bp.bounds().buffer(-2.0)
    bodies = np.array([lot.body for lot in lots], dtype=object)
    ok = ~shapely.intersects(bodies, blocked) & shapely.within(
        np.array([lot.roof.footprint() for lot in lots], dtype=object), frame
    )
    tree = shapely.STRtree(outlines)
    kept = np.zeros(len(lots), bool)
    for i in rng.permutation(len(lots)):
        if not ok[i]:
            continue
        near = tree.query(outlines[i].buffer(1.0), predicate="intersects")
        if kept[near].any():
            continue
        kept[i] = True
        lot = lots[i]
        bp.roofs.append(lot.roof)
        bp.surfaces.append((lot.driveway, SurfaceClass.PARKING))
        bp.driveways.append(lot.spot)
        if lot.pool is not None:
            bp.surfaces.append((lot.pool, SurfaceClass.WATER))
            bp.pools.append(lot.pool)
        bp.trees.extend(lot.trees)


def suburb(rng: np.random.Generator, width_m: float, height_m: float) -> Blueprint:
    """Curving residential streets with houses, a school, a shopping centre and a park."""
    bp = Blueprint(width_m, height_m)
    roads, curves, conns = _streets(rng, width_m, height_m)
    bp.roads.extend(roads)
    segs = _segments(width_m, height_m, curves, conns)
    cx, cy = width_m / 2, height_m / 2
    segs.sort(key=lambda b: math.hypot((b[0] + b[2]) / 2 - cx, (b[1] + b[3]) / 2 - cy))
    sites: list[Box] = []
    kinds = [("school", 120.0), ("centre", 150.0), ("park", 90.0), ("bare", 50.0)]
    if rng.random() < 0.5:  # which of the two no-fly sites takes the most central segment
        kinds[0], kinds[1] = kinds[1], kinds[0]
    for kind, length in kinds:
        for i, b in enumerate(segs):
            if b[2] - b[0] >= min(length, 0.8 * (b[2] - b[0])) and b[2] - b[0] >= 60.0:
                ln = min(length, b[2] - b[0])
                site = (
                    (b[0], b[1], b[0] + ln, b[3])
                    if rng.random() < 0.5
                    else (b[2] - ln, b[1], b[2], b[3])
                )
                rest = (
                    (site[2] + 2, b[1], b[2], b[3])
                    if site[0] == b[0]
                    else (b[0], b[1], site[0] - 2, b[3])
                )
                segs[i] = rest
                sites.append(site)
                if kind == "school":
                    school_block(bp, rng, site)
                elif kind == "centre":
                    _centre_site(bp, rng, site)
                elif kind == "park":
                    park_block(bp, rng, site, pond=True)
                else:
                    bare_block(bp, rng, site)
                break
    hard = [r.polygon().buffer(1.0) for r in bp.roads] + [box(s).buffer(2.0) for s in sites]
    lots: list[_Lot] = []
    for road in bp.roads:
        lots += _house_candidates(rng, np.asarray(road.centre.coords), road.width)
    _place_lots(bp, rng, lots, shapely.union_all(hard))
    # Copses on what stays open: the fields at the edges and between plots.
    taken = shapely.union_all([bp.hard_union().buffer(2.0)] + [box(s) for s in sites])
    free = bp.bounds().buffer(-1.0).difference(taken)
    scatter_trees(bp, rng, free, int(width_m * height_m / 2500), clump=0.7, r_range=(2.5, 5.0))
    return bp
