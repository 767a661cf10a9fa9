from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings

from lmpath.planning.visibility import TravelGraph
from lmpath.types import SearchArea
from lmpath.waypoints.placement import INSET_M
from tests.fences import Site, random_site, sites


def test_leg_through_the_box_is_blocked_and_routed_around(square_area: SearchArea) -> None:
    g = TravelGraph(square_area, 5.0)
    a, b = np.array([50.0, 150.0]), np.array([250.0, 150.0])
    assert not g.clear(a[None], b[None])[0]
    length, corners = g.path(a, b)
    assert len(corners) == 2
    poly = shapely.linestrings(np.vstack([a, corners, b]))
    assert not poly.intersects(square_area.no_fly[0])
    assert poly.distance(square_area.no_fly[0]) >= 5.0 - 1e-6
    assert length == pytest.approx(poly.length)
    assert length > 200.0


def test_clear_leg_costs_its_straight_length(square_area: SearchArea) -> None:
    g = TravelGraph(square_area, 5.0)
    length, corners = g.path(np.array([20.0, 20.0]), np.array([280.0, 40.0]))
    assert len(corners) == 0
    assert length == pytest.approx(np.hypot(260, 20))


def test_leg_grazing_the_margin_is_blocked(square_area: SearchArea) -> None:
    g = TravelGraph(square_area, 5.0)
    # passes 3 m south of the box: inside the 5 m margin, though outside the zone
    assert not g.clear(np.array([[50.0, 97.0]]), np.array([[250.0, 97.0]]))[0]
    assert g.clear(np.array([[50.0, 90.0]]), np.array([[250.0, 90.0]]))[0]


def test_waypoint_inside_the_margin_is_still_reachable(square_area: SearchArea) -> None:
    g = TravelGraph(square_area, 5.0)
    near = np.array([150.0, 98.0])  # 2 m from the zone
    assert g.inside_margin(near[None])[0]
    length, _ = g.path(np.array([150.0, 20.0]), near)
    assert length == pytest.approx(78.0)
    # its legs may stay in the margin only on the stretch that starts at it
    assert g.clear(near[None], np.array([[280.0, 98.0]]))[0]
    assert not g.clear(np.array([[20.0, 97.0]]), np.array([[280.0, 97.0]]))[0]


def test_concave_fence_routes_via_the_inner_corner(l_area: SearchArea) -> None:
    g = TravelGraph(l_area, 5.0)
    a, b = np.array([50.0, 250.0]), np.array([250.0, 50.0])
    assert not g.clear(a[None], b[None])[0]
    length, corners = g.path(a, b)
    assert len(corners) == 1
    assert np.allclose(corners[0], [100 - 6.0, 100 - 6.0])
    path = shapely.linestrings(np.vstack([a, corners, b]))
    assert path.within(l_area.fence)
    assert length == pytest.approx(path.length)


def test_launch_on_the_fence_corner_reaches_inside(square_area: SearchArea) -> None:
    g = TravelGraph(square_area, 5.0)
    assert g.inside_margin(square_area.launch_xy[None])[0]
    assert g.clear(square_area.launch_xy[None], np.array([[250.0, 30.0]]))[0]


def test_leg_grazing_the_fence_margin_is_blocked(l_area: SearchArea) -> None:
    g = TravelGraph(l_area, 5.0)
    # passes 1.3 m from the L's inner corner (100, 100), then 11 m from it
    assert not g.clear(np.array([[90.0, 200.0]]), np.array([[103.0, 50.0]]))[0]
    assert g.clear(np.array([[80.0, 200.0]]), np.array([[93.0, 50.0]]))[0]


def _unreached_share(site: Site, n: int = 400) -> tuple[float, int]:
    """Share of ``n`` points drawn in the reachable region (as inset as photo points) that
    the travel graph finds no clear path to from the launch, and the points drawn."""
    g = TravelGraph(site.area, site.margin_m)
    region = g.reachable_region().buffer(-INSET_M)
    if region.is_empty:
        return 0.0, 0
    rng = np.random.default_rng(site.seed)
    x0, y0, x1, y1 = region.bounds
    pts = rng.uniform([x0, y0], [x1, y1], (40 * n, 2))
    pts = pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])][:n]
    legs = g.blocked_legs(np.vstack([site.area.launch_xy[None], pts]))
    unreached = (legs.i == 0) & ~np.isfinite(legs.length)
    return float(unreached.sum()) / max(len(pts), 1), len(pts)


def test_a_launch_inside_the_margin_reaches_all_of_a_free_part_it_sees_one_point_of() -> None:
    # issue 11: the launch sits inside the fence margin, 15 m from a small free triangle; it
    # sees the triangle's representative point straight (so reachable_region keeps it) but not
    # every point of it, and no corner lies there to route by: 7 of its 16 photo points were
    # dropped with their ground. The entry node makes the graph route through the part.
    site = random_site(64, 15.0)
    g = TravelGraph(site.area, site.margin_m)
    assert g.inside_margin(site.area.launch_xy[None])[0]
    share, n = _unreached_share(site)
    assert n > 100
    assert share == 0.0, f"{share:.1%} of {n} points of the reachable region are unreachable"
    # the paths are clear leg by leg
    far = g.reachable_region().buffer(-INSET_M).representative_point()
    _, corners = g.path(site.area.launch_xy, np.array([far.x, far.y]))
    pts = np.vstack([site.area.launch_xy, corners, [far.x, far.y]])
    assert g.clear(pts[:-1], pts[1:]).all()


def test_a_zone_corner_poking_into_another_zones_margin_still_routes() -> None:
    # found by the property test below: two zones' grown corners each fall inside the other's
    # margin (so neither is a corner node), yet the free space turns there; 3 of 400 points of
    # a pocket behind them had no path. The tip nodes just inside the free space route there.
    share, n = _unreached_share(random_site(784544668))
    assert n > 100
    assert share == 0.0, f"{share:.1%} of {n} points of the reachable region are unreachable"


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sites())
def test_every_point_of_the_reachable_region_has_a_clear_path_from_the_launch(site: Site) -> None:
    share, n = _unreached_share(site)
    assert share == 0.0, f"{share:.1%} of {n} points of the reachable region are unreachable"


@pytest.mark.slow
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sites())
def test_every_point_of_the_reachable_region_has_a_clear_path_from_the_launch_many(
    site: Site,
) -> None:
    share, n = _unreached_share(site)
    assert share == 0.0, f"{share:.1%} of {n} points of the reachable region are unreachable"
