"""Where the demo town's cars stand: one fixed rule, written down before anything was measured.

The rule (never tuned to a search metric afterwards):

- **Count**: ``n = max(8, round(375 * area_km2))`` cars, so 90 for the default 600 m x 400 m town.
- **Shares**: ``round(0.55 n)`` in parking-lot stalls, ``round(0.30 n)`` along road kerbs,
  ``round(0.10 n)`` on driveways, the rest (about 5 %) elsewhere.
- **parking**: distinct stalls drawn uniformly from all the town's parking-lot stalls; the car sits in
  the stall, nose in or out (70 / 30), turned by up to 4 degrees.
- **kerb**: distinct slots drawn uniformly from kerb slots every 6.5 m along both kerbs of every
  street, the car's centre 1.1 m inside the paved edge, heading with the traffic (right-hand
  traffic); slots within 4 m of another street (junctions) or of a driveway or lot are not slots.
- **driveway**: distinct spots drawn uniformly from the layout's driveways (house driveways in the
  suburb, passages and forecourts downtown, loading bays at industrial sheds), heading along them.
- **other**: uniform over the image, heading uniform, accepted where every pixel under the car is
  GRASS or BARE (cars on verges, lawns, fields, building sites) and the car keeps 5 m from other cars.

Every car lies wholly inside the image and no pixel under it is BUILDING, WATER or TREES; spots that
break this are not offered. Where a layout offers fewer spots of a kind than its share asks, the
shortfall is placed under the ``other`` rule and logged as a warning.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import shapely

from lmpath.demo.blueprint import Blueprint
from lmpath.demo.render import CAR_LENGTH_M, CAR_WIDTH_M, Grid, near_other_roads
from lmpath.vocabulary import SurfaceClass

log = logging.getLogger("lmpath")

CARS_PER_KM2 = 375.0
#: (placement kind, share of the cars), in the order they are placed.
SHARES: tuple[tuple[str, float], ...] = (
    ("parking", 0.55),
    ("kerb", 0.30),
    ("driveway", 0.10),
    ("other", 0.05),
)
KERB_SPACING_M = 6.5
KERB_INSET_M = 1.1
_FORBIDDEN = np.array([SurfaceClass.BUILDING, SurfaceClass.WATER, SurfaceClass.TREES])
_OPEN = np.array([SurfaceClass.GRASS, SurfaceClass.BARE])


@dataclass(frozen=True, eq=False)
class CarSet:
    """Cars in town metres: centres (n, 2), headings (n,) in degrees ccw from east, placement kinds (n,)."""

    xy: np.ndarray
    heading: np.ndarray
    placement: np.ndarray


def car_count(width_m: float, height_m: float) -> int:
    """Number of cars for a town of this size.

    Examples
    --------
    >>> car_count(600.0, 400.0)
    90
    """
    return max(8, round(CARS_PER_KM2 * width_m * height_m / 1e6))


def quotas(n: int) -> dict[str, int]:
    """Cars per placement kind for ``n`` cars.

    Examples
    --------
    >>> quotas(90)
    {'parking': 50, 'kerb': 27, 'driveway': 9, 'other': 4}
    """
    q = {k: round(s * n) for k, s in SHARES[:-1]}
    q["other"] = n - sum(q.values())
    return q


def _footprint_samples(xy: np.ndarray, heading: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(n, 15) x and y of sample points covering each car's body."""
    u = np.linspace(-0.48, 0.48, 5) * CAR_LENGTH_M
    v = np.linspace(-0.45, 0.45, 3) * CAR_WIDTH_M
    uu, vv = (a.ravel() for a in np.meshgrid(u, v))
    a = np.radians(heading)[:, None]
    xs = xy[:, :1] + uu * np.cos(a) - vv * np.sin(a)
    ys = xy[:, 1:] + uu * np.sin(a) + vv * np.cos(a)
    return xs, ys


def _classes_under(
    grid: Grid, classes: np.ndarray, xy: np.ndarray, heading: np.ndarray
) -> np.ndarray:
    """(n, 15) class ids under each car; 0 where a sample falls outside the image."""
    xs, ys = _footprint_samples(xy, heading)
    cols = np.floor(xs / grid.gsd).astype(np.int64)
    rows = np.floor((grid.height * grid.gsd - ys) / grid.gsd).astype(np.int64)
    inside = (rows >= 0) & (rows < grid.height) & (cols >= 0) & (cols < grid.width)
    out = np.zeros(xs.shape, np.uint8)
    out[inside] = classes[rows[inside], cols[inside]]
    return out


def _allowed(grid: Grid, classes: np.ndarray, spots: np.ndarray) -> np.ndarray:
    """Spots (k, 3) whose car is wholly in the image and clear of buildings, water and trees."""
    if len(spots) == 0:
        return spots.reshape(0, 3)
    under = _classes_under(grid, classes, spots[:, :2], spots[:, 2])
    ok = (under > 0).all(axis=1) & ~np.isin(under, _FORBIDDEN).any(axis=1)
    return spots[ok]


def kerb_slots(bp: Blueprint) -> np.ndarray:
    """(k, 3) kerbside parking slots x, y, heading along every street (see the module rule)."""
    paved = [g for g, c in bp.surfaces if c == SurfaceClass.PARKING]
    paved_tree = shapely.STRtree(paved)
    out: list[np.ndarray] = []
    for i, road in enumerate(bp.roads):
        for side in (1.0, -1.0):
            line = road.centre.offset_curve(side * (road.width / 2 - KERB_INSET_M))
            if line.is_empty or line.length < KERB_SPACING_M:
                continue
            d = np.arange(KERB_SPACING_M / 2, line.length - KERB_SPACING_M / 2, KERB_SPACING_M)
            p0 = shapely.get_coordinates(shapely.line_interpolate_point(line, d - 0.5))
            p1 = shapely.get_coordinates(shapely.line_interpolate_point(line, d + 0.5))
            mid = (p0 + p1) / 2
            heading = np.degrees(np.arctan2(p1[:, 1] - p0[:, 1], p1[:, 0] - p0[:, 0]))
            if side > 0:  # the left kerb of the line's direction: traffic runs the other way
                heading = heading + 180.0
            pts = shapely.points(mid)
            keep = shapely.distance(pts, road.centre) > road.width / 2 - KERB_INSET_M - 0.3
            keep &= ~near_other_roads(bp, i, pts, 4.0)
            near_paved, _ = paved_tree.query(pts, predicate="dwithin", distance=4.0)
            keep[near_paved] = False
            out.append(np.column_stack([mid, heading % 360.0])[keep])
    return np.vstack(out) if out else np.empty((0, 3))


def _draw(rng: np.random.Generator, spots: np.ndarray, k: int) -> np.ndarray:
    if k <= 0 or len(spots) == 0:
        return spots[:0]
    idx = rng.choice(len(spots), size=min(k, len(spots)), replace=False)
    return spots[np.sort(idx)]


def _others(
    rng: np.random.Generator, grid: Grid, classes: np.ndarray, taken: np.ndarray, k: int
) -> np.ndarray:
    """``k`` cars on open ground (GRASS or BARE only), 5 m from every other car."""
    placed: list[np.ndarray] = []
    pool = taken.reshape(-1, 2)
    w, h = grid.width * grid.gsd, grid.height * grid.gsd
    for _ in range(200):
        if len(placed) >= k:
            break
        m = 64
        cand = np.column_stack(
            [rng.uniform(3, w - 3, m), rng.uniform(3, h - 3, m), rng.uniform(0, 360, m)]
        )
        under = _classes_under(grid, classes, cand[:, :2], cand[:, 2])
        ok = np.isin(under, _OPEN).all(axis=1)
        for c in cand[ok]:
            if len(placed) >= k:
                break
            if len(pool) and np.hypot(*(pool - c[:2]).T).min() < 5.0:
                continue
            placed.append(c)
            pool = np.vstack([pool, c[:2]])
    return np.array(placed).reshape(-1, 3)


def place_cars(
    bp: Blueprint, grid: Grid, classes: np.ndarray, rng: np.random.Generator, n: int
) -> CarSet:
    """Place ``n`` cars by the module's rule; same generator state, same cars."""
    q = quotas(n)
    stalls = _allowed(grid, classes, np.asarray(bp.stalls, np.float64).reshape(-1, 3))
    kerbs = _allowed(grid, classes, kerb_slots(bp))
    drives = _allowed(grid, classes, np.asarray(bp.driveways, np.float64).reshape(-1, 3))
    chosen: list[np.ndarray] = []
    kinds: list[str] = []
    short = 0
    for kind, spots in (("parking", stalls), ("kerb", kerbs), ("driveway", drives)):
        got = _draw(rng, spots, q[kind])
        if kind == "parking" and len(got):
            flip = rng.random(len(got)) < 0.3
            got = got.copy()
            got[:, 2] = (
                got[:, 2] + np.where(flip, 180.0, 0.0) + rng.uniform(-4, 4, len(got))
            ) % 360
            got[:, :2] += rng.normal(0.0, 0.12, (len(got), 2))
        if len(got) < q[kind]:
            log.warning("demo town offers %d %s spots for %d cars", len(got), kind, q[kind])
            short += q[kind] - len(got)
        chosen.append(got)
        kinds += [kind] * len(got)
    taken = np.vstack(chosen)[:, :2] if chosen else np.empty((0, 2))
    other = _others(rng, grid, classes, taken, q["other"] + short)
    chosen.append(other)
    kinds += ["other"] * len(other)
    allc = np.vstack(chosen)
    return CarSet(allc[:, :2].copy(), allc[:, 2].copy(), np.array(kinds))


__all__ = ["CARS_PER_KM2", "SHARES", "CarSet", "car_count", "kerb_slots", "place_cars", "quotas"]
