"""Burn a :class:`~lmpath.demo.blueprint.Blueprint` into a class raster and an overhead RGB image.

Everything is vectorised: polygons are burned with :func:`rasterio.features.rasterize`, colours come
from per-class lookup tables plus seeded noise fields. The sun stands in the south-south-west, so
shadows fall north-north-east and the south-facing slope of a gable roof is the lit one.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import shapely
from affine import Affine
from rasterio.features import rasterize
from scipy import ndimage
from shapely.geometry.base import BaseGeometry

from lmpath.demo.blueprint import Blueprint, rect
from lmpath.demo.texture import SHADOW_DIR, ground_details, noise, roof_details
from lmpath.vocabulary import SurfaceClass

#: Shadow length per metre of height (the direction is :data:`lmpath.demo.texture.SHADOW_DIR`).
SHADOW_PER_M = 0.6
#: Car body length and width in metres.
CAR_LENGTH_M, CAR_WIDTH_M = 4.5, 1.8

_C = SurfaceClass
# Per-class base colour, then the colour shift per unit of large-, mid- and fine-scale noise.
_BASE = np.zeros((8, 3), np.float32)
_LOW = np.zeros((8, 3), np.float32)
_MID = np.zeros((8, 3), np.float32)
_FINE = np.zeros((8, 3), np.float32)
for _cls, _base, _low, _mid, _fine in (
    (_C.ROAD, (80, 82, 86), (5, 5, 5), (3, 3, 3), (6, 6, 6)),
    (_C.PARKING, (122, 121, 118), (8, 8, 7), (4, 4, 4), (6, 6, 6)),
    (_C.BUILDING, (0, 0, 0), (4, 4, 4), (3, 3, 3), (4, 4, 4)),
    (_C.GRASS, (86, 124, 58), (11, 9, 3), (7, 9, 4), (8, 10, 6)),
    (_C.TREES, (0, 0, 0), (5, 7, 3), (10, 13, 8), (13, 16, 10)),
    (_C.WATER, (44, 84, 98), (4, 6, 5), (1, 1, 1), (1.5, 1.5, 1.5)),
    (_C.BARE, (178, 154, 114), (14, 12, 9), (8, 7, 5), (10, 9, 8)),
):
    _BASE[_cls], _LOW[_cls], _MID[_cls], _FINE[_cls] = _base, _low, _mid, _fine

_TREE_GREENS = np.array(
    [(44, 74, 38), (36, 64, 34), (56, 84, 44), (50, 70, 34), (40, 60, 40)], np.float32
)
_CAR_COLOURS = np.array(
    [(232, 232, 228), (28, 30, 34), (168, 170, 172), (110, 112, 116), (40, 70, 140),
     (160, 30, 30), (30, 70, 50), (200, 190, 160), (220, 180, 40)],
    np.float32,
)  # fmt: skip
_CAR_WEIGHTS = np.array([0.24, 0.16, 0.2, 0.12, 0.09, 0.09, 0.04, 0.04, 0.02])
_WINDOW = np.array((34, 40, 50), np.float32)
_PAINT = np.array((228, 228, 222), np.float32)
_PAD = np.array((78, 84, 80), np.float32)


def _mappings(geoms: np.ndarray) -> list[dict[str, object]]:
    """GeoJSON-like dicts of ``geoms`` for rasterio, built from coordinate arrays in bulk.

    Rasterio walking ``__geo_interface__`` costs more than the burning; line strings and polygons
    without holes (nearly all shapes here) are converted with one vectorised call, the rest via
    shapely's GeoJSON writer.
    """
    out: list[dict[str, object] | None] = [None] * len(geoms)
    kind = np.asarray(shapely.get_type_id(geoms))
    simple_poly = (kind == 3) & (np.asarray(shapely.get_num_interior_rings(geoms)) == 0)
    rings = np.empty(len(geoms), dtype=object)
    rings[simple_poly] = shapely.get_exterior_ring(geoms[simple_poly])
    for mask, name, part in ((kind == 1, "LineString", geoms), (simple_poly, "Polygon", rings)):
        idx = np.flatnonzero(mask)
        if not len(idx):
            continue
        coords, owner = shapely.get_coordinates(part[idx], return_index=True)
        splits = np.flatnonzero(np.diff(owner)) + 1
        for i, xy in zip(idx, np.split(coords, splits), strict=True):
            c = xy.tolist()
            out[i] = {"type": name, "coordinates": c if name == "LineString" else [c]}
    rest = [i for i, m in enumerate(out) if m is None]
    if rest:
        texts = shapely.to_geojson(geoms[rest])
        decoded = json.loads("[" + ",".join(texts.tolist()) + "]")
        for j, m in zip(rest, decoded, strict=True):
            out[j] = m
    return [m for m in out if m is not None]


@dataclass(frozen=True)
class Grid:
    """The pixel grid in town metres: ``transform`` maps (col, row) to town (x, y)."""

    height: int
    width: int
    gsd: float
    transform: Affine

    @classmethod
    def for_blueprint(cls, bp: Blueprint, gsd: float) -> Grid:
        """The grid covering ``bp`` at ``gsd`` metres per pixel, north up."""
        w, h = round(bp.width_m / gsd), round(bp.height_m / gsd)
        return cls(h, w, gsd, Affine(gsd, 0.0, 0.0, 0.0, -gsd, h * gsd))

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols)."""
        return self.height, self.width

    def burn(
        self, shapes: list[tuple[BaseGeometry, int]], *, all_touched: bool = False
    ) -> np.ndarray:
        """Burn (geometry, value) pairs in order (later wins) into an int32 raster, 0 elsewhere."""
        shapes = [(g, v) for g, v in shapes if not g.is_empty]
        if not shapes:
            return np.zeros(self.shape, np.int32)
        geoms = _mappings(np.array([g for g, _ in shapes], dtype=object))
        pairs = [(g, v) for g, (_, v) in zip(geoms, shapes, strict=True)]
        return rasterize(
            pairs, self.shape, transform=self.transform, dtype="int32", all_touched=all_touched
        )

    def centres(self, rows: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Town (x, y) of the given pixel centres."""
        return (cols + 0.5) * self.gsd, self.height * self.gsd - (rows + 0.5) * self.gsd


def burn_classes(bp: Blueprint, grid: Grid) -> np.ndarray:
    """The (H, W) uint8 class raster: GRASS base, surfaces, roads, roofs, then tree crowns."""
    shapes: list[tuple[BaseGeometry, int]] = [(g, int(c)) for g, c in bp.surfaces]
    shapes += [(r.polygon(), int(_C.ROAD)) for r in bp.roads]
    shapes += [(r.footprint(), int(_C.BUILDING)) for r in bp.roofs]
    shapes += [(d, int(_C.TREES)) for d in _crowns(bp)]
    classes = grid.burn(shapes)
    classes[classes == 0] = int(_C.GRASS)
    return classes.astype(np.uint8)


def _crowns(bp: Blueprint) -> list[BaseGeometry]:
    t = bp.tree_array()
    return list(shapely.buffer(shapely.points(t[:, 0], t[:, 1]), t[:, 2], quad_segs=6))


def car_polygons(
    xy: np.ndarray, heading_deg: np.ndarray
) -> tuple[list[BaseGeometry], list[BaseGeometry]]:
    """Car bodies and their glass (windscreen and rear window) as polygons, one car per row of ``xy``."""
    bodies, glass = [], []
    for (x, y), h in zip(xy, heading_deg, strict=True):
        a = math.radians(float(h))
        ux, uy = math.cos(a), math.sin(a)
        bodies.append(rect(x, y, CAR_LENGTH_M, CAR_WIDTH_M, h))
        glass.append(rect(x + 0.75 * ux, y + 0.75 * uy, 0.75, CAR_WIDTH_M - 0.3, h))
        glass.append(rect(x - 1.35 * ux, y - 1.35 * uy, 0.45, CAR_WIDTH_M - 0.35, h))
    return bodies, glass


def render_image(
    bp: Blueprint,
    grid: Grid,
    classes: np.ndarray,
    cars_xy: np.ndarray,
    cars_heading: np.ndarray,
    rng: np.random.Generator,
    *,
    draw_cars: bool = True,
) -> np.ndarray:
    """The (H, W, 3) uint8 overhead image of ``bp`` with the given cars (town metres, degrees).

    ``draw_cars=False`` leaves the cars and their shadows out but draws the same random numbers,
    so the same ``rng`` state gives the same image everywhere but within a pixel or two of a car
    body or its shadow (the town's exact "context" image).
    """
    shape = grid.shape
    img = _BASE[classes].copy()
    for table, field in ((_LOW, noise(rng, shape, 40)), (_MID, noise(rng, shape, 5))):
        img += table[classes] * field[:, :, None]
    img += _FINE[classes] * rng.standard_normal(shape, dtype=np.float32)[:, :, None]
    ground_details(bp, grid, img, classes, rng)
    building = _paint_roofs(bp, grid, img, rng)
    trees = _paint_trees(bp, grid, img, rng)
    _paint_markings(bp, grid, img, classes)
    car_mask = _paint_cars(grid, img, cars_xy, cars_heading, rng, draw_cars)
    shown = slice(None) if draw_cars else slice(0)
    _paint_shadows(bp, grid, img, building | trees, car_mask, cars_xy[shown], cars_heading[shown])
    for c in range(3):  # slight optical blur, then sensor noise
        img[:, :, c] = ndimage.gaussian_filter(img[:, :, c], 0.55)
    img += rng.normal(0.0, 1.6, img.shape).astype(np.float32)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def _sun_shade(nx: np.ndarray, ny: np.ndarray) -> np.ndarray:
    """Brightness factor of a surface leaning towards (nx, ny): > 1 facing the sun."""
    return 1.0 - 0.22 * (nx * SHADOW_DIR[0] + ny * SHADOW_DIR[1])


def _paint_roofs(
    bp: Blueprint, grid: Grid, img: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    n = len(bp.roofs)
    if n == 0:
        return np.zeros(grid.shape, bool)
    colours = np.array([r.colour for r in bp.roofs], np.float32)
    shade = np.ones(2 * n + 1, np.float32)
    halves: list[tuple[BaseGeometry, int]] = []
    for i, r in enumerate(bp.roofs):
        if r.kind == "gable":
            a = math.radians(r.angle_deg)
            nx, ny = -math.sin(a), math.cos(a)
            left, right = r.halves()
            halves += [(left, 2 * i + 1), (right, 2 * i + 2)]
            shade[2 * i + 1] = float(_sun_shade(np.array(nx), np.array(ny)))
            shade[2 * i + 2] = float(_sun_shade(np.array(-nx), np.array(-ny)))
    roof_id = grid.burn([(r.footprint(), i + 1) for i, r in enumerate(bp.roofs)])
    half_id = grid.burn(halves)
    mask = roof_id > 0
    rows, cols = np.nonzero(mask)
    ids = roof_id[rows, cols] - 1
    factor = shade[half_id[rows, cols]]
    rounds = np.array([r.kind == "round" for r in bp.roofs])
    if rounds.any():
        x, y = grid.centres(rows, cols)
        cx = np.array([r.cx for r in bp.roofs])[ids]
        cy = np.array([r.cy for r in bp.roofs])[ids]
        rad = np.array([r.length / 2 for r in bp.roofs])[ids]
        dx, dy = (x - cx) / rad, (y - cy) / rad
        factor = np.where(
            rounds[ids], _sun_shade(dx, dy) * (1.0 - 0.12 * (dx * dx + dy * dy)), factor
        )
    tint = rng.uniform(0.97, 1.03, (n, 1)).astype(np.float32)
    img[rows, cols] += (colours * tint)[ids] * factor[:, None]
    edges = grid.burn(
        [(r.footprint().exterior, 1) for r in bp.roofs if r.kind == "flat"], all_touched=True
    )
    edge = (edges > 0) & mask
    img[edge] *= 0.86
    roof_details(bp, grid, img, rng)
    return mask


def _paint_trees(
    bp: Blueprint, grid: Grid, img: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    t = bp.tree_array()
    if len(t) == 0:
        return np.zeros(grid.shape, bool)
    tree_id = grid.burn([(d, i + 1) for i, d in enumerate(_crowns(bp))])
    rows, cols = np.nonzero(tree_id)
    ids = tree_id[rows, cols] - 1
    x, y = grid.centres(rows, cols)
    dx, dy = (x - t[ids, 0]) / t[ids, 2], (y - t[ids, 1]) / t[ids, 2]
    factor = _sun_shade(dx, dy) * (1.0 - 0.3 * (dx * dx + dy * dy)) * 1.15
    green = _TREE_GREENS[rng.integers(0, len(_TREE_GREENS), len(t))] * rng.uniform(
        0.9, 1.1, (len(t), 1)
    )
    img[rows, cols] += green[ids].astype(np.float32) * factor[:, None].astype(np.float32)
    return tree_id > 0


def near_other_roads(bp: Blueprint, i: int, geoms: np.ndarray, distance: float) -> np.ndarray:
    """(k,) True where ``geoms`` come within ``distance`` of any street but street ``i``."""
    tree = shapely.STRtree([r.polygon() for r in bp.roads])
    g_idx, r_idx = tree.query(geoms, predicate="dwithin", distance=distance)
    hit = np.zeros(len(geoms), bool)
    hit[g_idx[r_idx != i]] = True
    return hit


def _lane_marks(bp: Blueprint) -> list[BaseGeometry]:
    """Dashed centre lines (and lane lines on avenues), kept clear of junctions."""
    marks: list[BaseGeometry] = []
    for i, road in enumerate(bp.roads):
        if road.lanes < 2 or road.centre.length < 6:
            continue
        offsets = [0.0] if road.lanes < 4 else [-road.width / 4, road.width / 4]
        for off in offsets:
            line = road.centre.offset_curve(off) if off else road.centre
            d = np.arange(1.0, line.length - 3.0, 9.0)
            a = shapely.get_coordinates(shapely.line_interpolate_point(line, d))
            b = shapely.get_coordinates(shapely.line_interpolate_point(line, d + 3.0))
            dashes = shapely.linestrings(np.stack([a, b], axis=1))
            marks.extend(dashes[~near_other_roads(bp, i, dashes, 5.0)])
        if road.lanes >= 4:  # solid centre line on avenues, in 3 m pieces so junctions stay clear
            d = np.arange(0.0, road.centre.length - 3.0, 3.0)
            a = shapely.get_coordinates(shapely.line_interpolate_point(road.centre, d))
            b = shapely.get_coordinates(shapely.line_interpolate_point(road.centre, d + 3.0))
            pieces = shapely.linestrings(np.stack([a, b], axis=1))
            marks.extend(pieces[~near_other_roads(bp, i, pieces, 2.0)])
    return marks


def _paint_markings(bp: Blueprint, grid: Grid, img: np.ndarray, classes: np.ndarray) -> None:
    if bp.pads:
        pad = grid.burn([(g, 1) for g in bp.pads]) > 0
        img[pad] = img[pad] * 0.2 + _PAD * 0.8
    shapes = [(g, 1) for g in bp.paint + _lane_marks(bp)]
    paint = grid.burn(shapes, all_touched=True) > 0
    paint &= (classes != _C.TREES) & (classes != _C.WATER)
    img[paint] = img[paint] * 0.3 + _PAINT * 0.7


def _paint_cars(
    grid: Grid,
    img: np.ndarray,
    xy: np.ndarray,
    heading: np.ndarray,
    rng: np.random.Generator,
    draw: bool = True,
) -> np.ndarray:
    if len(xy) == 0:
        return np.zeros(grid.shape, bool)
    colours = _CAR_COLOURS[rng.choice(len(_CAR_COLOURS), len(xy), p=_CAR_WEIGHTS)]
    colours *= rng.uniform(0.92, 1.06, (len(xy), 1)).astype(np.float32)
    if not draw:  # the same draws, nothing painted
        return np.zeros(grid.shape, bool)
    bodies, glass = car_polygons(xy, heading)
    body_id = grid.burn([(b, i + 1) for i, b in enumerate(bodies)])
    glass_id = grid.burn([(g, 1) for g in glass])
    mask = body_id > 0
    img[mask] = colours[body_id[mask] - 1]
    win = mask & (glass_id > 0)
    img[win] = _WINDOW * 0.85 + img[win] * 0.15
    return mask


def _paint_shadows(
    bp: Blueprint,
    grid: Grid,
    img: np.ndarray,
    raised: np.ndarray,
    car_mask: np.ndarray,
    cars_xy: np.ndarray,
    cars_heading: np.ndarray,
) -> None:
    """Darken the ground beside buildings, trees and cars on their shadow side."""
    sx, sy = SHADOW_DIR
    casts: list[BaseGeometry] = []
    if bp.roofs:
        fps = np.array([r.footprint() for r in bp.roofs], dtype=object)
        d = np.array([r.height_m * SHADOW_PER_M for r in bp.roofs])
        coords, idx = shapely.get_coordinates(fps, return_index=True)
        moved = shapely.set_coordinates(fps.copy(), coords + np.column_stack([sx * d, sy * d])[idx])
        casts += list(shapely.convex_hull(shapely.union(fps, moved)))
    t = bp.tree_array()
    if len(t):
        d = 1.4 * t[:, 2]
        casts += list(
            shapely.buffer(shapely.points(t[:, 0] + sx * d, t[:, 1] + sy * d), t[:, 2], quad_segs=6)
        )
    shadow = grid.burn([(g, 1) for g in casts]) > 0
    shadow &= ~raised
    if len(cars_xy):
        moved_xy = np.asarray(cars_xy) + 0.6 * np.array(SHADOW_DIR)
        bodies, _ = car_polygons(moved_xy, cars_heading)
        shadow |= (grid.burn([(b, 1) for b in bodies]) > 0) & ~car_mask & ~raised
    img[shadow] *= np.array((0.5, 0.53, 0.6), np.float32)
