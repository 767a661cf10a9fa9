"""Collision-free shortest paths inside the fence and around the no-fly zones (a visibility graph).

Which straight legs are clear is :class:`~lmpath.planning.clearance.Clearance`'s rule. The graph's
corner nodes sit ``margin + CORNER_TOLERANCE_M`` outside every no-fly zone (convex corners of a
mitred offset of the simplified zone) and as far inside the fence (its reflex corners), so that
legs between corners are clear.

A clear straight leg costs no graph search; only blocked legs go through the corners (a min-plus
product over the corner-to-corner shortest paths from ``scipy.sparse.csgraph``).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from lmpath.planning.clearance import EPS_M, Clearance
from lmpath.planning.segments import CHUNK as _CHUNK
from lmpath.planning.segments import CORNER_TOLERANCE_M, parts, simple, turning_vertices
from lmpath.types import SearchArea

__all__ = ["CORNER_TOLERANCE_M", "EPS_M", "BlockedLegs", "TravelGraph"]


@dataclass(frozen=True, eq=False)
class BlockedLegs:
    """The legs i < j of a point set that a straight line cannot fly (see
    :meth:`TravelGraph.blocked_legs`); every other leg is straight.

    ``length`` is ``inf`` where no clear path exists; ``last``/``back`` are the last corner before
    ``j`` on i -> j and before ``i`` on j -> i; ``n_ij``/``n_ji`` the corners on those paths;
    ``first`` (n, C) the first corner on the best path from point i to corner c.
    """

    n: int
    i: np.ndarray
    j: np.ndarray
    length: np.ndarray
    last: np.ndarray
    back: np.ndarray
    n_ij: np.ndarray
    n_ji: np.ndarray
    first: np.ndarray

    @cached_property
    def keys(self) -> np.ndarray:
        """Sorted ``i * n + j`` of the listed pairs."""
        return self.i.astype(np.int64) * self.n + self.j

    def find(self, i: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(index into the lists or -1, True where the pair is listed, True where i > j)."""
        i, j = np.asarray(i, dtype=np.int64), np.asarray(j, dtype=np.int64)
        rev = i > j
        lo, hi = np.where(rev, j, i), np.where(rev, i, j)
        keys = self.keys
        q = lo * self.n + hi
        pos = np.minimum(np.searchsorted(keys, q), max(len(keys) - 1, 0))
        hit = (keys[pos] == q) if len(keys) else np.zeros(q.shape, dtype=bool)
        return np.where(hit, pos, -1), hit, rev


class TravelGraph(Clearance):
    """The clear-leg test, the corners and the shortest paths for one search area.

    Parameters
    ----------
    area
        The search area (fence, no-fly zones, launch) in the local frame.
    safety_margin_m
        Clearance kept from every no-fly zone and from the fence edge.
    """

    def __init__(self, area: SearchArea, safety_margin_m: float) -> None:
        super().__init__(area, safety_margin_m)
        self._reach: BaseGeometry | None = None
        self.corners_xy = self._corners(self._fence, self._zones)
        self._corner_graph()

    def reachable_region(self) -> BaseGeometry:
        """Where a photo point may sit: outside every margin and connected to the launch point.

        The free space (the fence shrunk by the margin, minus the no-fly zones grown by it, as
        the clear test sees them: ``margin + CORNER_TOLERANCE_M`` mitred) split into its
        connected parts; a part is kept when a clear path joins a point of it to the launch.
        Every point of a kept part is then reachable (the corners ring each obstacle of the
        part), so the waypoint stage can place photo points there without a graph search.
        """
        if self._reach is not None:
            return self._reach
        free = self.free_space()
        pieces = [p for p in parts(free) if p.area > 0]
        if not pieces:
            self._reach = Polygon()
            return self._reach
        reps = np.array([[q.x, q.y] for q in (p.point_on_surface() for p in pieces)])
        dist = self.node_distances(np.vstack([self.launch_xy[None], reps]))[0][0, 1:]
        kept = [p for p, d in zip(pieces, dist, strict=True) if np.isfinite(d)]
        self._reach = shapely.union_all(kept) if kept else Polygon()
        return self._reach

    # -- corners --------------------------------------------------------------------------------

    def _corners(self, fence: BaseGeometry, zones: BaseGeometry) -> np.ndarray:
        off = self.margin + CORNER_TOLERANCE_M
        pts = []
        for z in parts(zones):
            grown = simple(z, "out").buffer(off, join_style="mitre", mitre_limit=2.0)
            pts += [turning_vertices(g, convex=True) for g in parts(grown)]
        shrunk = simple(fence, "in").buffer(-off, join_style="mitre", mitre_limit=2.0)
        pts += [turning_vertices(g, convex=False) for g in parts(shrunk)]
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
        ring, zone = self._margin_flags(xy)
        ok = self.clear(xy[iu], xy[ju], (ring[iu], zone[iu]), (ring[ju], zone[ju]))
        straight = np.hypot(*(xy[iu] - xy[ju]).T)
        dist[iu, ju] = np.where(ok, straight, np.inf)
        last = np.full((n, n), -1, dtype=np.int32)
        first = np.zeros((n, k), dtype=np.int32)
        ncorn = np.zeros((n, n), dtype=np.int32)
        if k and not ok.all():
            vis = self._point_corner_lengths(xy, ring, zone)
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

    def blocked_legs(self, xy: np.ndarray) -> BlockedLegs:
        """The legs between points ``xy`` (n, 2) that are not straight, in O(n) memory per row.

        Every pair i < j is tested in row blocks (no n x n temporaries); a clear pair is flown
        straight (its length is the Euclidean distance, computed where needed), a blocked one
        goes through the corners and is listed in the result, both directions.
        """
        n, k = len(xy), len(self.corners_xy)
        ring, zone = self._margin_flags(xy)
        bi_l: list[np.ndarray] = [np.empty(0, np.int64)]
        bj_l: list[np.ndarray] = [np.empty(0, np.int64)]
        for ii, jj in self._candidate_pairs(ring | zone):
            ok = self.clear(xy[ii], xy[jj], (ring[ii], zone[ii]), (ring[jj], zone[jj]))
            bi_l.append(ii[~ok])
            bj_l.append(jj[~ok])
        bi, bj = np.concatenate(bi_l), np.concatenate(bj_l)
        order = np.argsort(bi.astype(np.int64) * n + bj, kind="stable")  # for BlockedLegs.find
        bi, bj = bi[order], bj[order]
        length = np.full(len(bi), np.inf)
        last = np.full(len(bi), -1, dtype=np.int32)
        back = np.full(len(bi), -1, dtype=np.int32)
        n_ij = np.zeros(len(bi), dtype=np.int32)
        n_ji = np.zeros(len(bi), dtype=np.int32)
        first = np.zeros((n, k), dtype=np.int32)
        if k and len(bi):
            vis = self._point_corner_lengths(xy, ring, zone)
            dnc, first = self._to_corners(vis)
            step = _CHUNK // k + 1
            for s in range(0, len(bi), step):
                sl = slice(s, s + step)
                ii, jj = bi[sl], bj[sl]
                tot = dnc[ii] + vis[jj]
                c = np.argmin(tot, axis=1)
                length[sl] = tot[np.arange(len(ii)), c]
                last[sl] = c
                n_ij[sl] = self._hops[first[ii, c], c]
                b = first[ii, c]  # the reverse leg j -> i flies the same corners backwards
                back[sl] = b
                n_ji[sl] = self._hops[first[jj, b], b]
        return BlockedLegs(n, bi, bj, length, last, back, n_ij, n_ji, first)

    def _candidate_pairs(self, margin: np.ndarray) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Blocks of pairs i < j that may be blocked: none in a convex fence without zones; where
        nothing but the margin exemption can block a leg (no zone, no pocket), those with an end
        in the margin; else all of them."""
        n = len(margin)
        if not self._soft.parts and not self._hard.parts and self._fence_edges is not None:
            # a convex fence and no zone: every leg between points in it is clear (the part of a
            # leg inside the convex inner fence is one stretch, so what lies outside it touches
            # an end in the margin)
            return
        if not self._soft.parts:
            ends = np.flatnonzero(margin)
            step = max(1, _CHUNK // max(n, 1))
            for s in range(0, len(ends), step):
                a = np.repeat(ends[s : s + step], n)
                b = np.tile(np.arange(n), len(ends[s : s + step]))
                keep = (a != b) & (~margin[b] | (b > a))  # each pair once
                a, b = a[keep], b[keep]
                yield np.minimum(a, b), np.maximum(a, b)
            return
        rows = max(1, _CHUNK // max(n, 1))
        for s in range(0, n - 1, rows):
            i0 = np.arange(s, min(s + rows, n - 1))
            cnt = n - 1 - i0
            ii = np.repeat(i0, cnt)
            jj = np.arange(len(ii)) - np.repeat(np.cumsum(cnt) - cnt, cnt) + ii + 1
            yield ii, jj

    def _point_corner_lengths(
        self, xy: np.ndarray, ring: np.ndarray, zone: np.ndarray
    ) -> np.ndarray:
        n, k = len(xy), len(self.corners_xy)
        pi = np.repeat(np.arange(n), k)
        ci = np.tile(np.arange(k), n)
        no = np.zeros(len(pi), dtype=bool)
        ok = self.clear(xy[pi], self.corners_xy[ci], (ring[pi], zone[pi]), (no, no))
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
        """Length and corner points of the shortest clear path between two arbitrary points.

        Where no corner path joins them, the path over the launch point (a launch inside the
        margin can join free regions the corners do not), if there is one.
        """
        xy = np.vstack([a, b, self.launch_xy]).astype(float)
        dist, last, first, _ = self.node_distances(xy)
        if np.isfinite(dist[0, 1]) or not np.isfinite(dist[0, 2] + dist[2, 1]):
            return float(dist[0, 1]), self.leg_corners(0, 1, xy, last, first)
        pts = [
            self.leg_corners(0, 2, xy, last, first),
            xy[2:3],
            self.leg_corners(2, 1, xy, last, first),
        ]
        return float(dist[0, 2] + dist[2, 1]), np.vstack(pts)

    def leg_corners(
        self, i: int, j: int, xy: np.ndarray, last: np.ndarray, first: np.ndarray
    ) -> np.ndarray:
        """Corner points (k, 2) on the leg i -> j of a :meth:`node_distances` result."""
        c = int(last[i, j])
        if c < 0:
            return np.empty((0, 2))
        return self.corners_xy[self.corner_path(int(first[i, c]), c)]
