"""Tiny named planning fixtures: a square fence with a no-fly box, and a concave L-shaped fence."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box

from lmpath.geo.frame import LocalFrame
from lmpath.params import PlannerParams
from lmpath.planning import PlanningProblem, build_problem
from lmpath.types import SearchArea, Waypoints

FRAME = LocalFrame("EPSG:32633")


def make_area(
    fence: Polygon, no_fly: tuple[Polygon, ...], launch: tuple[float, float]
) -> SearchArea:
    area = fence.difference(shapely.union_all(list(no_fly))) if no_fly else fence
    return SearchArea(FRAME, fence, no_fly, area, np.array(launch, dtype=float))


def grid_waypoints(area: SearchArea, step: float, seed: int = 0) -> Waypoints:
    """Lattice points inside the area with smooth random probabilities."""
    import shapely

    x0, y0, x1, y1 = area.fence.bounds
    xs, ys = np.meshgrid(np.arange(x0 + step / 2, x1, step), np.arange(y0 + step / 2, y1, step))
    pts = np.column_stack([xs.ravel(), ys.ravel()])
    pts = pts[shapely.contains_xy(area.area, pts[:, 0], pts[:, 1])]
    rng = np.random.default_rng(seed)
    p = rng.gamma(0.7, size=len(pts))
    return Waypoints(pts, p / p.sum(), FRAME.crs)


@pytest.fixture
def square_area() -> SearchArea:
    """300 m square, a 100 m no-fly box in the middle, launch at the south-west corner."""
    return make_area(box(0, 0, 300, 300), (box(100, 100, 200, 200),), (0.0, 0.0))


@pytest.fixture
def l_area() -> SearchArea:
    """Concave L: 300 x 300 minus the north-east 200 x 200 quarter, launch at the west end."""
    fence = Polygon([(0, 0), (300, 0), (300, 100), (100, 100), (100, 300), (0, 300)])
    return make_area(fence, (), (5.0, 5.0))


def problem_for(area: SearchArea, step: float = 40.0, **kw: object) -> PlanningProblem:
    params = PlannerParams(**kw)  # type: ignore[arg-type]
    return build_problem(
        grid_waypoints(area, step),
        area,
        params,
        speed_m_s=10.0,
        line_spacing_m=40.0,
        footprint_m=(40.0, 30.0),
    )


@pytest.fixture
def square_problem(square_area: SearchArea) -> PlanningProblem:
    return problem_for(square_area)


@pytest.fixture
def l_problem(l_area: SearchArea) -> PlanningProblem:
    return problem_for(l_area)
