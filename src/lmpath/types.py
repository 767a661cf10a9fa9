"""Domain value types shared by the stages: frozen, validated, arrays of shape (n, 2) with a named CRS.

Stage-internal types live in their stage; only what crosses a stage boundary is here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from affine import Affine

if TYPE_CHECKING:
    from shapely.geometry.base import BaseGeometry

    from lmpath.geo.frame import LocalFrame


def _as_xy(name: str, arr: object) -> np.ndarray:
    a = np.asarray(arr, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"{name} must have shape (n, 2), got {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name} holds NaN or infinite coordinates")
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class GeoRaster:
    """A georeferenced raster: ``data`` is (H, W) or (H, W, C) with bands last.

    Attributes
    ----------
    data
        Pixel values; row 0 is the top (north) row, as in GeoTIFF.
    transform
        Affine map from (col, row) pixel corner coordinates to CRS coordinates.
    crs
        The CRS as a string pyproj/rasterio understand, e.g. ``"EPSG:32632"``.
    valid
        Optional (H, W) bool mask, True where the pixel holds data.
    """

    data: np.ndarray
    transform: Affine
    crs: str
    valid: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.data.ndim not in (2, 3):
            raise ValueError(f"raster data must be 2-D or 3-D, got shape {self.data.shape}")
        if self.valid is not None and self.valid.shape != self.data.shape[:2]:
            raise ValueError("valid mask shape differs from the raster's")
        if self.transform.b != 0 or self.transform.d != 0:
            raise ValueError("rotated rasters are not supported; warp to a north-up grid first")

    @property
    def height(self) -> int:
        """Rows."""
        return int(self.data.shape[0])

    @property
    def width(self) -> int:
        """Columns."""
        return int(self.data.shape[1])

    @property
    def pixel_size(self) -> tuple[float, float]:
        """(x size, y size) of one pixel in CRS units, both positive."""
        return abs(self.transform.a), abs(self.transform.e)

    @property
    def pixel_area(self) -> float:
        """Area of one pixel in CRS units squared."""
        sx, sy = self.pixel_size
        return sx * sy

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(minx, miny, maxx, maxy) in CRS units."""
        x0, y0 = self.transform @ (0, 0)
        x1, y1 = self.transform @ (self.width, self.height)
        return min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1)

    def pixel_centers(self) -> np.ndarray:
        """CRS coordinates of every pixel centre, shape (H * W, 2), row-major."""
        cols, rows = np.meshgrid(np.arange(self.width) + 0.5, np.arange(self.height) + 0.5)
        t = self.transform
        xs = t.a * cols + t.b * rows + t.c
        ys = t.d * cols + t.e * rows + t.f
        return np.column_stack([xs.ravel(), ys.ravel()])

    def xy_to_rowcol(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Integer (row, col) of the pixels holding CRS points ``xy`` (n, 2); may fall outside."""
        inv = ~self.transform
        pts = np.asarray(xy, dtype=np.float64)
        cols = inv.a * pts[:, 0] + inv.b * pts[:, 1] + inv.c
        rows = inv.d * pts[:, 0] + inv.e * pts[:, 1] + inv.f
        return np.floor(rows).astype(np.int64), np.floor(cols).astype(np.int64)

    def with_data(self, data: np.ndarray, valid: np.ndarray | None = None) -> GeoRaster:
        """A raster on the same grid holding other data."""
        if data.shape[:2] != self.data.shape[:2]:
            raise ValueError("new data must have the same height and width")
        return GeoRaster(data, self.transform, self.crs, self.valid if valid is None else valid)


@dataclass(frozen=True, eq=False)
class SearchArea:
    """The searchable area in a local metric frame.

    Attributes
    ----------
    frame
        The local metric frame (a UTM zone) all geometry here is in.
    fence
        Union of the inclusion polygons and circles.
    no_fly
        Exclusion zones (polygons and circles), unbuffered, in the local frame.
    area
        ``fence`` minus every no-fly zone: where the target is searched for.
    launch_xy
        The launch point (2,), inside ``area``.
    """

    frame: LocalFrame
    fence: BaseGeometry
    no_fly: tuple[BaseGeometry, ...]
    area: BaseGeometry
    launch_xy: np.ndarray

    def __post_init__(self) -> None:
        launch = np.asarray(self.launch_xy, dtype=np.float64).reshape(2)
        launch.setflags(write=False)
        object.__setattr__(self, "launch_xy", launch)


@dataclass(frozen=True, eq=False)
class Waypoints:
    """Search waypoints in the local frame with the probability mass of their Voronoi cells.

    Attributes
    ----------
    xy
        (n, 2) positions in ``crs``.
    p
        (n,) probabilities, non-negative, summing to 1.
    crs
        CRS of ``xy``.
    cell_area_m2
        (n,) area of each waypoint's Voronoi cell clipped to the searchable area.
    ground
        (n,) shapely polygons: the ground each waypoint's ``p`` is the mass of, which its photo
        sees (the lattice's cells, :mod:`lmpath.waypoints.placement`); empty when not known.
    """

    xy: np.ndarray
    p: np.ndarray
    crs: str
    cell_area_m2: np.ndarray = field(default_factory=lambda: np.empty(0))
    ground: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=object))

    def __post_init__(self) -> None:
        xy = _as_xy("waypoints", self.xy)
        p = np.asarray(self.p, dtype=np.float64)
        if p.shape != (len(xy),):
            raise ValueError(f"p must have shape ({len(xy)},), got {p.shape}")
        if len(p) and (np.any(p < 0) or not np.isfinite(p).all()):
            raise ValueError("waypoint probabilities must be finite and non-negative")
        p.setflags(write=False)
        object.__setattr__(self, "xy", xy)
        object.__setattr__(self, "p", p)

    def __len__(self) -> int:
        return len(self.xy)


@dataclass(frozen=True)
class Label:
    """One overhead-visible context region for a target, e.g. ``Label("parking lot", 0.9, ...)``.

    ``osm_tags`` are optional OpenStreetMap tag conditions for the region (``"amenity=parking"``),
    validated by :func:`lmpath.osm_tags.clean_tags`; the map context draws them besides its rule.
    """

    label: str
    weight: float = 1.0
    rationale: str = ""
    osm_tags: tuple[str, ...] = field(default=(), repr=False)

    def __post_init__(self) -> None:
        if not self.label.strip():
            raise ValueError("a label must not be empty")
        if not 0.0 < self.weight <= 1.0:
            raise ValueError(f"label weight must be in (0, 1], got {self.weight}")


@dataclass(frozen=True)
class LabelSet:
    """The labels for a target and where they came from (``offline``, ``openai:gpt-4o-mini``, ...)."""

    target: str
    labels: tuple[Label, ...]
    source: str
    warnings: tuple[str, ...] = ()  # e.g. a weak match in the offline table

    def __post_init__(self) -> None:
        if not self.labels:
            raise ValueError(f"no labels for target {self.target!r}")

    @property
    def names(self) -> tuple[str, ...]:
        """The label strings, in order."""
        return tuple(lab.label for lab in self.labels)

    @property
    def weights(self) -> np.ndarray:
        """The label weights, in order."""
        return np.array([lab.weight for lab in self.labels], dtype=np.float64)


@dataclass(frozen=True, eq=False)
class Route:
    """A flown route in the local frame, from launch back to launch.

    Attributes
    ----------
    planner
        Registry name of the planner that made it.
    order
        Waypoint indices in the order they are searched (a subset for threshold/budget planners).
    path_xy
        (k, 2) the flown polyline: launch first, every search waypoint in ``order``, the corner points
        that route around no-fly zones, and launch last.
    path_is_waypoint
        (k,) True where the path vertex is a search waypoint (photo point), False for launch and corners.
    visit_times_s
        (n,) time from take-off at which each waypoint is first searched, ``inf`` if never.
    expected_time_s
        sum_i p_i t_i over the waypoints (unvisited ones excluded); the return leg is not counted.
    path_length_m
        Length of ``path_xy`` including the return to launch.
    objective, bound, gap
        What the solver optimised, its proven bound and relative gap (None where it has none).
    solver_seconds
        Wall time the planner spent.
    """

    planner: str
    order: np.ndarray
    path_xy: np.ndarray
    path_is_waypoint: np.ndarray
    visit_times_s: np.ndarray
    expected_time_s: float
    path_length_m: float
    objective: float | None = None
    bound: float | None = None
    gap: float | None = None
    solver_seconds: float = 0.0

    def __post_init__(self) -> None:
        path = _as_xy("route path", self.path_xy)
        flags = np.asarray(self.path_is_waypoint, dtype=bool)
        if flags.shape != (len(path),):
            raise ValueError("path_is_waypoint must have one flag per path vertex")
        order = np.asarray(self.order, dtype=np.int64)
        for arr in (flags, order):
            arr.setflags(write=False)
        object.__setattr__(self, "path_xy", path)
        object.__setattr__(self, "path_is_waypoint", flags)
        object.__setattr__(self, "order", order)
