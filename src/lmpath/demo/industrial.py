"""The ``industrial`` layout: an industrial park on a wide, rotated street grid.

Blocks split into plots: sheds with big flat roofs, a truck yard with loading bays in front and a staff
car park at one end; storage yards with container rows; tank farms; building sites; a retention pond.
The central plots hold a plant (the plan's no-fly polygon) and a company helipad on the ground (the
plan's no-fly circle).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import shapely
from shapely.geometry import Point

from lmpath.demo.blueprint import (
    Blueprint,
    Roof,
    parking_lot,
    pick_colour,
    rotate_blueprint,
    scatter_trees,
)
from lmpath.demo.grid import street_grid
from lmpath.demo.sites import Box, bare_block, box, inset, park_block, parking_block
from lmpath.vocabulary import SurfaceClass

_CONTAINER_COLOURS = ((150, 50, 40), (40, 70, 130), (50, 110, 70), (200, 120, 40), (120, 120, 120))


def _widths(rng: np.random.Generator, n: int) -> list[float]:
    main = int(rng.integers(0, 2))
    return [20.0 if i % 2 == main else float(rng.choice([14.0, 15.0, 16.0])) for i in range(n)]


def _plots(rng: np.random.Generator, b: Box) -> list[Box]:
    """Split a block across its long side into plots at least 55 m long."""
    minx, miny, maxx, maxy = b
    along_x = (maxx - minx) >= (maxy - miny)
    length = (maxx - minx) if along_x else (maxy - miny)
    n = max(1, min(3, int(length // 55.0)))
    n = int(rng.integers(1, n + 1))
    cuts = (np.arange(1, n) + rng.uniform(-0.2, 0.2, n - 1)) / n  # plots of similar length
    edges = [0.0, *(cuts * length).tolist(), length]
    out: list[Box] = []
    for a, z in itertools.pairwise(edges):
        a, z = a + (1.5 if a else 0.0), z - (1.5 if z < length else 0.0)
        out.append(
            (minx + a, miny, minx + z, maxy) if along_x else (minx, miny + a, maxx, miny + z)
        )
    return out


def _shed_plot(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """A shed: truck yard with loading bays along its south face, staff car park at one end."""
    minx, miny, maxx, maxy = inset(b, 4.0)
    w, h = maxx - minx, maxy - miny
    if w < 50 or h < 50:
        parking_block(bp, rng, b)
        return
    lot_len = min(40.0, w * 0.3)
    left = rng.random() < 0.5
    sx0, sx1 = (minx + lot_len + 3, maxx) if left else (minx, maxx - lot_len - 3)
    yard_d = min(32.0, h * 0.35)
    shed_y0, shed_y1 = miny + yard_d, maxy - 3.0
    colour = pick_colour(rng, "white" if rng.random() < 0.65 else "grey")
    bp.roofs.append(
        Roof(
            (sx0 + sx1) / 2, (shed_y0 + shed_y1) / 2, sx1 - sx0, shed_y1 - shed_y0, 0.0, colour, "flat",
            float(rng.uniform(9.0, 14.0)),
        )
    )  # fmt: skip
    yard = shapely.box(sx0, miny, sx1, shed_y0)
    bp.surfaces.append((yard, SurfaceClass.PARKING))
    for x in np.arange(sx0 + 6.0, sx1 - 6.0, 4.5):  # loading bays: cars and vans nose to the dock
        bp.paint.append(shapely.LineString([(x - 2.25, shed_y0), (x - 2.25, shed_y0 - 9.0)]))
        bp.driveways.append((float(x), shed_y0 - 3.2, 90.0 if rng.random() < 0.5 else 270.0))
    lx0, lx1 = (minx, minx + lot_len) if left else (maxx - lot_len, maxx)
    parking_lot(bp, (lx0 + lx1) / 2, (miny + maxy) / 2, h - 2.0, lot_len, 90.0)


def _yard_plot(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """A storage yard: gravel with rows of shipping containers."""
    inner = inset(b, 4.0)
    bp.surfaces.append((box(inner), SurfaceClass.BARE))
    minx, miny, maxx, maxy = inset(inner, 6.0)
    for y in np.arange(miny + 2.0, maxy - 2.0, 9.0):
        for x in np.arange(minx + 7.0, maxx - 7.0, 13.0):
            if rng.random() < 0.3:
                continue
            c = _CONTAINER_COLOURS[int(rng.integers(0, len(_CONTAINER_COLOURS)))]
            for k in range(int(rng.integers(1, 3))):
                bp.roofs.append(Roof(float(x), float(y + k * 2.5), 12.0, 2.4, 0.0, c, "flat", 2.6))


def _tank_plot(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """A tank farm: round white tanks on gravel."""
    inner = inset(b, 5.0)
    bp.surfaces.append((box(inner), SurfaceClass.BARE))
    minx, miny, maxx, maxy = inset(inner, 4.0)
    r = float(rng.uniform(8.0, 13.0))
    centres = [
        (float(x), float(y))
        for y in np.arange(miny + r, maxy - r, 2 * r + 9.0)
        for x in np.arange(minx + r, maxx - r, 2 * r + 9.0)
    ]
    for x, y in centres[:9]:
        colour = pick_colour(rng, "white")
        bp.roofs.append(Roof(x, y, 2 * r, 2 * r, 0.0, colour, "round", float(rng.uniform(8, 14))))


def _plant_plot(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """A plant: a tank farm beside a hall; the plan keeps drones off it."""
    minx, miny, maxx, maxy = b
    mid = (minx + maxx) / 2
    _tank_plot(bp, rng, (minx, miny, mid, maxy))
    hall = inset((mid, miny, maxx, maxy), 8.0)
    bp.roofs.append(
        Roof(
            (hall[0] + hall[2]) / 2, (hall[1] + hall[3]) / 2, hall[2] - hall[0], hall[3] - hall[1], 0.0,
            pick_colour(rng, "grey"), "flat", 16.0,
        )
    )  # fmt: skip
    bp.no_fly_polygon = box(inset(b, 2.0))


def _helipad_plot(bp: Blueprint, rng: np.random.Generator, b: Box) -> None:
    """Company headquarters: an office block, a car park and a helipad on the lawn."""
    minx, miny, maxx, maxy = inset(b, 4.0)
    w, h = maxx - minx, maxy - miny
    bp.roofs.append(
        Roof(
            minx + w * 0.2,
            (miny + maxy) / 2,
            w * 0.3,
            h * 0.5,
            0.0,
            pick_colour(rng, "grey"),
            "flat",
            18.0,
        )
    )
    parking_lot(bp, minx + w * 0.2, miny + h * 0.12, w * 0.36, h * 0.22, 0.0)
    hx, hy = minx + w * 0.68, (miny + maxy) / 2
    pad = min(w, h) * 0.15
    bp.surfaces.append((shapely.box(hx - pad, hy - pad, hx + pad, hy + pad), SurfaceClass.PARKING))
    bp.paint.append(Point(hx, hy).buffer(pad * 0.8).exterior.buffer(0.4))
    s = pad * 0.45
    bp.paint += [
        shapely.box(hx - s, hy - s, hx - s * 0.6, hy + s),
        shapely.box(hx + s * 0.6, hy - s, hx + s, hy + s),
        shapely.box(hx - s, hy - s * 0.15, hx + s, hy + s * 0.15),
    ]
    bp.helipad = (hx, hy, 40.0)


def industrial(rng: np.random.Generator, width_m: float, height_m: float) -> Blueprint:
    """An industrial park: sheds, yards, tanks, car parks, a plant and a helipad."""
    angle = float(rng.uniform(-20.0, 20.0))
    bp = Blueprint(width_m, height_m)
    blocks = street_grid(rng, bp, angle, ((150.0, 230.0), (130.0, 190.0)), _widths, 0.15)
    plots = [p for b in blocks for p in _plots(rng, b)]
    cx, cy = width_m / 2, height_m / 2
    plots.sort(key=lambda p: math.hypot((p[0] + p[2]) / 2 - cx, (p[1] + p[3]) / 2 - cy))
    special = {0: "plant", 1: "helipad", 2: "pond"}
    if rng.random() < 0.5:
        special = {0: "helipad", 1: "plant", 2: "pond"}
    uses = ("shed", "yard", "tanks", "bare", "parking")
    for k, p in enumerate(plots):
        use = special.get(k) or str(rng.choice(uses, p=[0.58, 0.14, 0.05, 0.08, 0.15]))
        if use == "plant":
            _plant_plot(bp, rng, p)
        elif use == "helipad":
            _helipad_plot(bp, rng, p)
        elif use == "pond":
            park_block(bp, rng, p, pond=True)
        elif use == "shed":
            _shed_plot(bp, rng, p)
        elif use == "yard":
            _yard_plot(bp, rng, p)
        elif use == "tanks":
            _tank_plot(bp, rng, p)
        elif use == "bare":
            bare_block(bp, rng, p)
        else:
            parking_block(bp, rng, p)
        verge = box(p).difference(box(inset(p, 3.5)))
        scatter_trees(bp, rng, verge, int((p[2] - p[0]) / 25), r_range=(1.5, 1.7))
    return rotate_blueprint(bp, angle)
