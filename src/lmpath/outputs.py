"""Writing the mission outputs: GeoJSON layers and ``summary.json`` (all atomic)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from lmpath.atomic import write_json
from lmpath.geo.frame import LocalFrame
from lmpath.types import Route, Waypoints


def _round(lonlat: np.ndarray) -> list[list[float]]:
    # 1e-8 degrees is ~1 mm: plenty for a flight plan, and keeps files small.
    return [[round(float(x), 8), round(float(y), 8)] for x, y in lonlat]


def waypoints_geojson(
    waypoints: Waypoints, frame: LocalFrame, route: Route | None = None
) -> dict[str, Any]:
    """WGS84 Point features with properties ``index``, ``p``, ``cell_area_m2`` and ``visit`` (order, or null)."""
    lonlat = frame.to_wgs84(waypoints.xy)
    position = {int(w): k for k, w in enumerate(route.order)} if route is not None else {}
    times = route.visit_times_s if route is not None else None
    feats = []
    for i, (lon, lat) in enumerate(_round(lonlat)):
        props: dict[str, Any] = {"index": i, "p": float(waypoints.p[i]), "visit": position.get(i)}
        if len(waypoints.cell_area_m2):
            props["cell_area_m2"] = round(float(waypoints.cell_area_m2[i]), 2)
        if times is not None:
            t = float(times[i])
            props["visit_time_s"] = round(t, 3) if np.isfinite(t) else None
        feats.append(
            {
                "type": "Feature",
                "geometry": {"type": "Point", "coordinates": [lon, lat]},
                "properties": props,
            }
        )
    return {"type": "FeatureCollection", "features": feats}


def route_geojson(route: Route, frame: LocalFrame) -> dict[str, Any]:
    """One WGS84 LineString feature of the flown path, launch first."""
    coords = _round(frame.to_wgs84(route.path_xy))
    props = {
        "planner": route.planner,
        "path_length_m": round(route.path_length_m, 2),
        "expected_time_s": round(route.expected_time_s, 3),
        "n_waypoints_visited": len(route.order),
    }
    return {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "geometry": {"type": "LineString", "coordinates": coords},
                "properties": props,
            }
        ],
    }


def write_geojson(path: str | Path, obj: dict[str, Any]) -> Path:
    """Write a GeoJSON object atomically."""
    return write_json(path, obj, indent=1)
