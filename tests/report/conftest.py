"""A small but complete report context, built by hand (no pipeline)."""

from __future__ import annotations

import numpy as np
import pytest
from affine import Affine
from shapely.geometry import Point, box

from lmpath.report.context import ReportContext
from lmpath.simulation import compare, sample_from_density, simulate
from lmpath.types import GeoRaster, Route

CRS = "EPSG:32633"


def _route(name: str, wp: np.ndarray, order: np.ndarray) -> Route:
    path = np.vstack([[5.0, 5.0], wp[order], [5.0, 5.0]])
    flags = np.r_[False, np.ones(len(order), bool), False]
    return Route(name, order, path, flags, np.zeros(len(wp)), 0.0, 0.0)


@pytest.fixture(scope="session")
def report_context() -> ReportContext:
    rng = np.random.default_rng(0)
    t = Affine(1, 0, 0, 0, -1, 200)
    yy, xx = np.mgrid[0:200, 0:200]
    heat = np.exp(-((xx - 140) ** 2 + (yy - 60) ** 2) / 900.0)
    heat /= heat.sum()
    image = GeoRaster((rng.random((200, 200, 3)) * 80 + 90).astype(np.uint8), t, CRS)
    heatmap = GeoRaster(heat, t, CRS)
    xs = np.arange(10.0, 200, 20)
    wp = np.array([[x, y] for y in xs for x in xs])
    r, c = heatmap.xy_to_rowcol(wp)
    p = heat[r, c] / heat[r, c].sum()
    routes = {
        "min-time": _route("min-time", wp, np.argsort(-p)),
        "coverage-tsp": _route("coverage-tsp", wp, np.arange(len(wp))),
    }
    targets = sample_from_density(heatmap, 300, rng=1)
    sims = {
        k: simulate(v, targets, speed_m_s=10.0, footprint_m=(20, 20)) for k, v in routes.items()
    }
    comp = compare(sims, baseline="coverage-tsp", n_boot=200)
    mt = routes["min-time"]
    return ReportContext(
        title="Test report <&>",
        target="car",
        crs=CRS,
        image=image,
        heatmap=heatmap,
        fence=box(0, 0, 200, 200),
        no_fly=(Point(60, 140).buffer(20),),
        launch_xy=np.array([5.0, 5.0]),
        waypoints_xy=wp,
        waypoints_p=p,
        route_path_xy=mt.path_xy,
        route_is_waypoint=mt.path_is_waypoint,
        route_planner="min-time",
        labels=({"label": "parking lot", "weight": 0.9, "rationale": "cars park there"},),
        labels_source="offline",
        comparison=comp.to_dict(),
        found_times={k: v.times_s for k, v in sims.items()},
        found_distances={k: v.distance_m for k, v in sims.items()},
        key_numbers={"expected_time_s": 123.4, "path_length_m": 4567.0, "n_waypoints": len(wp)},
        stage_seconds={"waypoints": 0.1, "planning": 1.5},
        attribution="Imagery: synthetic test pattern",
        notes=("300 targets drawn from the heatmap.",),
    )
