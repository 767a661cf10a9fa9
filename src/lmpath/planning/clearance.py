"""Which straight legs may be flown: inside the fence, outside the no-fly zones, keeping the margin.

A straight leg between two points is *clear* when it keeps out of every no-fly zone buffered by
the safety margin and inside the fence shrunk by it, with one exemption, because waypoints (and
launch points, often on the fence line) may themselves lie inside the margin: a leg may run inside
a zone's margin (or the fence's) only on a stretch that touches one of its end points lying inside
that same margin; such a leg must still keep out of the unbuffered zone and inside the fence (both
up to ``EPS_M``, so that touching an edge is allowed).

The buffered regions are mitred offsets of the zones (and of the fence) simplified to within
``CORNER_TOLERANCE_M``, by ``margin + CORNER_TOLERANCE_M - EPS_M``: a clear leg keeps at least the
margin, and at most about a metre more, from every zone and from the fence; circles become a few
dozen corners, which keeps the tests fast. :class:`~lmpath.planning.visibility.TravelGraph` adds
the corners and the shortest paths round what blocks a leg.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from lmpath.planning.segments import CHUNK as _CHUNK
from lmpath.planning.segments import (
    CORNER_TOLERANCE_M,
    PartSet,
    convex_edges,
    parts,
    pockets,
    simple,
    touching_only,
)
from lmpath.types import SearchArea

EPS_M = 0.05
__all__ = ["CORNER_TOLERANCE_M", "EPS_M", "Clearance"]


class Clearance:
    """The clear-leg test for one search area (see the module docstring).

    Parameters
    ----------
    area
        The search area (fence, no-fly zones, launch) in the local frame.
    safety_margin_m
        Clearance kept from every no-fly zone and from the fence edge.
    """

    def __init__(self, area: SearchArea, safety_margin_m: float) -> None:
        self.margin = float(safety_margin_m)
        self.launch_xy = np.asarray(area.launch_xy, dtype=float)
        fence = area.fence
        zones = shapely.union_all(list(area.no_fly)) if area.no_fly else Polygon()
        launch_out = float(fence.distance(shapely.Point(area.launch_xy)))
        # soft regions: simplified shapes offset by margin + tolerance (mitred: few vertices),
        # EPS_M short of the corner nodes so that legs between corners are clear
        soft_off = self.margin + CORNER_TOLERANCE_M - EPS_M
        self._fence_soft = simple(fence, "in").buffer(
            -soft_off, join_style="mitre", mitre_limit=2.0
        )
        self._fence_hard = fence.buffer(EPS_M + launch_out)
        shapely.prepare(self._fence_soft)
        shapely.prepare(self._fence_hard)
        soft_zones = (
            parts(
                shapely.union_all(
                    [
                        simple(z, "out").buffer(soft_off, join_style="mitre", mitre_limit=2.0)
                        for z in parts(zones)
                    ]
                )
            )
            if not zones.is_empty
            else []
        )
        self._soft = PartSet.of(soft_zones + pockets(self._fence_soft))
        self._hard = PartSet.of(parts(zones.buffer(-EPS_M)) + pockets(self._fence_hard))
        self._soft_zones = PartSet.of(soft_zones)
        self._fence_edges = convex_edges(self._fence_soft)
        frame = self._fence_hard.envelope.buffer(10.0 + self.margin)
        self._ring_region = frame.difference(self._fence_soft)
        shapely.prepare(self._ring_region)
        self._fence, self._zones = fence, zones

    # -- geometry tests -------------------------------------------------------------------------

    def inside_margin(self, xy: np.ndarray) -> np.ndarray:
        """True where a point lies within the safety margin of a zone or of the fence edge."""
        ring, zone = self._margin_flags(xy)
        return ring | zone

    def _margin_flags(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        ring = ~shapely.intersects_xy(self._fence_soft, xy[:, 0], xy[:, 1])
        return ring, self._soft_zones.contains(xy)

    def clear(
        self,
        a: np.ndarray,
        b: np.ndarray,
        flags_a: tuple[np.ndarray, np.ndarray] | None = None,
        flags_b: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> np.ndarray:
        """True where the straight leg a[k] -> b[k] is clear (see the module docstring).

        ``flags_a``/``flags_b`` are the end points' (in fence margin, in zone margin), if known.
        """
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        fa = self._margin_flags(a) if flags_a is None else flags_a
        fb = self._margin_flags(b) if flags_b is None else flags_b
        out = np.empty(len(a), dtype=bool)
        for s in range(0, len(a), _CHUNK):
            sl = slice(s, s + _CHUNK)
            out[sl] = self._clear_chunk(a[sl], b[sl], fa[0][sl], fa[1][sl], fb[0][sl], fb[1][sl])
        return out

    def _clear_chunk(
        self,
        a: np.ndarray,
        b: np.ndarray,
        ring_a: np.ndarray,
        zone_a: np.ndarray,
        ring_b: np.ndarray,
        zone_b: np.ndarray,
    ) -> np.ndarray:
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
            return touching_only(a, b, ra, rb, self._ring_region)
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
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        for part, (x0, y0, x1, y1) in zip(zs.parts, zs.bounds, strict=True):
            box = (hi[:, 0] >= x0) & (lo[:, 0] <= x1) & (hi[:, 1] >= y0) & (lo[:, 1] <= y1)
            cand = np.flatnonzero(ok & box)
            if not len(cand):
                continue
            cand = cand[zs.hits_one(part, a[cand], b[cand])]
            if not len(cand):
                continue
            ia = shapely.intersects_xy(part, a[cand, 0], a[cand, 1])
            ib = shapely.intersects_xy(part, b[cand, 0], b[cand, 1])
            ok[cand] = touching_only(a[cand], b[cand], ia, ib, part)
        return ok

    def free_space(self) -> BaseGeometry:
        """Where a point keeps the margin: the fence shrunk by it, minus the zones grown by it
        (as the clear test sees them: ``margin + CORNER_TOLERANCE_M`` mitred)."""
        free = self._fence_soft
        if self._soft_zones.parts:
            free = free.difference(shapely.union_all(list(self._soft_zones.parts)))
        return free
