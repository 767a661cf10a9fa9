"""Segment-against-polygon tests in bulk: the geometry primitives of the visibility graph.

Legs are arrays of segments a[k] -> b[k]; polygons are tested exactly (numpy separating-axis test
for convex ones, shapely otherwise) after cheap disc and box pre-filters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry
from shapely.geometry.polygon import orient

CORNER_TOLERANCE_M = 1.0
#: How much of the tolerance the travel graph's offsets leave unbudgeted (its ``EPS_M``).
SLACK_M = 0.05
CHUNK = 200_000


def parts(geom: BaseGeometry) -> list[Polygon]:
    if geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom]
    return [g for g in getattr(geom, "geoms", []) if isinstance(g, Polygon) and not g.is_empty]


@dataclass(frozen=True, eq=False)
class PartSet:
    """Polygons to test legs against: convex ones exactly in numpy, others with shapely."""

    parts: tuple[Polygon, ...]
    bounds: np.ndarray  # (k, 4)
    convex: tuple[
        tuple[np.ndarray, np.ndarray, np.ndarray] | None, ...
    ]  # normals, offsets, vertices
    inner: tuple[tuple[np.ndarray, float], ...]  # a disc inside each part: a leg touching it hits
    outer: tuple[
        tuple[np.ndarray, float], ...
    ]  # a disc holding each part: a leg missing it is clear

    @classmethod
    def of(cls, geoms: list[Polygon]) -> PartSet:
        convex: list[tuple[np.ndarray, np.ndarray, np.ndarray] | None] = []
        inner, outer = [], []
        for g in geoms:
            shapely.prepare(g)
            edges = convex_edges(g)
            if edges is None:
                convex.append(None)
            else:
                p, n = edges
                convex.append((-n, np.einsum("ij,ij->i", -n, p), p))  # outward normals
            mic = np.asarray(shapely.maximum_inscribed_circle(g, 0.5).coords)
            inner.append((mic[0], float(np.hypot(*(mic[1] - mic[0]))) * 0.999))
            c = np.array([g.centroid.x, g.centroid.y])
            r = float(np.max(np.hypot(*(np.asarray(g.exterior.coords) - c).T)))
            outer.append((c, r * 1.001 + 1e-6))
        bounds = np.array([g.bounds for g in geoms]).reshape(-1, 4)
        return cls(tuple(geoms), bounds, tuple(convex), tuple(inner), tuple(outer))

    def hits(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """True where segment a[k]-b[k] intersects (or touches) any part."""
        out = np.zeros(len(a), dtype=bool)
        if not self.parts or not len(a):
            return out
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        for part, (x0, y0, x1, y1), cvx, (ci, ri), (co, ro) in zip(
            self.parts, self.bounds, self.convex, self.inner, self.outer, strict=True
        ):
            box = (hi[:, 0] >= x0) & (lo[:, 0] <= x1) & (hi[:, 1] >= y0) & (lo[:, 1] <= y1)
            cand = np.flatnonzero(~out & box)
            cand = cand[near(a[cand], b[cand], co, ro)]
            if not len(cand):
                continue
            sure = near(a[cand], b[cand], ci, ri)
            out[cand[sure]] = True
            cand = cand[~sure]
            if cvx is not None:
                for s in range(0, len(cand), CHUNK // 4):
                    c = cand[s : s + CHUNK // 4]
                    out[c] = sat_hits(a[c], b[c], *cvx)
                continue
            if len(cand):
                lines = shapely.linestrings(np.stack([a[cand], b[cand]], axis=1))
                out[cand] = shapely.intersects(lines, part)
        return out

    def hits_one(self, part: Polygon, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """True where segment a[k]-b[k] intersects (or touches) ``part``, one of the parts."""
        k = self.parts.index(part)
        one = PartSet(
            (part,),
            self.bounds[k : k + 1],
            self.convex[k : k + 1],
            self.inner[k : k + 1],
            self.outer[k : k + 1],
        )
        return one.hits(a, b)

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """True where a point lies inside or on any part."""
        out = np.zeros(len(xy), dtype=bool)
        for part in self.parts:
            out |= shapely.intersects_xy(part, xy[:, 0], xy[:, 1])
        return out


def sat_hits(
    a: np.ndarray, b: np.ndarray, normals: np.ndarray, offsets: np.ndarray, verts: np.ndarray
) -> np.ndarray:
    """Separating-axis test of segments against one convex polygon (touching counts as a hit)."""
    tol = 1e-9
    pa, pb = a @ normals.T, b @ normals.T  # (s, k)
    apart = (np.minimum(pa, pb) > offsets[None, :] + tol).any(axis=1)
    d = b - a
    m = np.column_stack([-d[:, 1], d[:, 0]])  # the segment's own normal
    pv = verts @ m.T  # (v, s)
    pm = np.einsum("ij,ij->i", a, m)
    apart |= (pm < pv.min(axis=0) - tol) | (pm > pv.max(axis=0) + tol)
    return ~apart


def near(a: np.ndarray, b: np.ndarray, c: np.ndarray, r: float) -> np.ndarray:
    """True where segment a-b comes within ``r`` of point ``c``."""
    d = b - a
    len2 = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", c - a, d) / np.maximum(len2, 1e-300), 0.0, 1.0)
    near = a + t[:, None] * d
    return np.hypot(near[:, 0] - c[0], near[:, 1] - c[1]) <= r + 1e-9


def touching_only(
    a: np.ndarray, b: np.ndarray, ea: np.ndarray, eb: np.ndarray, region: BaseGeometry
) -> np.ndarray:
    """True where every piece of segment a-b inside ``region`` touches an exempt end (ea/eb)."""
    lines = shapely.linestrings(np.stack([a, b], axis=1))
    inter = shapely.intersection(lines, region)
    parts, idx = shapely.get_parts(inter, return_index=True)
    real = ~shapely.is_empty(parts)  # an empty intersection comes back as one empty part
    parts, idx = parts[real], idx[real]
    bad = np.zeros(len(a), dtype=bool)
    if len(parts):
        near_a = ea[idx] & (shapely.distance(parts, shapely.points(a[idx])) <= 1e-6)
        near_b = eb[idx] & (shapely.distance(parts, shapely.points(b[idx])) <= 1e-6)
        np.logical_or.at(bad, idx, ~(near_a | near_b))
    return ~bad


def convex_edges(poly: BaseGeometry) -> tuple[np.ndarray, np.ndarray] | None:
    """Edge points and inward unit normals of a convex polygon, or None if it is not convex."""
    if not isinstance(poly, Polygon) or poly.interiors:
        return None
    if poly.convex_hull.area - poly.area > 1e-9 * max(poly.area, 1.0):
        return None
    pts = np.asarray(orient(poly, 1.0).exterior.coords)
    d = np.diff(pts, axis=0)
    keep = np.hypot(d[:, 0], d[:, 1]) > 1e-12
    d, p = d[keep], pts[:-1][keep]
    n = np.column_stack([-d[:, 1], d[:, 0]]) / np.hypot(d[:, 0], d[:, 1])[:, None]
    return p, n


def simple(g: BaseGeometry, side: str = "either") -> BaseGeometry:
    """``g`` simplified to within ``CORNER_TOLERANCE_M`` (circles become a few dozen corners).

    ``side="out"`` (no-fly zones) grows, ``side="in"`` (the fence) shrinks the result by however
    far it strays from ``g`` beyond ``CORNER_TOLERANCE_M - SLACK_M``: the offsets of the travel
    graph budget that much, and Douglas-Peucker on a concave union of zones can stray further,
    which would eat into the safety margin.
    """
    out = shapely.simplify(g, CORNER_TOLERANCE_M)
    if side == "either" or out.is_empty:
        return out
    excess = float(shapely.hausdorff_distance(g, out)) - (CORNER_TOLERANCE_M - SLACK_M)
    if excess > 0:
        grow = excess if side == "out" else -excess
        out = out.buffer(grow, join_style="mitre", mitre_limit=2.0)
    return out


def pockets(fence: BaseGeometry) -> list[Polygon]:
    """Regions of the fence's convex hull outside the fence (concave bays and holes)."""
    return parts(fence.convex_hull.difference(fence))


def turning_vertices(poly: Polygon, *, convex: bool) -> np.ndarray:
    """Vertices of every ring of ``poly`` that are convex (or reflex) for its interior."""
    poly = orient(poly, 1.0)
    out = []
    for ring in [poly.exterior, *poly.interiors]:
        pts = np.asarray(ring.coords)[:-1]
        if len(pts) < 3:
            continue
        prev, nxt = np.roll(pts, 1, axis=0), np.roll(pts, -1, axis=0)
        u, v = pts - prev, nxt - pts
        cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
        keep = cross > 1e-9 if convex else cross < -1e-9
        out.append(pts[keep])
    return np.vstack(out) if out else np.empty((0, 2))
