"""The wilderness scene's vector layout: woods, fields, scrub, rocks, a lake, a stream, trails.

A trailhead car park on the southern edge is reached by an access road; trails run from it north
to a hut, east to the lake shore and west into the woods; a stream comes down from the north edge
into the lake. Woods, fields and scrub are the high, low and middle bands of a smooth random
field, so they form natural patches. Everything is in scene metres (origin south-west, y north).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from affine import Affine
from rasterio.features import shapes
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.base import BaseGeometry

from lmpath.demo.blueprint import Blueprint, Road, Roof, parking_lot, pick_colour, scatter_trees
from lmpath.demo.texture import noise
from lmpath.vocabulary import SurfaceClass

_CELL_M = 10.0  # resolution of the woods / fields / scrub field


@dataclass(frozen=True)
class Features:
    """The scene's named map features (scene metres); keys of :attr:`regions` are ISRID features."""

    trails: tuple[LineString, ...]
    stream: LineString
    road: LineString
    lake: Polygon
    car_park: Polygon
    hut: Polygon
    woods: BaseGeometry
    fields: BaseGeometry
    scrub: BaseGeometry
    rocks: BaseGeometry
    ipp_xy: tuple[float, float]

    def regions(self) -> dict[str, BaseGeometry]:
        """Where a find of each ISRID feature class can lie (see the wilderness module docstring)."""
        water_edge = self.lake.exterior.buffer(6.0)
        return {
            "linear": shapely.union_all([t.buffer(2.0) for t in self.trails]),
            "road": self.road.buffer(3.0),
            "drainage": self.stream.buffer(8.0).difference(self.lake),
            "structure": self.hut.buffer(12.0),
            "water": water_edge,
            "field": self.fields,
            "woodland": self.woods,
            "brush": self.scrub,
            "scrub": self.scrub,
            "rock": self.rocks,
        }


def _wiggle(
    rng: np.random.Generator, pts: list[tuple[float, float]], amp: float, step: float = 4.0
) -> LineString:
    """A line through ``pts`` with a smooth sideways meander of about ``amp`` metres."""
    base = LineString(pts)
    n = max(2, int(base.length / step))
    d = np.linspace(0.0, base.length, n)
    xy = np.array([base.interpolate(float(s)).coords[0] for s in d])
    tangent = np.gradient(xy, axis=0)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-9)
    lam, phase = float(rng.uniform(120, 220)), float(rng.uniform(0, 2 * math.pi))
    taper = np.sin(np.pi * d / base.length)  # the ends stay where they are
    off = amp * taper * np.sin(2 * math.pi * d / lam + phase)
    return LineString(xy + normal * off[:, None])


def _bands(rng: np.random.Generator, w: float, h: float) -> tuple[BaseGeometry, ...]:
    """(woods, scrub, fields): the top 45 %, next 20 % and the rest of a smooth random field."""
    shape = (math.ceil(h / _CELL_M), math.ceil(w / _CELL_M))
    field = noise(rng, shape, 18)
    hi, lo = np.quantile(field, [0.55, 0.35])
    band = np.where(field >= hi, 1, np.where(field >= lo, 2, 3)).astype(np.int32)
    t = Affine(_CELL_M, 0, 0, 0, -_CELL_M, shape[0] * _CELL_M)
    out: dict[int, list[BaseGeometry]] = {1: [], 2: [], 3: []}
    for geom, value in shapes(band, transform=t):
        out[int(value)].append(shapely.geometry.shape(geom))
    frame = shapely.box(0, 0, w, h)
    return tuple(shapely.union_all(out[k]).intersection(frame) for k in (1, 2, 3))


def wilderness(rng: np.random.Generator, w: float, h: float) -> tuple[Blueprint, Features]:
    """Draw the wilderness layout for a ``w`` x ``h`` m scene."""
    bp = Blueprint(w, h)
    px, py = w * float(rng.uniform(0.25, 0.4)), max(60.0, 0.1 * h)
    car_park = parking_lot(bp, px, py, 48.0, 32.0, 0.0)
    road = LineString([(px - 10.0, 0.0), (px - 10.0, py - 16.0)])
    bp.roads.append(Road(road, 6.0, lanes=1))
    lake_c = (w * float(rng.uniform(0.65, 0.8)), h * float(rng.uniform(0.3, 0.45)))
    ang = np.linspace(0, 2 * math.pi, 64, endpoint=False)
    rad = 1 + 0.12 * np.sin(3 * ang + float(rng.uniform(0, 6))) + 0.06 * np.sin(5 * ang)
    rx, ry = 0.11 * w, 0.09 * h
    lake = Polygon(np.column_stack([lake_c[0] + rx * rad * np.cos(ang),
                                    lake_c[1] + ry * rad * np.sin(ang)]))  # fmt: skip
    stream = _wiggle(rng, [(w * 0.5, h), (lake_c[0] - rx * 0.3, lake_c[1] + ry * 0.9)], 25.0)
    hut_xy = (w * float(rng.uniform(0.45, 0.6)), h * 0.8)
    hut_roof = Roof(hut_xy[0], hut_xy[1], 11.0, 7.0, float(rng.uniform(0, 180)),
                    pick_colour(rng, "brown"), "gable", 5.0)  # fmt: skip
    bp.roofs.append(hut_roof)
    start = (px, py + 16.0)
    trails = (
        _wiggle(rng, [start, (hut_xy[0] - 10.0, hut_xy[1] - 8.0)], 40.0),
        _wiggle(rng, [start, (lake_c[0] - rx * 1.05, lake_c[1] - ry * 0.3)], 30.0),
        _wiggle(rng, [start, (w * 0.06, h * 0.55)], 35.0),
        _wiggle(rng, [(lake_c[0] + rx * 1.05, lake_c[1]), (hut_xy[0] + 10.0, hut_xy[1] - 5.0)], 30.0),
    )  # fmt: skip
    woods, scrub, fields = _bands(rng, w, h)
    keep_clear = shapely.union_all(
        [lake.buffer(4.0), stream.buffer(5.0), car_park.buffer(6.0), road.buffer(6.0),
         hut_roof.footprint().buffer(10.0), *[t.buffer(3.0) for t in trails]]
    )  # fmt: skip
    woods, scrub, fields = (g.difference(keep_clear) for g in (woods, scrub, fields))
    rock_pts = [Point(*xy) for xy in rng.uniform((0.05 * w, 0.3 * h), (0.95 * w, 0.95 * h), (6, 2))]
    rocks = shapely.union_all([p.buffer(float(rng.uniform(10, 22)), quad_segs=4) for p in rock_pts])
    rocks = rocks.intersection(scrub.buffer(-2.0))
    woods, fields = woods.difference(rocks), fields.difference(rocks)
    scrub = scrub.difference(rocks)
    bp.surfaces += [(lake, SurfaceClass.WATER), (stream.buffer(2.5), SurfaceClass.WATER)]
    bp.surfaces += [(t.buffer(1.2), SurfaceClass.BARE) for t in trails]
    if not rocks.is_empty:
        bp.surfaces.append((rocks, SurfaceClass.BARE))
    scatter_trees(bp, rng, woods, int(woods.area / 60.0), r_range=(3.0, 5.5), clump=0.3)
    scatter_trees(bp, rng, scrub, int(scrub.area / 900.0), r_range=(1.5, 3.0), clump=0.5)
    feats = Features(
        trails=trails, stream=stream, road=road, lake=lake, car_park=car_park,
        hut=hut_roof.footprint(), woods=woods, fields=fields, scrub=scrub, rocks=rocks,
        ipp_xy=(px, py),
    )  # fmt: skip
    return bp, feats
