"""A real-looking site authored for the tests: concave fence, nine no-fly zones, slivers and pockets.

Local metres (x east, y north) from the ``tests.scenes`` origin near Zurich. The fence is an L of
about 5.2 ha; the zones are drawn as on a real site:

- a box leaving a 3 m sliver along the south fence edge;
- a box straddling the east fence edge;
- two boxes 4 m apart (less than twice the 5 m margin);
- two boxes closing the L's north arm but for an 8 m corridor (a pocket beyond it at margin 5 m);
- a circle in the open;
- a box and a circle overlapping each other.

The launch point sits 10 m from the sliver box.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from affine import Affine
from shapely.geometry import Point, Polygon, box

from lmpath.geo.frame import LocalFrame
from lmpath.raster_io import write_geotiff
from lmpath.types import GeoRaster, SearchArea
from tests.scenes import CRS, ORIGIN, qgc_plan

FENCE = Polygon([(0, 0), (300, 0), (300, 120), (160, 120), (160, 220), (0, 220)])
ZONES: tuple[Polygon, ...] = (
    box(20, 3, 90, 30),  # sliver of 3 m along the south edge
    box(290, 30, 320, 70),  # straddles the east edge
    box(180, 20, 210, 60),  # two boxes 4 m apart
    box(214, 20, 240, 60),
    box(-10, 150, 70, 170),  # the corridor x 70..78 into the north pocket
    box(78, 150, 170, 170),
    Point(110, 85).buffer(15, quad_segs=8),
    box(240, 80, 270, 110),  # a box and an overlapping circle
    Point(275, 95).buffer(10, quad_segs=8),
)
LAUNCH = (15.0, 40.0)


def site_area() -> SearchArea:
    """The site as a :class:`SearchArea` in a local frame with the origin at (0, 0)."""
    area = FENCE.difference(shapely.union_all(list(ZONES)))
    return SearchArea(LocalFrame(CRS), FENCE, ZONES, area, np.array(LAUNCH))


def _ll(frame: LocalFrame, xy: np.ndarray) -> list[list[float]]:
    pts = frame.to_wgs84(np.asarray(xy, dtype=float) + np.array(ORIGIN))
    return [[float(lat), float(lon)] for lon, lat in pts]


def site_plan() -> dict[str, Any]:
    """The site as QGroundControl plan JSON (circles as QGC circles)."""
    frame = LocalFrame(CRS)
    polygons: list[dict[str, Any]] = [
        {
            "inclusion": True,
            "polygon": _ll(frame, np.asarray(FENCE.exterior.coords)[:-1]),
            "version": 1,
        }
    ]
    circles = []
    for z in ZONES:
        if len(z.exterior.coords) > 20:  # a circle
            c = z.centroid
            r = (z.bounds[2] - z.bounds[0]) / 2
            circles.append(
                {
                    "inclusion": False,
                    "circle": {"center": _ll(frame, np.array([[c.x, c.y]]))[0], "radius": r},
                    "version": 1,
                }
            )
        else:
            coords = np.asarray(z.exterior.coords)[:-1]
            polygons.append({"inclusion": False, "polygon": _ll(frame, coords), "version": 1})
    home = _ll(frame, np.array([LAUNCH]))[0]
    return qgc_plan(polygons, circles, home)


def write_site(tmp: Path, *, pixel_m: float = 2.0) -> tuple[Path, Path]:
    """Write the site's plan and a uniform prior with ``pixel_m`` pixels into ``tmp``."""
    plan = tmp / "site.plan"
    plan.write_text(json.dumps(site_plan()))
    n = int(np.ceil(260 / pixel_m))
    h = np.ones((n, n), np.float32)
    x0, y1 = ORIGIN[0] - 20, ORIGIN[1] + 240
    raster = GeoRaster(h, Affine(pixel_m, 0, x0, 0, -pixel_m, y1), CRS)
    return plan, write_geotiff(tmp / "prior.tif", raster)
