"""Helpers for the export tests: the .plan's own waypoints and a metric distance."""

from __future__ import annotations

import math


def plan_waypoints(items: list[dict[str, object]]) -> list[tuple[float, float, float]]:
    """(lon, lat, alt) of every NAV_WAYPOINT of a .plan, in order."""
    out = []
    for it in items:
        if it["command"] == 16:
            params = it["params"]
            assert isinstance(params, list)
            out.append((float(params[5]), float(params[4]), float(params[6])))
    return out


def metres(a: tuple[float, float], b: tuple[float, float]) -> float:
    """Distance in metres between two (lon, lat) points (equirectangular, exact below a km)."""
    lat = math.radians((a[1] + b[1]) / 2)
    dx = math.radians(b[0] - a[0]) * math.cos(lat)
    dy = math.radians(b[1] - a[1])
    return 6_371_008.8 * math.hypot(dx, dy)
