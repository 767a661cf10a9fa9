"""What the HTML report shows, as plain data (arrays, rasters, geometries, dicts).

The report depends on nothing upstream: the pipeline or the ``simulate`` command fills a
:class:`ReportContext` and hands it over; every field is optional and a missing one leaves its
section out.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from shapely.geometry.base import BaseGeometry

from lmpath.types import GeoRaster


@dataclass(frozen=True, eq=False)
class ReportContext:
    """Everything a report may show; all coordinates in one local metric frame (``crs``).

    Attributes
    ----------
    title, target
        Page title and the target word searched for.
    crs
        The local frame's CRS (axis labels).
    image, heatmap
        The satellite image (RGB or grey) and the probability heatmap, on any north-up grid.
    fence, no_fly
        The inclusion fence and the no-fly zones.
    launch_xy
        (2,) launch point.
    waypoints_xy, waypoints_p
        (n, 2) search waypoints and their probabilities p_i (marker size).
    route_path_xy, route_is_waypoint, route_planner
        The flown path (k, 2), its photo-point flags and the planner that made it.
    labels
        Context labels as dicts with ``label``, ``weight`` and optionally ``rationale``.
    labels_source
        Where the labels came from (``offline``, an LLM name, ...).
    comparison
        ``Comparison.to_dict()`` of a simulation: baseline, horizon and per-planner records.
    found_times, found_distances
        Per planner, the simulated time (s) / distance (m) at which each target was found.
    key_numbers
        Headline figures, name -> value (expected time, path length, n waypoints, gap, ...).
    stage_seconds
        Wall time per pipeline stage.
    attribution
        Imagery attribution text, shown when present.
    overview_png
        A ready-made map PNG (e.g. the plan command's overview) used instead of drawing one.
    notes
        Free-text remarks shown under the key numbers (how targets were chosen, ...).
    priors
        Named priors shown side by side (e.g. image prior, map prior, fused), each on its grid.
    """

    title: str = "lmpath search mission"
    target: str = ""
    crs: str = ""
    image: GeoRaster | None = None
    heatmap: GeoRaster | None = None
    fence: BaseGeometry | None = None
    no_fly: tuple[BaseGeometry, ...] = ()
    launch_xy: np.ndarray | None = None
    waypoints_xy: np.ndarray | None = None
    waypoints_p: np.ndarray | None = None
    route_path_xy: np.ndarray | None = None
    route_is_waypoint: np.ndarray | None = None
    route_planner: str = ""
    labels: tuple[dict[str, Any], ...] = ()
    labels_source: str = ""
    comparison: dict[str, Any] | None = None
    found_times: dict[str, np.ndarray] = field(default_factory=dict)
    found_distances: dict[str, np.ndarray] = field(default_factory=dict)
    key_numbers: dict[str, Any] = field(default_factory=dict)
    stage_seconds: dict[str, float] = field(default_factory=dict)
    attribution: str | None = None
    overview_png: bytes | None = None
    notes: tuple[str, ...] = ()
    priors: tuple[tuple[str, GeoRaster], ...] = ()

    def __post_init__(self) -> None:
        if (self.waypoints_xy is None) != (self.waypoints_p is None):
            raise ValueError("waypoints_xy and waypoints_p go together")
        wp, p = self.waypoints_xy, self.waypoints_p
        if wp is not None and p is not None and np.shape(wp) != (len(p), 2):
            raise ValueError("waypoints_xy must be (n, 2) with one p per waypoint")
        path, flags = self.route_path_xy, self.route_is_waypoint
        if path is not None and flags is not None and len(flags) != len(path):
            raise ValueError("route_is_waypoint needs one flag per path vertex")

    @property
    def has_map(self) -> bool:
        """True when there is anything to draw on the map."""
        return self.overview_png is not None or any(
            v is not None for v in (self.image, self.heatmap, self.fence, self.waypoints_xy)
        )
