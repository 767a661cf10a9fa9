"""Surface details layered over the per-class colours: pools, lot tints, stains, dry lawn, roof kit.

They make the classes less uniform (a dark asphalt lot beside a light concrete one, dry patches in
a lawn, solar panels on roofs) so that telling them apart takes more than one colour threshold.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import shapely
from scipy import ndimage

from lmpath.demo.blueprint import Blueprint, rect
from lmpath.vocabulary import SurfaceClass

if TYPE_CHECKING:
    from lmpath.demo.render import Grid

#: Direction shadows fall (unit vector, town metres, y north): the sun stands in the south-south-west.
SHADOW_DIR = (math.sin(math.radians(20.0)), math.cos(math.radians(20.0)))
_POOL = np.array((64, 168, 186), np.float32)
_DRY = np.array((152, 142, 88), np.float32)
_PANEL = np.array((38, 48, 74), np.float32)


def noise(rng: np.random.Generator, shape: tuple[int, int], scale_px: int) -> np.ndarray:
    """Smooth noise with unit standard deviation and features about ``scale_px`` pixels wide."""
    h, w = shape
    half = max(1, scale_px // 2)  # cubic zoom to half resolution, then a cheap bilinear doubling
    small = rng.standard_normal((h // scale_px + 3, w // scale_px + 3)).astype(np.float32)
    mid = ndimage.zoom(small, half, order=3, prefilter=False)
    big = ndimage.zoom(mid, scale_px / half, order=1)[:h, :w]
    return ((big - big.mean()) / max(float(big.std()), 1e-6)).astype(np.float32)


def ground_details(
    bp: Blueprint, grid: Grid, img: np.ndarray, classes: np.ndarray, rng: np.random.Generator
) -> None:
    """Pools, a brightness per car park (asphalt to concrete), oil stains in stalls, dry lawn patches."""
    if bp.pools:
        pool = grid.burn([(g, 1) for g in bp.pools]) > 0
        img[pool] = img[pool] * 0.3 + _POOL * 0.7
    lots = [g for g, c in bp.surfaces if c == SurfaceClass.PARKING]
    if lots:
        lot_id = grid.burn([(g, i + 1) for i, g in enumerate(lots)])
        tint = np.concatenate([[1.0], rng.uniform(0.8, 1.12, len(lots))]).astype(np.float32)
        paved = classes == SurfaceClass.PARKING
        img[paved] *= tint[lot_id[paved]][:, None]
    stalls = np.asarray(bp.stalls, np.float64).reshape(-1, 3)
    pick = stalls[rng.random(len(stalls)) < 0.45]
    if len(pick):
        discs = shapely.buffer(shapely.points(pick[:, :2]), rng.uniform(0.4, 0.8, len(pick)))
        stain = grid.burn([(g, 1) for g in discs]) > 0
        img[stain] *= 0.86
    _road_patches(bp, grid, img, classes, rng)
    dry = np.clip((noise(rng, grid.shape, 60) - 0.9) / 0.9, 0.0, 0.6)
    dry[classes != SurfaceClass.GRASS] = 0.0
    img += (_DRY - img) * dry[:, :, None]


def _road_patches(
    bp: Blueprint, grid: Grid, img: np.ndarray, classes: np.ndarray, rng: np.random.Generator
) -> None:
    """Repaired asphalt: darker or lighter strips along the streets, one per 60 m or so."""
    patches: list[tuple[shapely.Geometry, int]] = []
    for road in bp.roads:
        line = road.centre
        k = int(line.length / 60.0)
        if k == 0:
            continue
        d = rng.uniform(0.0, line.length, k)
        a = shapely.get_coordinates(shapely.line_interpolate_point(line, d))
        b = shapely.get_coordinates(
            shapely.line_interpolate_point(line, np.minimum(d + 1.0, line.length))
        )
        off = rng.uniform(-0.25, 0.25, k) * road.width
        for (ax, ay), (bx, by), o, shade in zip(a, b, off, rng.integers(1, 3, k), strict=True):
            ang = math.atan2(by - ay, bx - ax)
            cx, cy = ax - math.sin(ang) * o, ay + math.cos(ang) * o
            size = float(rng.uniform(4.0, 14.0)), float(rng.uniform(0.25, 0.5)) * road.width
            patches.append((rect(cx, cy, size[0], size[1], math.degrees(ang)), int(shade)))
    if not patches:
        return
    burned = grid.burn(patches)
    burned[classes != SurfaceClass.ROAD] = 0
    img[burned == 1] *= 0.84
    img[burned == 2] *= 1.1


def roof_details(bp: Blueprint, grid: Grid, img: np.ndarray, rng: np.random.Generator) -> None:
    """Air-handling units on big flat roofs, solar panels on some sunny slopes and flat roofs."""
    boxes: list[tuple[shapely.Geometry, int]] = []
    panels: list[tuple[shapely.Geometry, int]] = []
    for r in bp.roofs:
        a = math.radians(r.angle_deg)
        cos_a, sin_a = math.cos(a), math.sin(a)
        if r.kind == "gable" and rng.random() < 0.15:
            # The slope facing the sun: the side whose normal points away from the shadows.
            side = -1.0 if (-sin_a * SHADOW_DIR[0] + cos_a * SHADOW_DIR[1]) > 0 else 1.0
            px = r.cx - sin_a * side * r.width / 4
            py = r.cy + cos_a * side * r.width / 4
            panels.append((rect(px, py, r.length * 0.6, r.width * 0.3, r.angle_deg), 1))
        if r.kind != "flat" or r.length * r.width < 500:
            continue
        k = int(r.length * r.width / 400)
        uv = rng.uniform(-0.38, 0.38, (k, 2)) * (r.length, r.width)
        for du, dv in uv:
            x, y = r.cx + du * cos_a - dv * sin_a, r.cy + du * sin_a + dv * cos_a
            s = float(rng.uniform(1.5, 3.5))
            boxes.append((rect(x, y, s, s * 0.8, r.angle_deg), 1))
            boxes.append((rect(x + SHADOW_DIR[0], y + SHADOW_DIR[1], s, s * 0.8, r.angle_deg), 2))
        on_helipad = bp.helipad is not None and r.footprint().contains(
            shapely.Point(bp.helipad[:2])
        )
        if rng.random() < 0.25 and not on_helipad:  # rows of panels across part of the roof
            for v in np.arange(-0.3, 0.31, 0.15) * r.width:
                x, y = r.cx - v * sin_a, r.cy + v * cos_a
                panels.append((rect(x, y, r.length * 0.5, 2.0, r.angle_deg), 1))
    burned = grid.burn(boxes[1::2] + boxes[0::2])
    img[burned == 2] *= 0.7
    img[burned == 1] = img[burned == 1] * 0.3 + 150.0
    if panels:
        mask = grid.burn(panels) > 0
        img[mask] = img[mask] * 0.15 + _PANEL * 0.85
