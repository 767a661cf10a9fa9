"""The ``grid`` layout: downtown blocks on a rotated street grid."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import LineString

from lmpath.demo.blueprint import (
    Blueprint,
    Road,
    Roof,
    RoofKind,
    parking_lot,
    pick_colour,
    rotate_blueprint,
    scatter_trees,
)
from lmpath.demo.sites import (
    Box,
    bare_block,
    box,
    hospital_block,
    inset,
    park_block,
    parking_block,
    school_block,
)
from lmpath.vocabulary import SurfaceClass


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


def _perimeter_block(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """Downtown perimeter block: building rows along all four sides, a courtyard inside."""
    inner = inset(b, 2.5)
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
        scatter_trees(bp, rng, box(court).buffer(-1.0), int(cw * ch / 250) + 1, clump=0.4)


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


def _centre_dist(b: Box, w: float, h: float) -> float:
    return math.hypot((b[0] + b[2]) / 2 - w / 2, (b[1] + b[3]) / 2 - h / 2)


def _zebra(bp: Blueprint, x0: float, x1: float, y: float, *, vertical: bool) -> None:
    """Stripes 0.6 m wide every 1.3 m across a street, 3 m long along it."""
    for u in np.arange(x0 + 1.0, x1 - 1.0, 1.3):
        stripe = (u, y - 1.5, u + 0.6, y + 1.5)
        if vertical:
            stripe = (stripe[1], stripe[0], stripe[3], stripe[2])
        bp.paint.append(shapely.box(*stripe))


def _crosswalks(
    bp: Blueprint,
    rng: np.random.Generator,
    xs: list[float],
    wx: list[float],
    ys: list[float],
    wy: list[float],
    chance: float,
) -> None:
    for x, w_x in zip(xs, wx, strict=True):
        for y, w_y in zip(ys, wy, strict=True):
            if rng.random() >= chance:
                continue
            for sgn in (-1.0, 1.0):  # across the north-south street, and across the east-west one
                _zebra(bp, x - w_x / 2, x + w_x / 2, y + sgn * (w_y / 2 + 2.5), vertical=False)
                _zebra(bp, y - w_y / 2, y + w_y / 2, x + sgn * (w_x / 2 + 2.5), vertical=True)


def street_grid(
    rng: np.random.Generator,
    bp: Blueprint,
    angle: float,
    steps: tuple[tuple[float, float], tuple[float, float]],
    widths: Callable[[np.random.Generator, int], list[float]],
    crosswalks: float = 0.0,
) -> list[Box]:
    """Add a street grid (to be rotated by ``angle`` later) and return its blocks, nearest the centre first.

    Only the part of the plane that rotates onto the image is drawn; blocks wholly outside it are left out.
    ``crosswalks`` is the chance that a junction gets zebra crossings.
    """
    w, h = bp.width_m, bp.height_m
    view = shapely.affinity.rotate(bp.bounds(), -angle, origin=(w / 2, h / 2))
    lo_x, lo_y, hi_x, hi_y = view.buffer(20.0).bounds
    xs = _street_positions(rng, lo_x, hi_x, steps[0])
    ys = _street_positions(rng, lo_y, hi_y, steps[1])
    wx, wy = widths(rng, len(xs)), widths(rng, len(ys))
    for x, wd in zip(xs, wx, strict=True):
        bp.roads.append(Road(LineString([(x, lo_y), (x, hi_y)]), wd, 4 if wd >= 16 else 2))
    for y, wd in zip(ys, wy, strict=True):
        bp.roads.append(Road(LineString([(lo_x, y), (hi_x, y)]), wd, 4 if wd >= 16 else 2))
    _crosswalks(bp, rng, xs, wx, ys, wy, crosswalks)
    blocks: list[Box] = []
    for i in range(len(xs) - 1):
        for j in range(len(ys) - 1):
            b = (
                xs[i] + wx[i] / 2,
                ys[j] + wy[j] / 2,
                xs[i + 1] - wx[i + 1] / 2,
                ys[j + 1] - wy[j + 1] / 2,
            )
            if view.intersects(box(b)):
                blocks.append(b)
    # Special sites go to the central blocks so the plan's no-fly zones fall inside its fence.
    return sorted(blocks, key=lambda b: _centre_dist(b, w, h))


def grid(rng: np.random.Generator, width_m: float, height_m: float) -> Blueprint:
    """Downtown: a street grid, rotated by up to 25 degrees, with varied blocks."""
    angle = float(rng.uniform(-25.0, 25.0))
    bp = Blueprint(width_m, height_m)
    blocks = street_grid(rng, bp, angle, ((85.0, 125.0), (80.0, 115.0)), _widths, 0.6)
    first, second = (0, 1) if rng.random() < 0.5 else (1, 0)
    special = {first: "school", second: "hospital", 2: "pond", 3: "parking"}
    uses = ("perimeter", "parking", "park", "bare")
    for k, b in enumerate(blocks):
        use = special.get(k) or str(rng.choice(uses, p=[0.64, 0.13, 0.18, 0.05]))
        if use == "school":
            school_block(bp, rng, b)
        elif use == "hospital":
            hospital_block(bp, rng, b)
        elif use in ("pond", "park"):
            park_block(bp, rng, b, pond=use == "pond" or rng.random() < 0.3)
        elif use == "parking":
            parking_block(bp, rng, b)
        elif use == "bare":
            bare_block(bp, rng, b)
        else:
            _perimeter_block(bp, rng, b)
    return rotate_blueprint(bp, angle)
