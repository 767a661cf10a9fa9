from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import Point, box

from lmpath.errors import ConfigError, PlanningError
from lmpath.params import PlannerParams
from lmpath.planning import build_problem
from lmpath.types import SearchArea, Waypoints

from .conftest import FRAME, grid_waypoints, make_area


def _build(area: SearchArea, wp: Waypoints, **kw: float) -> object:
    return build_problem(
        wp, area, PlannerParams(**kw), speed_m_s=5.0, line_spacing_m=30.0, footprint_m=(30.0, 20.0)
    )


def test_time_matrix_follows_the_travel_model(square_area: SearchArea) -> None:
    wp = grid_waypoints(square_area, 60.0)
    pr = _build(square_area, wp, dwell_s=2.0, turn_penalty_s=1.5)
    assert pr.nodes_xy.shape == (len(wp) + 1, 2)
    assert np.allclose(pr.nodes_xy[0], square_area.launch_xy)
    d, t = pr.dist_m, pr.time_s
    assert np.allclose(d, d.T)
    # from launch: no dwell, no turn unless the leg has corners
    straight = np.array([len(pr.leg_points(0, j)) == 0 for j in range(1, len(wp) + 1)])
    assert np.allclose(t[0, 1:][straight], d[0, 1:][straight] / 5.0)
    i, j = 1, 2
    k = len(pr.leg_points(i, j))
    assert t[i, j] == pytest.approx(d[i, j] / 5.0 + 2.0 + 1.5 + 1.5 * k)
    assert np.all(np.diag(t) == 0)


def test_leg_points_reproduce_the_distance(square_area: SearchArea) -> None:
    pr = _build(square_area, grid_waypoints(square_area, 40.0))
    routed = 0
    for i in range(0, pr.m + 1, 3):
        for j in range(1, pr.m + 1, 5):
            pts = np.vstack([pr.nodes_xy[i], pr.leg_points(i, j), pr.nodes_xy[j]])
            assert np.sum(np.hypot(*np.diff(pts, axis=0).T)) == pytest.approx(pr.dist_m[i, j])
            back = np.vstack([pr.nodes_xy[j], pr.leg_points(j, i), pr.nodes_xy[i]])
            assert np.sum(np.hypot(*np.diff(back, axis=0).T)) == pytest.approx(pr.dist_m[i, j])
            routed += len(pts) > 2
    assert routed > 0


def test_unreachable_waypoint_is_dropped_and_none_reachable_is_an_error() -> None:
    fence = box(0, 0, 300, 300)
    ring = Point(150, 150).buffer(60).difference(Point(150, 150).buffer(40))
    area = make_area(fence, (ring,), (0.0, 0.0))
    wp = Waypoints(
        np.array([[20.0, 20.0], [150.0, 150.0], [280.0, 280.0]]),
        np.array([0.25, 0.5, 0.25]),
        FRAME.crs,
    )
    pr = _build(area, wp)
    assert pr.dropped.tolist() == [1]
    assert pr.waypoints.xy.tolist() == [[20.0, 20.0], [280.0, 280.0]]
    assert pr.waypoints.p.tolist() == [0.5, 0.5]
    assert np.isfinite(pr.dist_m).all() and pr.dist_m.shape == (3, 3)
    assert pr.leg_points(1, 2).shape[1] == 2  # the kept nodes still route round the ring
    pocket = Waypoints(np.array([[150.0, 150.0]]), np.array([1.0]), FRAME.crs)
    lon, lat = area.frame.to_wgs84(np.array([[150.0, 150.0]]))[0]
    # located in lat/lon, as the operator sees the map, not in the local frame's metres
    with pytest.raises(
        PlanningError, match=f"none of the 1 waypoint.*at lat {lat:.7f}, lon {lon:.7f}"
    ):
        _build(area, pocket)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"speed_m_s": 0.0}, "speed_m_s"),
        ({"line_spacing_m": -1.0}, "line_spacing_m"),
        ({"footprint_m": (0.0, 10.0)}, "footprint_m"),
    ],
)
def test_bad_camera_or_speed_is_a_config_error(
    square_area: SearchArea, kw: dict, match: str
) -> None:
    args: dict = {"speed_m_s": 5.0, "line_spacing_m": 30.0, "footprint_m": (30.0, 20.0)} | kw
    with pytest.raises(ConfigError, match=match):
        build_problem(grid_waypoints(square_area, 60.0), square_area, PlannerParams(), **args)
