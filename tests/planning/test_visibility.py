from __future__ import annotations

import numpy as np
import pytest
import shapely

from lmpath.planning.visibility import TravelGraph
from lmpath.types import SearchArea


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
