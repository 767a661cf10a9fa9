from __future__ import annotations

import numpy as np
import pytest
import shapely

from lmpath.demo.blueprint import (
    Blueprint,
    Roof,
    parking_lot,
    rect,
    rotate_blueprint,
    scatter_trees,
)


@pytest.mark.parametrize("depth", [4.0, 7.0, 12.0, 16.0, 30.0, 47.0])
@pytest.mark.parametrize("angle", [0.0, 90.0, 33.0])
def test_parking_lot_stalls_and_lines_stay_inside(depth: float, angle: float) -> None:
    bp = Blueprint(200.0, 200.0)
    lot = parking_lot(bp, 100.0, 100.0, 40.0, depth, angle)
    assert all(lot.buffer(0.01).contains(line) for line in bp.paint)
    stalls = np.asarray(bp.stalls).reshape(-1, 3)
    if depth < 6.0:
        assert len(stalls) == 0
    else:
        assert len(stalls) >= 14
        assert shapely.contains_xy(lot, stalls[:, 0], stalls[:, 1]).all()


def test_scatter_trees_keeps_crowns_inside_the_region() -> None:
    bp = Blueprint(100.0, 100.0)
    region = shapely.box(10, 10, 60, 40)
    scatter_trees(bp, np.random.default_rng(0), region, 20, clump=0.5)
    t = bp.tree_array()
    assert 0 < len(t) <= 20
    discs = shapely.buffer(shapely.points(t[:, :2]), t[:, 2])
    assert shapely.within(discs, region.buffer(0.05)).all()


def test_rotation_keeps_sizes_and_turns_headings() -> None:
    bp = Blueprint(100.0, 80.0)
    bp.roofs.append(Roof(30.0, 40.0, 10.0, 6.0, 0.0, (1, 2, 3)))
    bp.stalls.append((30.0, 40.0, 10.0))
    bp.surfaces.append((rect(70.0, 40.0, 8.0, 4.0, 0.0), 2))  # type: ignore[arg-type]
    rot = rotate_blueprint(bp, 90.0)
    r = rot.roofs[0]
    assert (round(r.cx, 6), round(r.cy, 6), r.angle_deg) == (50.0, 20.0, 90.0)
    assert rot.stalls[0][2] == pytest.approx(100.0)
    assert rot.surfaces[0][0].area == pytest.approx(32.0)
