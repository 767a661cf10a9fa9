from __future__ import annotations

import json

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from lmpath.demo import Town
from lmpath.geo.area import build_search_area
from lmpath.vocabulary import SurfaceClass as C
from tests.demo.helpers import bounds, plan_file


def test_plan_structure(town: Town) -> None:
    plan = json.loads(json.dumps(town.plan, allow_nan=False))  # plain JSON, no NaN
    assert plan["fileType"] == "Plan" and plan["version"] == 1
    fence = plan["geoFence"]
    assert fence["version"] == 2
    incl = [p for p in fence["polygons"] if p["inclusion"]]
    excl = [p for p in fence["polygons"] if not p["inclusion"]]
    circles = [c for c in fence["circles"] if not c["inclusion"]]
    assert len(incl) == 1 and len(excl) >= 1 and len(circles) >= 1
    assert all(len(p["polygon"]) >= 3 for p in fence["polygons"])
    m = plan["mission"]
    assert m["version"] == 2 and m["items"] == [] and m["firmwareType"] == 12
    assert m["vehicleType"] == 2 and len(m["plannedHomePosition"]) == 3
    assert plan["rallyPoints"] == {"points": [], "version": 2}


def test_plan_builds_a_search_area_inside_the_image(town: Town) -> None:
    area = build_search_area(plan_file(town.plan))
    assert area.frame.crs == town.image.crs
    minx, miny, maxx, maxy = bounds(town.image)
    image = shapely.box(minx, miny, maxx, maxy)
    assert image.buffer(-10.0).contains(area.fence)
    assert area.fence.area > 0.6 * image.area
    assert len(area.no_fly) == 2
    launch = Point(area.launch_xy)
    assert area.area.contains(launch)
    assert all(nf.distance(launch) > 10.0 for nf in area.no_fly)


def test_no_fly_zones_sit_over_buildings_or_a_helipad(town: Town) -> None:
    area = build_search_area(plan_file(town.plan))
    cls = town.classes
    centres = cls.pixel_centers()
    flat = cls.data.ravel()
    polygon, circle = area.no_fly  # polygons first, then circles
    inside = shapely.contains_xy(polygon, centres[:, 0], centres[:, 1])
    assert (flat[inside] == C.BUILDING).mean() > 0.1, town.layout
    inside = shapely.contains_xy(circle, centres[:, 0], centres[:, 1])
    # A roof helipad (grid, suburb) or a paved pad on a lawn (industrial).
    assert np.isin(flat[inside], [C.BUILDING, C.PARKING]).mean() > 0.1, town.layout
    assert isinstance(polygon, Polygon)


def test_launch_is_on_open_ground(town: Town) -> None:
    area = build_search_area(plan_file(town.plan))
    r, c = town.classes.xy_to_rowcol(area.launch_xy.reshape(1, 2))
    assert town.classes.data[r[0], c[0]] in (C.GRASS, C.PARKING, C.BARE, C.ROAD)
    assert np.isfinite(area.launch_xy).all()
