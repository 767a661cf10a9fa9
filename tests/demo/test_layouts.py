"""One invariant checker that every layout's blueprint must pass."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from lmpath.demo.blueprint import Blueprint
from lmpath.demo.layouts import LAYOUTS
from lmpath.errors import ConfigError
from lmpath.vocabulary import SurfaceClass as C


def check_blueprint(bp: Blueprint) -> None:
    """Roofs clear of streets and of each other, crowns clear of streets and roofs, spots on paving."""
    image = bp.bounds()
    roads = bp.road_union()
    roofs = np.array([r.footprint() for r in bp.roofs], dtype=object)
    roofs = roofs[shapely.intersects(roofs, image)]
    assert len(roofs) > 0
    assert (shapely.area(shapely.intersection(roofs, roads)) < 0.5).all(), "a roof on a street"
    tree = shapely.STRtree(roofs)
    a, b = tree.query(roofs, predicate="intersects")
    pairs = a < b
    overlap = shapely.area(shapely.intersection(roofs[a[pairs]], roofs[b[pairs]]))
    assert (overlap < 0.5).all(), "roofs overlap"
    t = bp.tree_array()
    if len(t):
        crowns = shapely.buffer(shapely.points(t[:, :2]), t[:, 2])
        hard = shapely.union_all([roads, *roofs])
        assert (shapely.area(shapely.intersection(crowns, hard)) < 0.5).all(), (
            "a tree on a street/roof"
        )
    paved = shapely.union_all([g for g, c in bp.surfaces if c == C.PARKING])
    for spots in (bp.stalls, bp.driveways):
        s = np.asarray(spots, np.float64).reshape(-1, 3)
        assert shapely.intersects(shapely.points(s[:, :2]), paved.buffer(0.01)).all()
    assert bp.no_fly_polygon is not None and bp.helipad is not None


@pytest.mark.parametrize("name", LAYOUTS.names())
@pytest.mark.parametrize("seed", range(3))
def test_every_layout_passes_the_checker(name: str, seed: int) -> None:
    bp = LAYOUTS.get(name)(np.random.default_rng(seed), 600.0, 400.0)
    check_blueprint(bp)
    assert len(bp.stalls) >= 50 and len(bp.driveways) >= 9  # room for the default town's cars


def test_registry_names_and_unknown_layout() -> None:
    assert LAYOUTS.names() == ("grid", "industrial", "suburb")
    with pytest.raises(ConfigError, match="grid, industrial, suburb"):
        LAYOUTS.get("downtown")
