"""Collision-free shortest paths inside the fence and around the no-fly zones (a visibility graph).

The graph's corner nodes sit ``margin + CORNER_TOLERANCE_M`` outside every no-fly zone (convex corners
of a mitred offset of the simplified zone) and as far inside the fence (its reflex corners). A leg
between two points is *clear* when

- it stays out of every no-fly zone buffered by the safety margin and inside the fence shrunk by it
  (the *soft* test), except within ``margin`` metres of an end point that itself lies inside that
  margin (a waypoint close to a zone or to the fence edge, or a launch point on the edge): that
  stretch is only held to the *hard* test;
- and, where such an exemption applied, it stays out of the unbuffered zones and inside the
  unbuffered fence (the *hard* test), both up to ``EPS_M`` so that touching an edge is allowed.

A straight leg that is clear costs no graph search; only blocked legs go through the corners
(a min-plus product over the corner-to-corner shortest paths from ``scipy.sparse.csgraph``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry
from shapely.geometry.polygon import orient

from lmpath.types import SearchArea

EPS_M = 0.05
CORNER_TOLERANCE_M = 1.0
_CHUNK = 200_000


def _parts(geom: BaseGeometry) -> list[Polygon]:
    if geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom]
    return [g for g in getattr(geom, "geoms", []) if isinstance(g, Polygon) and not g.is_empty]


@dataclass(frozen=True, eq=False)
class _PartSet:
    """Polygons with bounding circles, for a cheap pre-filter before the exact shapely test."""

    parts: tuple[Polygon, ...]
    centres: np.ndarray
    radii: np.ndarray
    inner: tuple[tuple[np.ndarray, float], ...]  # a disc inside each part: a leg touching it hits

    @classmethod
    def of(cls, geoms: list[Polygon]) -> _PartSet:
        for g in geoms:
            shapely.prepare(g)
        cents = np.array([[g.centroid.x, g.centroid.y] for g in geoms]).reshape(-1, 2)
        radii = np.array(
            [
                np.max(np.hypot(*(np.asarray(g.exterior.coords) - c).T))
                for g, c in zip(geoms, cents, strict=True)
            ]
        )
        inner = []
        for g in geoms:
            mic = np.asarray(shapely.maximum_inscribed_circle(g, 0.5).coords)
            inner.append((mic[0], float(np.hypot(*(mic[1] - mic[0]))) * 0.999))
        return cls(tuple(geoms), cents, radii.reshape(-1), tuple(inner))

    def hits(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """True where segment a[k]-b[k] intersects (or touches) any part."""
        out = np.zeros(len(a), dtype=bool)
        if not self.parts or not len(a):
            return out
        for part, c, r, (ci, ri) in zip(
            self.parts, self.centres, self.radii, self.inner, strict=True
        ):
            out |= _near(a, b, ci, ri)
            cand = np.flatnonzero(~out & _near(a, b, c, r))
            if len(cand):
                lines = shapely.linestrings(np.stack([a[cand], b[cand]], axis=1))
                out[cand] = shapely.intersects(lines, part)
        return out

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """True where a point lies inside or on any part."""
        out = np.zeros(len(xy), dtype=bool)
        for part in self.parts:
            out |= shapely.intersects_xy(part, xy[:, 0], xy[:, 1])
        return out


def _near(a: np.ndarray, b: np.ndarray, c: np.ndarray, r: float) -> np.ndarray:
    """True where segment a-b comes within ``r`` of point ``c``."""
    d = b - a
    len2 = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", c - a, d) / np.maximum(len2, 1e-300), 0.0, 1.0)
    near = a + t[:, None] * d
    return np.hypot(near[:, 0] - c[0], near[:, 1] - c[1]) <= r + 1e-9


def _touching_only(
    a: np.ndarray, b: np.ndarray, ea: np.ndarray, eb: np.ndarray, region: BaseGeometry
) -> np.ndarray:
    """True where every piece of segment a-b inside ``region`` touches an exempt end (ea/eb)."""
    lines = shapely.linestrings(np.stack([a, b], axis=1))
    inter = shapely.intersection(lines, region)
    parts, idx = shapely.get_parts(inter, return_index=True)
    bad = np.zeros(len(a), dtype=bool)
    if len(parts):
        near_a = ea[idx] & (shapely.distance(parts, shapely.points(a[idx])) <= 1e-6)
        near_b = eb[idx] & (shapely.distance(parts, shapely.points(b[idx])) <= 1e-6)
        np.logical_or.at(bad, idx, ~(near_a | near_b))
    return ~bad


def _convex_edges(poly: BaseGeometry) -> tuple[np.ndarray, np.ndarray] | None:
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


def _pockets(fence: BaseGeometry) -> list[Polygon]:
    """Regions of the fence's convex hull outside the fence (concave bays and holes)."""
    return _parts(fence.convex_hull.difference(fence))


def _turning_vertices(poly: Polygon, *, convex: bool) -> np.ndarray:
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


class TravelGraph:
    """Visibility tests and corner-to-corner shortest paths for one search area.

    Parameters
    ----------
    area
        The search area (fence, no-fly zones, launch) in the local frame.
    safety_margin_m
        Clearance kept from every no-fly zone and from the fence edge.
    """

    def __init__(self, area: SearchArea, safety_margin_m: float) -> None:
        self.margin = float(safety_margin_m)
        fence = area.fence
        zones = shapely.union_all(list(area.no_fly)) if area.no_fly else Polygon()
        launch_out = float(fence.distance(shapely.Point(area.launch_xy)))
        self._fence_soft = fence.buffer(-(self.margin - EPS_M), join_style="mitre")
        self._fence_hard = fence.buffer(EPS_M + launch_out)
        shapely.prepare(self._fence_soft)
        shapely.prepare(self._fence_hard)
        self._soft = _PartSet.of(
            _parts(zones.buffer(self.margin - EPS_M)) + _pockets(self._fence_soft)
        )
        self._hard = _PartSet.of(_parts(zones.buffer(-EPS_M)) + _pockets(self._fence_hard))
        self._soft_zones = _PartSet.of(_parts(zones.buffer(self.margin - EPS_M)))
        self._fence_edges = _convex_edges(self._fence_soft)
        frame = self._fence_hard.envelope.buffer(10.0 + self.margin)
        self._ring_region = frame.difference(self._fence_soft)
        shapely.prepare(self._ring_region)
        self.corners_xy = self._corners(fence, zones)
        self._corner_graph()

    # -- geometry tests -------------------------------------------------------------------------

    def inside_margin(self, xy: np.ndarray) -> np.ndarray:
        """True where a point lies within the safety margin of a zone or of the fence edge."""
        ring, zone = self._margin_flags(xy)
        return ring | zone

    def _margin_flags(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        ring = ~shapely.intersects_xy(self._fence_soft, xy[:, 0], xy[:, 1])
        return ring, self._soft_zones.contains(xy)

    def clear(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """True where the straight leg a[k] -> b[k] is clear (see the module docstring)."""
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        out = np.empty(len(a), dtype=bool)
        for s in range(0, len(a), _CHUNK):
            sl = slice(s, s + _CHUNK)
            out[sl] = self._clear_chunk(a[sl], b[sl])
        return out

    def _clear_chunk(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        ring_a, zone_a = self._margin_flags(a)
        ring_b, zone_b = self._margin_flags(b)
        plain = ~(ring_a | zone_a | ring_b | zone_b)
        ok = np.zeros(len(a), dtype=bool)
        ok[plain] = ~self._soft.hits(a[plain], b[plain])
        ex = np.flatnonzero(~plain)
        if len(ex):
            ok[ex] = ~self._hard.hits(a[ex], b[ex])
            ex = ex[ok[ex]]
            ok[ex] = self._ring_ok(a[ex], b[ex], ring_a[ex], ring_b[ex]) & self._zones_ok(
                a[ex], b[ex]
            )
        return ok

    def _ring_ok(self, a: np.ndarray, b: np.ndarray, ra: np.ndarray, rb: np.ndarray) -> np.ndarray:
        """The leg may run inside the fence margin only on stretches that touch an end in it."""
        if self._fence_edges is None:
            return _touching_only(a, b, ra, rb, self._ring_region)
        p, n = self._fence_edges  # edge points and inward normals of the convex inner fence
        d = b - a
        f0 = np.einsum("ikj,kj->ik", a[:, None, :] - p[None, :, :], n)  # >= 0 inside at t = 0
        fd = d @ n.T
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -f0 / fd
        never = (fd == 0) & (f0 < 0)
        t0 = np.max(np.where(fd > 0, t, np.where(never, np.inf, -np.inf)), axis=1, initial=0.0)
        t1 = np.min(np.where(fd < 0, t, np.where(never, -np.inf, np.inf)), axis=1, initial=1.0)
        tol = 1e-9
        empty = t0 > t1
        ok = (ra | (t0 <= tol)) & (rb | (t1 >= 1 - tol))
        return np.where(empty, ra & rb, ok)

    def _zones_ok(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """A leg may cross a zone's margin only on stretches touching an end inside that margin."""
        ok = np.ones(len(a), dtype=bool)
        zs = self._soft_zones
        for part, c, r in zip(zs.parts, zs.centres, zs.radii, strict=True):
            cand = np.flatnonzero(ok & _near(a, b, c, r))
            if not len(cand):
                continue
            ia = shapely.intersects_xy(part, a[cand, 0], a[cand, 1])
            ib = shapely.intersects_xy(part, b[cand, 0], b[cand, 1])
            ok[cand] = _touching_only(a[cand], b[cand], ia, ib, part)
        return ok

    # -- corners --------------------------------------------------------------------------------

    def _corners(self, fence: BaseGeometry, zones: BaseGeometry) -> np.ndarray:
        off = self.margin + CORNER_TOLERANCE_M
        pts = []
        for z in _parts(zones):
            grown = shapely.simplify(z, CORNER_TOLERANCE_M).buffer(
                off, join_style="mitre", mitre_limit=2.0
            )
            pts += [_turning_vertices(g, convex=True) for g in _parts(grown)]
        shrunk = shapely.simplify(fence, CORNER_TOLERANCE_M).buffer(
            -off, join_style="mitre", mitre_limit=2.0
        )
        pts += [_turning_vertices(g, convex=False) for g in _parts(shrunk)]
        xy = np.vstack(pts) if pts else np.empty((0, 2))
        if not len(xy):
            return xy
        keep = ~self.inside_margin(xy)
        xy = np.unique(np.round(xy[keep], 6), axis=0)
        return xy

    def _corner_graph(self) -> None:
        c = self.corners_xy
        k = len(c)
        self._dcc = np.zeros((k, k))
        self._pred = np.full((k, k), -9999, dtype=np.int32)
        self._hops = np.zeros((k, k), dtype=np.int32)
        if k == 0:
            return
        iu, ju = np.triu_indices(k, 1)
        ok = self.clear(c[iu], c[ju])
        w = np.hypot(*(c[iu[ok]] - c[ju[ok]]).T)
        g = csr_matrix((np.r_[w, w], (np.r_[iu[ok], ju[ok]], np.r_[ju[ok], iu[ok]])), shape=(k, k))
        self._dcc, pred = shortest_path(g, method="D", directed=False, return_predecessors=True)
        self._pred = pred.astype(np.int32)
        # corners on the path s -> t, both ends included
        hops = np.where(np.isfinite(self._dcc), 1, 0).astype(np.int32)
        rows = np.arange(k)[:, None]
        for _ in range(k):
            p = self._pred
            nxt = np.where(p >= 0, hops[rows, np.maximum(p, 0)] + 1, hops)
            if np.array_equal(nxt, hops):
                break
            hops = nxt
        self._hops = hops

    def corner_path(self, s: int, t: int) -> list[int]:
        """Corner indices from corner ``s`` to corner ``t``, both included."""
        path = [t]
        while path[-1] != s:
            path.append(int(self._pred[s, path[-1]]))
        return path[::-1]

    # -- distances ------------------------------------------------------------------------------

    def node_distances(
        self, xy: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Shortest clear path lengths between all points ``xy`` (n, 2).

        Returns
        -------
        dist
            (n, n) metres, ``inf`` where no clear path exists.
        last_corner
            (n, n) index of the last corner before ``j`` on the path i -> j, -1 for a straight leg.
        first_corner
            (n, C) first corner on the best path from point i to corner c.
        n_corners
            (n, n) corners on the path i -> j.
        """
        n, k = len(xy), len(self.corners_xy)
        dist = np.zeros((n, n))
        iu, ju = np.triu_indices(n, 1)
        ok = self.clear(xy[iu], xy[ju])
        straight = np.hypot(*(xy[iu] - xy[ju]).T)
        dist[iu, ju] = np.where(ok, straight, np.inf)
        last = np.full((n, n), -1, dtype=np.int32)
        first = np.zeros((n, k), dtype=np.int32)
        ncorn = np.zeros((n, n), dtype=np.int32)
        if k and not ok.all():
            vis = self._point_corner_lengths(xy)
            dnc, first = self._to_corners(vis)
            bi, bj = iu[~ok], ju[~ok]
            step = _CHUNK // k + 1
            for s in range(0, len(bi), step):
                ii, jj = bi[s : s + step], bj[s : s + step]
                tot = dnc[ii] + vis[jj]
                c = np.argmin(tot, axis=1)
                dist[ii, jj] = tot[np.arange(len(ii)), c]
                last[ii, jj] = c
                ncorn[ii, jj] = self._hops[first[ii, c], c]
                # the reverse leg j -> i flies the same corners backwards
                back = first[ii, c]
                last[jj, ii] = back
                ncorn[jj, ii] = self._hops[first[jj, back], back]
        dist = dist + dist.T
        return dist, last, first, ncorn

    def _point_corner_lengths(self, xy: np.ndarray) -> np.ndarray:
        n, k = len(xy), len(self.corners_xy)
        pi = np.repeat(np.arange(n), k)
        ci = np.tile(np.arange(k), n)
        ok = self.clear(xy[pi], self.corners_xy[ci])
        lengths = np.hypot(*(xy[pi] - self.corners_xy[ci]).T)
        return np.where(ok, lengths, np.inf).reshape(n, k)

    def _to_corners(self, vis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Min-plus product: best length point -> corner and the first corner on that path."""
        n, k = vis.shape
        dnc = np.empty((n, k))
        first = np.empty((n, k), dtype=np.int32)
        step = max(1, _CHUNK // (k * k) + 1)
        for s in range(0, n, step):
            tot = vis[s : s + step, :, None] + self._dcc[None, :, :]
            first[s : s + step] = np.argmin(tot, axis=1)
            dnc[s : s + step] = np.min(tot, axis=1)
        return dnc, first

    def path(self, a: np.ndarray, b: np.ndarray) -> tuple[float, np.ndarray]:
        """Length and corner points of the shortest clear path between two arbitrary points."""
        xy = np.vstack([a, b]).astype(float)
        dist, last, first, _ = self.node_distances(xy)
        return float(dist[0, 1]), self.leg_corners(0, 1, xy, last, first)

    def leg_corners(
        self, i: int, j: int, xy: np.ndarray, last: np.ndarray, first: np.ndarray
    ) -> np.ndarray:
        """Corner points (k, 2) on the leg i -> j of a :meth:`node_distances` result."""
        c = int(last[i, j])
        if c < 0:
            return np.empty((0, 2))
        return self.corners_xy[self.corner_path(int(first[i, c]), c)]
