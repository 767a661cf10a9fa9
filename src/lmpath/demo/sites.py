"""Sites that several layouts share: car parks, parks with ponds, a school, a hospital, a building site.

Each takes the blueprint, a seeded generator and an axis-aligned box (minx, miny, maxx, maxy) in town
metres, and draws into the box.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import LineString, Point, Polygon

from lmpath.demo.blueprint import (
    Blueprint,
    Roof,
    parking_lot,
    pick_colour,
    scatter_trees,
)
from lmpath.vocabulary import SurfaceClass

Box = tuple[float, float, float, float]  # minx, miny, maxx, maxy


def blob(rng: np.random.Generator, cx: float, cy: float, r: float, n: int = 24) -> Polygon:
    """An irregular rounded polygon (a pond, a copse outline) of mean radius ``r``."""
    t = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    k = np.arange(1, 4)
    amp = rng.uniform(0.05, 0.18, 3) / k
    ph = rng.uniform(0, 2 * math.pi, 3)
    rad = r * (1.0 + (amp[None, :] * np.sin(k[None, :] * t[:, None] + ph[None, :])).sum(axis=1))
    poly = Polygon(np.column_stack([cx + rad * np.cos(t), cy + rad * np.sin(t)]))
    return poly.buffer(r * 0.15).buffer(-r * 0.15)  # round the corners


def inset(b: Box, d: float) -> Box:
    return b[0] + d, b[1] + d, b[2] - d, b[3] - d


def box(b: Box) -> Polygon:
    return shapely.box(*b)


def parking_block(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    inner = inset(b, 5.0)
    w, h = inner[2] - inner[0], inner[3] - inner[1]
    cx, cy = (inner[0] + inner[2]) / 2, (inner[1] + inner[3]) / 2
    if w >= h:
        parking_lot(bp, cx, cy, w, h, 0.0)
    else:
        parking_lot(bp, cx, cy, h, w, 90.0)
    border = box(inset(b, 0.5)).difference(box(inner).buffer(0.5))
    scatter_trees(bp, rng, border, int((w + h) / 9), r_range=(1.6, 2.0))


def park_block(bp: Blueprint, rng: np.random.Generator, b: Box, *, pond: bool) -> None:
    inner = box(inset(b, 1.0))
    minx, miny, maxx, maxy = inset(b, 1.0)
    obstacles = []
    if pond and min(maxx - minx, maxy - miny) >= 30.0:
        r = 0.28 * min(maxx - minx, maxy - miny)
        cx = float(rng.uniform(minx + r + 4, maxx - r - 4))
        cy = float(rng.uniform(miny + r + 4, maxy - r - 4))
        water = blob(rng, cx, cy, r)
        bp.surfaces.append((water, SurfaceClass.WATER))
        obstacles.append(water.buffer(1.5))
    path = LineString([(minx, miny), (maxx, maxy)])
    if rng.random() < 0.5:
        path = LineString([(minx, maxy), (maxx, miny)])
    path_poly = path.buffer(1.3).intersection(inner)
    if obstacles:
        path_poly = path_poly.difference(obstacles[0].buffer(2.0))
    bp.surfaces.append((path_poly, SurfaceClass.BARE))
    obstacles.append(path_poly.buffer(0.5))
    free = inner.buffer(-1.0).difference(shapely.union_all(obstacles))
    area = (maxx - minx) * (maxy - miny)
    scatter_trees(bp, rng, free, int(area / 140), clump=0.6, r_range=(2.5, 6.0))


def school_block(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """A school: an L-shaped building, a sports field inside a track, a staff car park."""
    minx, miny, maxx, maxy = inset(b, 3.0)
    w, h = maxx - minx, maxy - miny
    colour = pick_colour(rng, "grey")
    bp.roofs.append(
        Roof(minx + w * 0.2, (miny + maxy) / 2, h * 0.9, w * 0.22, 90.0, colour, "flat", 12.0)
    )
    bp.roofs.append(
        Roof(minx + w * 0.405, maxy - h * 0.12, w * 0.19, h * 0.2, 0.0, colour, "flat", 12.0)
    )
    fx0, fx1 = minx + w * 0.52, maxx - 3.0
    fy0, fy1 = miny + h * 0.3, maxy - 3.0
    track = shapely.box(fx0, fy0, fx1, fy1)
    bp.surfaces.append((track, SurfaceClass.BARE))
    field = track.buffer(-4.0)
    bp.surfaces.append((field, SurfaceClass.GRASS))
    bp.paint.append(field.buffer(-1.0).exterior)
    fc = field.centroid
    bp.paint.append(LineString([(fc.x, fy0 + 5.0), (fc.x, fy1 - 5.0)]))
    bp.paint.append(Point(fc.x, fc.y).buffer(min(fx1 - fx0, fy1 - fy0) * 0.12).exterior)
    lot_w = fx1 - fx0
    parking_lot(bp, (fx0 + fx1) / 2, miny + h * 0.13, lot_w, h * 0.22, 0.0)
    bp.no_fly_polygon = shapely.box(*inset(b, 1.0))


def hospital_block(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """A hospital: a big flat roof with a helipad mark, a visitors' car park."""
    minx, miny, maxx, maxy = inset(b, 3.0)
    w, h = maxx - minx, maxy - miny
    cx, cy = minx + w * 0.3, (miny + maxy) / 2
    bw, bh = w * 0.55, h * 0.8
    bp.roofs.append(Roof(cx, cy, bw, bh, 0.0, pick_colour(rng, "white"), "flat", 24.0))
    pad_r = min(bw, bh) * 0.18
    hx, hy = cx, cy
    bp.pads.append(
        shapely.box(hx - pad_r * 1.25, hy - pad_r * 1.25, hx + pad_r * 1.25, hy + pad_r * 1.25)
    )
    bp.paint.append(Point(hx, hy).buffer(pad_r).exterior.buffer(0.4))
    s = pad_r * 0.5
    bp.paint.append(shapely.box(hx - s, hy - s, hx - s * 0.6, hy + s))
    bp.paint.append(shapely.box(hx + s * 0.6, hy - s, hx + s, hy + s))
    bp.paint.append(shapely.box(hx - s, hy - s * 0.15, hx + s, hy + s * 0.15))
    bp.helipad = (hx, hy, 35.0)
    lx0 = minx + w * 0.62
    parking_lot(bp, (lx0 + maxx) / 2, (miny + maxy) / 2, h - 4, maxx - lx0 - 2, 90.0)


def bare_block(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """A construction site: bare soil with a site hut."""
    inner = inset(b, 2.0)
    bp.surfaces.append((box(inner), SurfaceClass.BARE))
    cx, cy = inner[0] + 8.0, inner[1] + 6.0
    bp.roofs.append(Roof(cx, cy, 10.0, 4.0, 0.0, pick_colour(rng, "white"), "flat", 3.0))
