"""Town layouts: each draws a :class:`~lmpath.demo.blueprint.Blueprint` from a seeded generator.

Layouts are registered in :data:`LAYOUTS` under the name ``make_town(layout=...)`` accepts:

- ``grid``: downtown blocks on a street grid (perimeter blocks, parking blocks, parks with ponds,
  a school and a hospital with a roof helipad);
- ``suburb``: see :mod:`lmpath.demo.suburb`;
- ``industrial``: see :mod:`lmpath.demo.industrial`.

Examples
--------
>>> "grid" in LAYOUTS.names()
True
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import LineString, Point, Polygon

from lmpath.demo.blueprint import (
    Blueprint,
    Road,
    Roof,
    RoofKind,
    parking_lot,
    pick_colour,
    rect,
    rotate_blueprint,
    scatter_trees,
)
from lmpath.registry import Registry
from lmpath.vocabulary import SurfaceClass

#: A layout: (rng, width_m, height_m) -> Blueprint.
LayoutFn = Callable[[np.random.Generator, float, float], Blueprint]

LAYOUTS: Registry[Blueprint] = Registry("town layout")

Box = tuple[float, float, float, float]  # minx, miny, maxx, maxy


def _street_positions(
    rng: np.random.Generator, lo: float, hi: float, step: tuple[float, float]
) -> list[float]:
    pos = [lo + float(rng.uniform(0.0, step[0] * 0.5))]
    while pos[-1] < hi:
        pos.append(pos[-1] + float(rng.uniform(*step)))
    return pos


def _widths(rng: np.random.Generator, n: int) -> list[float]:
    # Every third street or so is an avenue; the others are two-lane streets.
    main = int(rng.integers(0, 3))
    return [16.0 if i % 3 == main else float(rng.choice([11.0, 12.0, 13.0])) for i in range(n)]


def blob(rng: np.random.Generator, cx: float, cy: float, r: float, n: int = 24) -> Polygon:
    """An irregular rounded polygon (a pond, a copse outline) of mean radius ``r``."""
    t = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    k = np.arange(1, 4)
    amp = rng.uniform(0.05, 0.18, 3) / k
    ph = rng.uniform(0, 2 * math.pi, 3)
    rad = r * (1.0 + (amp[None, :] * np.sin(k[None, :] * t[:, None] + ph[None, :])).sum(axis=1))
    poly = Polygon(np.column_stack([cx + rad * np.cos(t), cy + rad * np.sin(t)]))
    return poly.buffer(r * 0.15).buffer(-r * 0.15)  # round the corners


def _inset(b: Box, d: float) -> Box:
    return b[0] + d, b[1] + d, b[2] - d, b[3] - d


def _box(b: Box) -> Polygon:
    return shapely.box(*b)


def _perimeter_block(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """Downtown perimeter block: building rows along all four sides, a courtyard inside."""
    inner = _inset(b, 2.5)
    depth = float(rng.uniform(11.0, 15.0))
    minx, miny, maxx, maxy = inner
    if maxx - minx < 2 * depth + 8 or maxy - miny < 2 * depth + 8:
        _building_row(bp, rng, inner, horizontal=(maxx - minx) >= (maxy - miny))
        return
    family = str(rng.choice(["grey", "terracotta", "brown", "white"], p=[0.35, 0.3, 0.2, 0.15]))
    sides: list[tuple[Box, bool]] = [
        ((minx, maxy - depth, maxx, maxy), True),
        ((minx, miny, maxx, miny + depth), True),
        ((minx, miny + depth, minx + depth, maxy - depth), False),
        ((maxx - depth, miny + depth, maxx, maxy - depth), False),
    ]
    gap_sides = rng.permutation(4)[:2]
    for i, (sb, horizontal) in enumerate(sides):
        _segments(bp, rng, sb, horizontal, family, driveway=bool(i in gap_sides), block=b)
    court = (minx + depth + 1.0, miny + depth + 1.0, maxx - depth - 1.0, maxy - depth - 1.0)
    cw, ch = court[2] - court[0], court[3] - court[1]
    if cw > 22 and ch > 22 and rng.random() < 0.35:
        along = 0.0 if cw >= ch else 90.0
        length, dep = (cw, ch) if along == 0.0 else (ch, cw)
        parking_lot(
            bp, (court[0] + court[2]) / 2, (court[1] + court[3]) / 2, length - 2, dep - 2, along
        )
    else:
        scatter_trees(bp, rng, _box(court).buffer(-1.0), int(cw * ch / 250) + 1, clump=0.4)


def _segments(
    bp: Blueprint,
    rng: np.random.Generator,
    sb: Box,
    horizontal: bool,
    family: str,
    *,
    driveway: bool,
    block: Box,
) -> None:
    """Split one side of a perimeter block into buildings, leaving a driveway gap if asked."""
    lo, hi = (sb[0], sb[2]) if horizontal else (sb[1], sb[3])
    cuts = [lo]
    while hi - cuts[-1] > 18:
        cuts.append(cuts[-1] + float(rng.uniform(14.0, 30.0)))
    cuts[-1] = hi
    gap = int(rng.integers(0, len(cuts) - 1)) if driveway and len(cuts) > 2 else -1
    for i in range(len(cuts) - 1):
        a, z = cuts[i], cuts[i + 1]
        if i == gap:
            _driveway_gap(bp, sb, horizontal, a, z, block)
            continue
        a, z = a + 0.3, z - 0.3
        if horizontal:
            cx, cy, ln, wd, ang = (a + z) / 2, (sb[1] + sb[3]) / 2, z - a, sb[3] - sb[1], 0.0
        else:
            cx, cy, ln, wd, ang = (sb[0] + sb[2]) / 2, (a + z) / 2, z - a, sb[2] - sb[0], 90.0
        kind: RoofKind = "gable" if rng.random() < 0.55 else "flat"
        fam = family if rng.random() < 0.7 else str(rng.choice(["grey", "terracotta", "brown"]))
        colour = pick_colour(rng, "white" if kind == "flat" and rng.random() < 0.4 else fam)
        bp.roofs.append(Roof(cx, cy, ln, wd, ang, colour, kind, float(rng.uniform(10, 22))))


def _driveway_gap(bp: Blueprint, sb: Box, horizontal: bool, a: float, z: float, block: Box) -> None:
    """A paved passage through a building row, from the street to the courtyard."""
    mid = (a + z) / 2
    if horizontal:
        y0, y1 = sorted((sb[1], sb[3]))
        on_top = abs(sb[3] - block[3]) < abs(sb[1] - block[1])
        ya, yb = (y0, block[3]) if on_top else (block[1], y1)
        bp.surfaces.append((shapely.box(mid - 2.0, ya, mid + 2.0, yb), SurfaceClass.PARKING))
        bp.driveways.append((mid, (ya + yb) / 2, 90.0))
    else:
        x0, x1 = sorted((sb[0], sb[2]))
        on_right = abs(sb[2] - block[2]) < abs(sb[0] - block[0])
        xa, xb = (x0, block[2]) if on_right else (block[0], x1)
        bp.surfaces.append((shapely.box(xa, mid - 2.0, xb, mid + 2.0), SurfaceClass.PARKING))
        bp.driveways.append(((xa + xb) / 2, mid, 0.0))


def _building_row(bp: Blueprint, rng: np.random.Generator, b: Box, *, horizontal: bool) -> None:
    """A narrow block: one row of buildings with small forecourts."""
    minx, miny, maxx, maxy = b
    n = max(1, int(((maxx - minx) if horizontal else (maxy - miny)) // 22))
    family = str(rng.choice(["grey", "terracotta", "brown"]))
    for i in range(n):
        if horizontal:
            w = (maxx - minx) / n
            cx, cy, ln, wd, ang = (
                minx + (i + 0.5) * w,
                (miny + maxy) / 2,
                w - 3,
                maxy - miny - 8,
                0.0,
            )
            fore = shapely.box(minx + i * w + 1, miny, minx + i * w + 4, miny + 4)
            spot = (minx + i * w + 2.5, miny + 2.5, 90.0)
        else:
            h = (maxy - miny) / n
            cx, cy, ln, wd, ang = (
                (minx + maxx) / 2,
                miny + (i + 0.5) * h,
                h - 3,
                maxx - minx - 8,
                90.0,
            )
            fore = shapely.box(minx, miny + i * h + 1, minx + 4, miny + i * h + 4)
            spot = (minx + 2.5, miny + i * h + 2.5, 0.0)
        if wd < 6 or ln < 6:
            continue
        bp.roofs.append(
            Roof(cx, cy, ln, wd, ang, pick_colour(rng, family), "gable", float(rng.uniform(8, 14)))
        )
        if rng.random() < 0.8:
            bp.surfaces.append((fore, SurfaceClass.PARKING))
            bp.driveways.append(spot)


def _parking_block(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    inner = _inset(b, 5.0)
    w, h = inner[2] - inner[0], inner[3] - inner[1]
    cx, cy = (inner[0] + inner[2]) / 2, (inner[1] + inner[3]) / 2
    if w >= h:
        parking_lot(bp, cx, cy, w, h, 0.0)
    else:
        parking_lot(bp, cx, cy, h, w, 90.0)
    border = _box(_inset(b, 0.5)).difference(_box(inner).buffer(0.5))
    scatter_trees(bp, rng, border, int((w + h) / 9), r_range=(1.6, 2.0))


def _park_block(bp: Blueprint, rng: np.random.Generator, b: Box, *, pond: bool) -> None:
    inner = _box(_inset(b, 1.0))
    minx, miny, maxx, maxy = _inset(b, 1.0)
    obstacles = []
    if pond:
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
    if pond:
        path_poly = path_poly.difference(obstacles[0].buffer(2.0))
    bp.surfaces.append((path_poly, SurfaceClass.BARE))
    obstacles.append(path_poly.buffer(0.5))
    free = inner.buffer(-1.0).difference(shapely.union_all(obstacles))
    area = (maxx - minx) * (maxy - miny)
    scatter_trees(bp, rng, free, int(area / 140), clump=0.6, r_range=(2.5, 6.0))


def _school_block(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """A school: an L-shaped building, a sports field inside a track, a staff car park."""
    minx, miny, maxx, maxy = _inset(b, 3.0)
    w, h = maxx - minx, maxy - miny
    colour = pick_colour(rng, "grey")
    bp.roofs.append(
        Roof(minx + w * 0.2, (miny + maxy) / 2, h * 0.9, w * 0.22, 90.0, colour, "flat", 12.0)
    )
    bp.roofs.append(
        Roof(minx + w * 0.42, maxy - h * 0.12, w * 0.3, h * 0.2, 0.0, colour, "flat", 12.0)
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
    bp.no_fly_polygon = shapely.box(*_inset(b, 1.0))


def _hospital_block(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """A hospital: a big flat roof with a helipad mark, a visitors' car park."""
    minx, miny, maxx, maxy = _inset(b, 3.0)
    w, h = maxx - minx, maxy - miny
    cx, cy = minx + w * 0.3, (miny + maxy) / 2
    bw, bh = w * 0.55, h * 0.8
    bp.roofs.append(Roof(cx, cy, bw, bh, 0.0, pick_colour(rng, "white"), "flat", 24.0))
    pad_r = min(bw, bh) * 0.18
    hx, hy = cx, cy
    bp.paint.append(Point(hx, hy).buffer(pad_r).exterior.buffer(0.4))
    s = pad_r * 0.5
    bp.paint.append(shapely.box(hx - s, hy - s, hx - s * 0.6, hy + s))
    bp.paint.append(shapely.box(hx + s * 0.6, hy - s, hx + s, hy + s))
    bp.paint.append(shapely.box(hx - s, hy - s * 0.15, hx + s, hy + s * 0.15))
    bp.helipad = (hx, hy, 35.0)
    lx0 = minx + w * 0.62
    parking_lot(bp, (lx0 + maxx) / 2, (miny + maxy) / 2, h - 4, maxx - lx0 - 2, 90.0)


def _bare_block(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """A construction site: bare soil with a site hut."""
    inner = _inset(b, 2.0)
    bp.surfaces.append((_box(inner), SurfaceClass.BARE))
    cx, cy = inner[0] + 8.0, inner[1] + 6.0
    bp.roofs.append(Roof(cx, cy, 10.0, 4.0, 0.0, pick_colour(rng, "white"), "flat", 3.0))


def _centre_dist(b: Box, w: float, h: float) -> float:
    return math.hypot((b[0] + b[2]) / 2 - w / 2, (b[1] + b[3]) / 2 - h / 2)


@LAYOUTS.register("grid")
def grid(rng: np.random.Generator, width_m: float, height_m: float) -> Blueprint:
    """Downtown: a street grid, rotated by up to 25 degrees, with varied blocks."""
    angle = float(rng.uniform(-25.0, 25.0))
    bp = Blueprint(width_m, height_m)
    # Draw the grid unrotated over the part of the plane that rotates onto the image.
    view = shapely.affinity.rotate(bp.bounds(), -angle, origin=(width_m / 2, height_m / 2))
    lo_x, lo_y, hi_x, hi_y = view.buffer(20.0).bounds
    xs = _street_positions(rng, lo_x, hi_x, (85.0, 125.0))
    ys = _street_positions(rng, lo_y, hi_y, (80.0, 115.0))
    wx, wy = _widths(rng, len(xs)), _widths(rng, len(ys))
    for x, w in zip(xs, wx, strict=True):
        bp.roads.append(Road(LineString([(x, lo_y), (x, hi_y)]), w, 4 if w >= 16 else 2))
    for y, w in zip(ys, wy, strict=True):
        bp.roads.append(Road(LineString([(lo_x, y), (hi_x, y)]), w, 4 if w >= 16 else 2))
    blocks: list[Box] = []
    for i in range(len(xs) - 1):
        for j in range(len(ys) - 1):
            blocks.append(
                (
                    xs[i] + wx[i] / 2,
                    ys[j] + wy[j] / 2,
                    xs[i + 1] - wx[i + 1] / 2,
                    ys[j + 1] - wy[j + 1] / 2,
                )
            )
    # The special blocks sit near the centre so the demo plan's no-fly zones fall inside its fence.
    order = sorted(range(len(blocks)), key=lambda k: _centre_dist(blocks[k], width_m, height_m))
    first, second = (order[0], order[1]) if rng.random() < 0.5 else (order[1], order[0])
    special = {first: "school", second: "hospital", order[2]: "pond", order[3]: "parking"}
    uses = ("perimeter", "parking", "park", "bare")
    shapely.prepare(view)
    for k, b in enumerate(blocks):
        if not view.intersects(_box(b)):
            continue
        use = special.get(k) or str(rng.choice(uses, p=[0.64, 0.13, 0.18, 0.05]))
        if use == "school":
            _school_block(bp, rng, b)
        elif use == "hospital":
            _hospital_block(bp, rng, b)
        elif use in ("pond", "park"):
            _park_block(bp, rng, b, pond=use == "pond" or rng.random() < 0.3)
        elif use == "parking":
            _parking_block(bp, rng, b)
        elif use == "bare":
            _bare_block(bp, rng, b)
        else:
            _perimeter_block(bp, rng, b)
    return rotate_blueprint(bp, angle)


__all__ = ["LAYOUTS", "LayoutFn", "blob", "grid", "rect"]
