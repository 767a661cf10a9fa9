"""The vector description of a synthetic town, in town metres (origin at the image's south-west corner).

A layout (see :mod:`lmpath.demo.layouts`) fills a :class:`Blueprint` with ground surfaces, roads,
roofs, tree crowns, paint and the spots where cars may stand; :mod:`lmpath.demo.render` burns it into
the class raster and the RGB image. Helpers here build the recurring parts (parking lots with stalls,
rotated rectangles, tree scatters) so every layout draws them alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.base import BaseGeometry

from lmpath.vocabulary import SurfaceClass

RoofKind = Literal["gable", "flat", "round"]

#: Roof colours seen from above (RGB): terracotta, greys, browns, white/light flat industrial roofs.
ROOF_COLOURS: dict[str, tuple[tuple[int, int, int], ...]] = {
    "terracotta": ((172, 86, 62), (160, 74, 54), (186, 104, 76), (150, 90, 70)),
    "grey": ((118, 118, 124), (96, 98, 106), (136, 134, 132), (84, 88, 96)),
    "brown": ((112, 82, 64), (98, 72, 58), (126, 96, 74)),
    "white": ((214, 214, 208), (200, 202, 200), (226, 224, 216), (188, 190, 186)),
}


def rect(cx: float, cy: float, length: float, width: float, angle_deg: float) -> Polygon:
    """A rectangle centred on (cx, cy), ``length`` along ``angle_deg`` (counter-clockwise from east).

    Examples
    --------
    >>> round(rect(0, 0, 4, 2, 30).area, 6)
    8.0
    """
    a = math.radians(angle_deg)
    ux, uy = math.cos(a) * length / 2, math.sin(a) * length / 2
    vx, vy = -math.sin(a) * width / 2, math.cos(a) * width / 2
    return Polygon(
        [
            (cx + ux + vx, cy + uy + vy),
            (cx - ux + vx, cy - uy + vy),
            (cx - ux - vx, cy - uy - vy),
            (cx + ux - vx, cy + uy - vy),
        ]
    )


@dataclass(frozen=True)
class Roof:
    """One building seen from above: a rotated rectangle (or a disc for ``round`` tanks).

    ``angle_deg`` is the direction of the long axis (the ridge of a gable roof).
    """

    cx: float
    cy: float
    length: float
    width: float
    angle_deg: float
    colour: tuple[int, int, int]
    kind: RoofKind = "gable"
    height_m: float = 8.0

    def footprint(self) -> Polygon:
        """The building's outline."""
        if self.kind == "round":
            return Point(self.cx, self.cy).buffer(self.length / 2, quad_segs=12)
        return rect(self.cx, self.cy, self.length, self.width, self.angle_deg)

    def halves(self) -> tuple[Polygon, Polygon]:
        """The two slopes of a gable roof: (left of the ridge, right of the ridge)."""
        a = math.radians(self.angle_deg)
        nx, ny = -math.sin(a) * self.width / 4, math.cos(a) * self.width / 4
        return (
            rect(self.cx + nx, self.cy + ny, self.length, self.width / 2, self.angle_deg),
            rect(self.cx - nx, self.cy - ny, self.length, self.width / 2, self.angle_deg),
        )


@dataclass(frozen=True)
class Road:
    """A street: its centre line and its paved width in metres; ``lanes`` > 1 gets a dashed centre line."""

    centre: LineString
    width: float
    lanes: int = 2

    def polygon(self) -> BaseGeometry:
        """The paved area."""
        return self.centre.buffer(self.width / 2, cap_style="flat", join_style="round")


@dataclass
class Blueprint:
    """Everything a layout draws, in town metres; filled by the layout, read by the renderer.

    Attributes
    ----------
    width_m, height_m
        Extent of the town (the image), origin at the south-west corner, y north.
    surfaces
        (geometry, class) burned in order over a GRASS base: water, bare ground, parking lots,
        driveways. Roads, roofs and tree crowns are burned after them, in that order.
    roads, roofs
        Streets and buildings.
    trees
        (k, 3) crown centre x, y and radius in metres.
    paint
        White paint: stall lines, lane markings, sports-field lines, the helipad mark.
    stalls, driveways
        (k, 3) car spots x, y, heading (degrees ccw from east) in parking stalls and on driveways.
    no_fly_polygon
        A sensitive site (a school's grounds, a plant) the demo plan makes a no-fly polygon.
    helipad
        (x, y, radius) of a helipad the demo plan makes a no-fly circle.
    pools
        Garden pools: WATER in the class raster (listed in ``surfaces`` too), turquoise in the image.
    pads
        Dark paint under white marks (a helipad's square on a light roof); the class is unchanged.
    """

    width_m: float
    height_m: float
    surfaces: list[tuple[BaseGeometry, SurfaceClass]] = field(default_factory=list)
    roads: list[Road] = field(default_factory=list)
    roofs: list[Roof] = field(default_factory=list)
    trees: list[tuple[float, float, float]] = field(default_factory=list)
    paint: list[BaseGeometry] = field(default_factory=list)
    stalls: list[tuple[float, float, float]] = field(default_factory=list)
    driveways: list[tuple[float, float, float]] = field(default_factory=list)
    no_fly_polygon: Polygon | None = None
    helipad: tuple[float, float, float] | None = None
    pools: list[BaseGeometry] = field(default_factory=list)
    pads: list[BaseGeometry] = field(default_factory=list)

    def bounds(self) -> Polygon:
        """The image extent as a polygon."""
        return shapely.box(0.0, 0.0, self.width_m, self.height_m)

    def road_union(self) -> BaseGeometry:
        """All paved street area."""
        return shapely.union_all([r.polygon() for r in self.roads])

    def hard_union(self) -> BaseGeometry:
        """Roads, roofs and every non-grass surface: where trees must not stand."""
        geoms = [r.polygon() for r in self.roads] + [r.footprint() for r in self.roofs]
        geoms += [g for g, c in self.surfaces if c != SurfaceClass.GRASS]
        return shapely.union_all(geoms)

    def tree_array(self) -> np.ndarray:
        """Tree crowns as an (k, 3) array."""
        return np.asarray(self.trees, dtype=np.float64).reshape(-1, 3)


def parking_lot(
    bp: Blueprint, cx: float, cy: float, length: float, depth: float, angle_deg: float
) -> Polygon:
    """Add a parking lot: double rows of 2.5 m x 5 m stalls along ``angle_deg`` with 6 m aisles.

    The lot's stalls go into ``bp.stalls`` (heading across the row) and their lines into ``bp.paint``.
    Returns the lot's outline (already added to ``bp.surfaces`` as PARKING).
    """
    lot = rect(cx, cy, length, depth, angle_deg)
    bp.surfaces.append((lot, SurfaceClass.PARKING))
    stall_w, stall_d, aisle = 2.5, 5.0, 6.0
    n_cols = int((length - 4.0) // stall_w)
    module = 2 * stall_d + aisle
    n_mod = int((depth - 2.0 + aisle) // module)
    rows: list[tuple[float, float]] = []  # (row centre v, heading sign)
    v0 = -((n_mod * module - aisle) / 2)
    for m in range(n_mod):
        base = v0 + m * module
        rows.append((base + stall_d / 2, 1.0))
        rows.append((base + stall_d * 1.5, -1.0))
    if n_mod == 0 and depth >= stall_d + 1.0:  # too shallow for a double row: one row
        rows.append((0.0, 1.0))
    u0 = -n_cols * stall_w / 2
    a = math.radians(angle_deg)
    cos_a, sin_a = math.cos(a), math.sin(a)

    def to_xy(u: float, v: float) -> tuple[float, float]:
        return cx + u * cos_a - v * sin_a, cy + u * sin_a + v * cos_a

    lines = []
    for v, sign in rows:
        for i in range(n_cols + 1):
            u = u0 + i * stall_w
            lines.append(LineString([to_xy(u, v - stall_d / 2), to_xy(u, v + stall_d / 2)]))
        heading = (angle_deg + 90.0 * sign) % 360.0
        for i in range(n_cols):
            x, y = to_xy(u0 + (i + 0.5) * stall_w, v)
            bp.stalls.append((x, y, heading))
    bp.paint.extend(lines)
    return lot


def scatter_trees(
    bp: Blueprint,
    rng: np.random.Generator,
    region: BaseGeometry,
    n: int,
    *,
    r_range: tuple[float, float] = (2.5, 5.5),
    clump: float = 0.0,
) -> None:
    """Add up to ``n`` tree crowns whose discs lie wholly inside ``region``.

    ``clump`` in [0, 1) draws that share of trees around earlier ones, making copses.
    """
    if region.is_empty or n <= 0:
        return
    minx, miny, maxx, maxy = region.bounds
    k = 4 * n
    xs = rng.uniform(minx, maxx, k)
    ys = rng.uniform(miny, maxy, k)
    rs = rng.uniform(*r_range, k)
    near = rng.random(k) < clump
    jitter = rng.normal(0.0, 1.0, (k, 2))
    for i in range(1, k):
        if near[i]:
            j = int(rng.integers(0, i))
            xs[i] = xs[j] + jitter[i, 0] * (rs[j] + rs[i]) * 0.8
            ys[i] = ys[j] + jitter[i, 1] * (rs[j] + rs[i]) * 0.8
    discs = shapely.buffer(shapely.points(xs, ys), rs, quad_segs=4)
    shapely.prepare(region)
    inside = shapely.contains(region, discs)
    idx = np.flatnonzero(inside)[:n]
    bp.trees.extend((float(xs[i]), float(ys[i]), float(rs[i])) for i in idx)


def pick_colour(rng: np.random.Generator, family: str) -> tuple[int, int, int]:
    """A roof colour from one family of :data:`ROOF_COLOURS`, slightly varied."""
    options = ROOF_COLOURS[family]
    base = np.asarray(options[int(rng.integers(0, len(options)))], dtype=np.float64)
    c = np.clip(base * rng.uniform(0.93, 1.07), 0, 255)
    return (int(c[0]), int(c[1]), int(c[2]))


def rotate_blueprint(bp: Blueprint, angle_deg: float) -> Blueprint:
    """The blueprint rotated by ``angle_deg`` about the image centre (for streets not north-south)."""
    c = np.array([bp.width_m / 2, bp.height_m / 2])
    a = math.radians(angle_deg)
    rot = np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])  # row vectors

    def pts(xy: np.ndarray) -> np.ndarray:
        return (np.asarray(xy, np.float64).reshape(-1, 2) - c) @ rot + c

    def geoms(gs: list[BaseGeometry]) -> list[BaseGeometry]:
        if not gs:
            return []
        return list(shapely.transform(np.array(gs, dtype=object), pts))

    def spots(s: list[tuple[float, float, float]]) -> list[tuple[float, float, float]]:
        arr = np.asarray(s, np.float64).reshape(-1, 3)
        xy = pts(arr[:, :2])
        return [
            (x, y, (h + angle_deg) % 360.0)
            for (x, y), h in zip(xy.tolist(), arr[:, 2], strict=True)
        ]

    centres = pts(np.array([(r.cx, r.cy) for r in bp.roofs]).reshape(-1, 2)).tolist()
    roofs = [
        Roof(x, y, r.length, r.width, r.angle_deg + angle_deg, r.colour, r.kind, r.height_m)
        for (x, y), r in zip(centres, bp.roofs, strict=True)
    ]
    trees = bp.tree_array()
    moved_trees = np.column_stack([pts(trees[:, :2]), trees[:, 2]]).tolist()
    heli = None
    if bp.helipad is not None:
        hx, hy = pts(np.array(bp.helipad[:2]))[0]
        heli = (float(hx), float(hy), bp.helipad[2])
    road_lines = geoms([r.centre for r in bp.roads])
    extra = geoms([] if bp.no_fly_polygon is None else [bp.no_fly_polygon])
    return Blueprint(
        width_m=bp.width_m,
        height_m=bp.height_m,
        surfaces=list(
            zip(geoms([g for g, _ in bp.surfaces]), [k for _, k in bp.surfaces], strict=True)
        ),
        roads=[Road(ln, r.width, r.lanes) for ln, r in zip(road_lines, bp.roads, strict=True)],
        roofs=roofs,
        trees=[(x, y, r) for x, y, r in moved_trees],
        paint=geoms(bp.paint),
        stalls=spots(bp.stalls),
        driveways=spots(bp.driveways),
        no_fly_polygon=extra[0] if extra else None,
        helipad=heli,
        pools=geoms(bp.pools),
        pads=geoms(bp.pads),
    )
