"""Tiny named scenes authored for the tests: a plan with a fence, two no-fly zones and a launch."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from affine import Affine

from lmpath.geo.frame import LocalFrame
from lmpath.raster_io import write_geotiff
from lmpath.types import GeoRaster

# A 300 m x 200 m field near Zurich (UTM 32N); the fence is inset 10 m from the raster.
ORIGIN = (465000.0, 5247000.0)  # lower-left corner, EPSG:32632
CRS = "EPSG:32632"


def _ll(frame: LocalFrame, xy: list[tuple[float, float]]) -> list[list[float]]:
    pts = frame.to_wgs84(np.array([[ORIGIN[0] + x, ORIGIN[1] + y] for x, y in xy]))
    return [[float(lat), float(lon)] for lon, lat in pts]


def qgc_plan(
    polygons: list[dict[str, Any]], circles: list[dict[str, Any]], home: list[float]
) -> dict[str, Any]:
    """A QGC plan JSON with this geofence (version 2 items), no mission items, launch ``home``
    ([lat, lon]) at 400 m AMSL."""
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "geoFence": {"version": 2, "polygons": polygons, "circles": circles},
        "mission": {
            "version": 2,
            "firmwareType": 12,
            "vehicleType": 2,
            "cruiseSpeed": 15,
            "hoverSpeed": 5,
            "globalPlanAltitudeMode": 1,
            "items": [],
            "plannedHomePosition": [home[0], home[1], 400.0],
        },
        "rallyPoints": {"version": 2, "points": []},
    }


def field_plan(*, launch: tuple[float, float] = (20.0, 20.0)) -> dict[str, Any]:
    """QGC plan JSON: fence 10..290 x 10..190 m, a square no-fly zone and a circular one."""
    frame = LocalFrame(CRS)
    fence = _ll(frame, [(10, 10), (290, 10), (290, 190), (10, 190)])
    box = _ll(frame, [(120, 80), (170, 80), (170, 130), (120, 130)])
    centre = _ll(frame, [(240, 150)])[0]
    home = _ll(frame, [launch])[0]
    polygons = [
        {"inclusion": True, "polygon": fence, "version": 1},
        {"inclusion": False, "polygon": box, "version": 1},
    ]
    circles = [{"inclusion": False, "circle": {"center": centre, "radius": 20.0}, "version": 1}]
    return qgc_plan(polygons, circles, home)


def write_field(tmp: Path) -> tuple[Path, Path]:
    """Write the plan and a prior heatmap (mass in the north-east corner) into ``tmp``."""
    plan = tmp / "field.plan"
    plan.write_text(json.dumps(field_plan()))
    h = np.full((200, 300), 0.01, np.float32)  # 1 m pixels, row 0 = north
    h[:60, 200:] = 1.0
    raster = GeoRaster(h, Affine(1, 0, ORIGIN[0], 0, -1, ORIGIN[1] + 200), CRS)
    heat = write_geotiff(tmp / "prior.tif", raster)
    return plan, heat


def write_antimeridian_plan(tmp: Path) -> Path:
    """A 400 m x 350 m fence (0.14 km^2) from 179.998 E to 179.998 W near Taveuni, Fiji."""
    import math

    lat0, dlat = -16.8, 350 / 111_320
    dlon = 400 / (111_320 * math.cos(math.radians(16.8)))
    west, east = 180 - dlon / 2, -180 + dlon / 2
    plan = field_plan()
    ring = [[lat0, west], [lat0, east], [lat0 + dlat, east], [lat0 + dlat, west]]
    plan["geoFence"]["polygons"] = [{"inclusion": True, "polygon": ring, "version": 1}]
    plan["geoFence"]["circles"] = []
    plan["mission"]["plannedHomePosition"] = [lat0 + dlat / 2, 179.9999, 0]
    p = tmp / "antimeridian.plan"
    p.write_text(json.dumps(plan))
    return p
