from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from lmpath.errors import ConfigError, PlanFileError
from lmpath.geo.area import build_search_area, zone_geometry
from lmpath.geo.frame import LocalFrame
from lmpath.mission import PlanFile, Zone, read_plan

FRAME = LocalFrame.for_lonlat(8.545, 47.397)
ORIGIN = FRAME.to_local([[8.545, 47.397]])[0]


def ll(x: float, y: float) -> np.ndarray:
    """(lon, lat) of the point (x, y) metres east/north of ORIGIN."""
    return FRAME.to_wgs84(ORIGIN + np.array([[x, y]]))[0]


def rect(x0: float, y0: float, x1: float, y1: float, *, inclusion: bool) -> Zone:
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)
    return Zone(inclusion, polygon_lonlat=FRAME.to_wgs84(ORIGIN + corners))


def circle(x: float, y: float, r: float, *, inclusion: bool) -> Zone:
    return Zone(inclusion, center_lonlat=ll(x, y), radius_m=r)


FIELD = rect(0, 0, 300, 200, inclusion=True)


def plan(*zones: Zone, home: tuple[float, float] = (10, 10), path: Path | None = None) -> PlanFile:
    return PlanFile(zones=zones, home_lonlat=ll(*home), path=path)


def test_area_is_fence_minus_no_fly() -> None:
    area = build_search_area(
        plan(
            FIELD, rect(100, 50, 150, 100, inclusion=False), circle(250, 150, 20, inclusion=False)
        ),
        frame=FRAME,
    )
    assert area.fence.area == pytest.approx(300 * 200, rel=1e-6)
    expected = 300 * 200 - 50 * 50 - math.pi * 20**2
    assert area.area.area == pytest.approx(expected, rel=1e-3)
    assert len(area.no_fly) == 2
    np.testing.assert_allclose(area.launch_xy, ORIGIN + np.array([10, 10]), atol=1e-6)


def test_default_frame_is_the_utm_zone() -> None:
    area = build_search_area(plan(FIELD))
    assert area.frame.crs == "EPSG:32632"
    assert area.area.area == pytest.approx(60_000, rel=1e-3)  # metres, not degrees


def test_inclusion_circle_area() -> None:
    area = build_search_area(plan(circle(0, 0, 100, inclusion=True), home=(0, 0)), frame=FRAME)
    assert area.area.area == pytest.approx(math.pi * 100**2, rel=5e-4)


def test_inclusion_zones_are_united() -> None:
    second = rect(250, 0, 450, 100, inclusion=True)  # overlaps FIELD by 50 x 100
    area = build_search_area(plan(FIELD, second), frame=FRAME)
    assert area.area.area == pytest.approx(60_000 + 20_000 - 5_000, rel=1e-6)


def test_no_inclusion_zone() -> None:
    with pytest.raises(PlanFileError, match="no inclusion polygon or circle"):
        build_search_area(plan())
    with pytest.raises(PlanFileError, match="no inclusion"):
        build_search_area(plan(rect(0, 0, 10, 10, inclusion=False)))


@pytest.mark.parametrize("inclusion", [True, False])
def test_self_intersecting_polygon(inclusion: bool) -> None:
    bow_tie = np.array([[0, 0], [100, 100], [100, 0], [0, 100]], dtype=float)
    zone = Zone(inclusion, polygon_lonlat=FRAME.to_wgs84(ORIGIN + bow_tie + 50))
    kind = "inclusion" if inclusion else "exclusion"
    with pytest.raises(PlanFileError, match=f"{kind} polygon is invalid.*Self-intersection"):
        build_search_area(plan(FIELD, zone), frame=FRAME)


def test_launch_outside_fence() -> None:
    with pytest.raises(PlanFileError, match=r"launch point .* is 50\.0 m outside"):
        build_search_area(plan(FIELD, home=(-50, 100)), frame=FRAME)


def test_launch_on_fence_edge_is_accepted() -> None:
    area = build_search_area(plan(FIELD, home=(-0.2, 100)), frame=FRAME)
    assert area.launch_xy[0] == pytest.approx(ORIGIN[0] - 0.2, abs=1e-6)


def test_launch_inside_no_fly_zone() -> None:
    zones = (FIELD, circle(200, 100, 30, inclusion=False), rect(20, 20, 80, 80, inclusion=False))
    with pytest.raises(PlanFileError, match=r"20\.0 m inside no-fly zone 2"):
        build_search_area(plan(*zones, home=(40, 50)), frame=FRAME)
    with pytest.raises(PlanFileError, match="inside no-fly zone 1"):
        build_search_area(plan(*zones, home=(200, 100)), frame=FRAME)


def test_launch_on_no_fly_edge_is_accepted() -> None:
    # Home on the edge the no-fly zone shares with the fence side, as QGC plans do.
    area = build_search_area(
        plan(FIELD, rect(50, 0, 100, 200, inclusion=False), home=(50, 100)), frame=FRAME
    )
    assert area.area.area == pytest.approx(50_000, rel=1e-6)


def test_launch_override() -> None:
    p = plan(FIELD, rect(0, 0, 50, 50, inclusion=False), home=(10, 10))  # home in the no-fly zone
    area = build_search_area(p, launch_lonlat=ll(200, 100), frame=FRAME)
    np.testing.assert_allclose(area.launch_xy, ORIGIN + np.array([200, 100]), atol=1e-6)
    # the user's --launch is at fault, not the plan
    with pytest.raises(ConfigError, match=r"^--launch point .* outside the inclusion fence of"):
        build_search_area(p, launch_lonlat=ll(400, 100), frame=FRAME)
    with pytest.raises(ConfigError, match=r"^--launch point .* inside no-fly zone 1"):
        build_search_area(p, launch_lonlat=ll(20, 20), frame=FRAME)
    with pytest.raises(PlanFileError, match="inside no-fly zone 1"):
        build_search_area(p, frame=FRAME)


def test_a_polygon_of_identical_vertices_says_so() -> None:
    same = Zone(True, polygon_lonlat=np.repeat(ll(0, 0)[None, :], 4, axis=0))
    with pytest.raises(PlanFileError, match="1 distinct vertex") as info:
        build_search_area(plan(same, home=(0, 0)), frame=FRAME)
    assert "vertex order" not in str(info.value)


def test_a_bow_tie_is_located_in_lat_lon() -> None:
    corners = np.array([[0, 0], [300, 200], [300, 0], [0, 200]], dtype=float)  # crossing at centre
    bow = Zone(True, polygon_lonlat=FRAME.to_wgs84(ORIGIN + corners))
    lon, lat = ll(150, 100)
    with pytest.raises(PlanFileError, match=rf"Self-intersection at lat {lat:.7f}, lon {lon:.7f}"):
        build_search_area(plan(bow), frame=FRAME)


@pytest.mark.parametrize(
    "cover",
    [rect(-10, -10, 310, 210, inclusion=False), circle(150, 100, 200, inclusion=False)],
    ids=["polygon", "circle"],
)
def test_no_fly_covers_the_whole_fence(cover: Zone) -> None:
    with pytest.raises(PlanFileError, match="cover the whole inclusion fence"):
        build_search_area(plan(FIELD, cover), frame=FRAME)


def test_no_fly_zones_together_cover_the_fence() -> None:
    halves = (rect(-1, -1, 151, 201, inclusion=False), rect(149, -1, 301, 201, inclusion=False))
    with pytest.raises(PlanFileError, match="cover the whole"):
        build_search_area(plan(FIELD, *halves), frame=FRAME)


def test_error_names_the_plan_file(tmp_path: Path) -> None:
    source = tmp_path / "field.plan"
    with pytest.raises(PlanFileError) as info:
        build_search_area(plan(FIELD, home=(-50, 100), path=source), frame=FRAME)
    assert str(info.value).startswith(f"{source}: ")


def test_zone_geometry_circle_radius() -> None:
    geom = zone_geometry(circle(0, 0, 40, inclusion=True), FRAME)
    assert geom.centroid.distance(geom.exterior) == pytest.approx(40, rel=1e-3)


def test_shared_plans_with_fences(shared_dir: Path) -> None:
    plans = shared_dir / "plans"
    avoid = build_search_area(read_plan(plans / "px4_multicopter_mission_geofence_avoid.plan"))
    assert len(avoid.no_fly) == 2 and 0 < avoid.area.area < avoid.fence.area
    mavros = build_search_area(read_plan(plans / "mavros_simple.plan"))
    assert mavros.no_fly == () and mavros.area.area == pytest.approx(mavros.fence.area)
    # Home on the edge shared by the inclusion and exclusion rectangles.
    rd = build_search_area(read_plan(plans / "qgc_ce_geofence_rd_134.plan"))
    assert rd.area.area == pytest.approx(rd.fence.area / 2, rel=1e-3)
    with pytest.raises(PlanFileError, match="no inclusion"):
        build_search_area(read_plan(plans / "qgc_simple_square.plan"))
