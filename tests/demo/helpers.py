"""Test helpers: a PlanFile from the demo plan dict (the mission reader lives in another stage)."""

from __future__ import annotations

from typing import Any

import numpy as np

from lmpath.mission.model import PlanFile, Zone
from lmpath.types import GeoRaster


def plan_file(plan: dict[str, Any]) -> PlanFile:
    """Build a :class:`PlanFile` from a QGC plan JSON object, swapping (lat, lon) to (lon, lat)."""
    fence = plan["geoFence"]
    zones = [
        Zone(bool(p["inclusion"]), polygon_lonlat=np.asarray(p["polygon"], float)[:, ::-1])
        for p in fence["polygons"]
    ]
    zones += [
        Zone(
            bool(c["inclusion"]),
            center_lonlat=np.asarray(c["circle"]["center"], float)[::-1],
            radius_m=float(c["circle"]["radius"]),
        )
        for c in fence["circles"]
    ]
    home = plan["mission"]["plannedHomePosition"]
    return PlanFile(
        zones=tuple(zones),
        home_lonlat=np.array([home[1], home[0]], float),
        home_alt_m=float(home[2]),
        geofence_raw=fence,
        rally_raw=plan["rallyPoints"],
    )


def bounds(raster: GeoRaster) -> tuple[float, float, float, float]:
    """(minx, miny, maxx, maxy) of a north-up raster.

    Computed here because ``GeoRaster.bounds`` uses affine's ``*`` operator, which affine 3.1 flags
    with a PendingDeprecationWarning (an error under this suite's warning filter).
    """
    t = raster.transform
    return t.c, t.f + t.e * raster.height, t.c + t.a * raster.width, t.f
