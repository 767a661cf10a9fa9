from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box

from lmpath.planning import TravelGraph
from lmpath.waypoints.lattice import lattice_cells
from lmpath.waypoints.placement import footprints, place_photo_points
from tests.sites import site_area


def test_centre_in_a_zone_moves_to_the_point_that_sees_most_of_the_cell() -> None:
    area = box(0, 0, 60, 20)
    cells = lattice_cells(area, along_m=20, across_m=20, angle=0.0)
    reach = box(0, 0, 60, 20).difference(box(22, 0, 38, 20))  # the middle centre is not flyable
    pl = place_photo_points(cells, reach, (30.0, 30.0))  # photos larger than cells (overlap)
    assert pl.reachable.all() and pl.moved.tolist() == [False, True, False]
    x, y = pl.xy[1]
    assert not shapely.contains_xy(box(22, 0, 38, 20), x, y)
    # a 30 m footprint from just outside the 16 m gap reaches 13 m beyond its edge: the best
    # candidate sees (38 - 22 - 0.25 + ... ) most of the 20 m cell, and no candidate sees more
    best = pl.seen_share[1]
    grid = np.array([[u, 10.0] for u in np.linspace(0, 60, 241)])
    ok = shapely.contains_xy(reach.buffer(-0.25), grid[:, 0], grid[:, 1])
    brute = shapely.area(
        shapely.intersection(footprints(grid[ok], 0.0, (30.0, 30.0)), cells.pieces[1])
    )
    assert best >= brute.max() / 400.0 - 1e-9
    assert 0.5 < best < 1.0


def test_a_cell_no_reachable_point_sees_is_unreachable() -> None:
    area = box(0, 0, 100, 20)
    cells = lattice_cells(area, along_m=20, across_m=20, angle=0.0)
    pl = place_photo_points(cells, box(0, 0, 30, 20), (20.0, 20.0))
    # the photo footprint reaches 10 m past the flyable region (to x = 39.75): cells 0-1 are seen
    assert pl.reachable.tolist() == [True, True, False, False, False]
    assert np.isnan(pl.xy[2:]).all() and (pl.seen_share[2:] == 0).all()
    empty = place_photo_points(cells, Polygon(), (20.0, 20.0))
    assert not empty.reachable.any()


def test_site_photo_points_are_flyable_and_reachable() -> None:
    area = site_area()
    graph = TravelGraph(area, 5.0)
    reach = graph.reachable_region()
    # the pocket beyond the 8 m corridor is cut off at a 5 m margin
    assert not shapely.contains_xy(reach, 40.0, 200.0)
    assert shapely.contains_xy(reach, 40.0, 100.0)
    cells = lattice_cells(area.area, along_m=14.5, across_m=21.8)
    pl = place_photo_points(cells, reach, (21.8, 14.5))
    xy = pl.xy[pl.reachable]
    assert not graph.inside_margin(xy).any()
    d = graph.node_distances(np.vstack([area.launch_xy[None], xy]))[0]
    assert np.isfinite(d[0]).all()
    assert pl.moved.sum() > 0 and (~pl.reachable).sum() > 0


def test_a_launch_inside_the_margin_still_reaches_the_site() -> None:
    from dataclasses import replace

    area = replace(site_area(), launch_xy=np.array([15.0, 33.0]))  # 3 m from a zone
    graph = TravelGraph(area, 5.0)
    assert graph.inside_margin(area.launch_xy[None]).all()
    reach = graph.reachable_region()
    assert shapely.contains_xy(reach, 40.0, 100.0) and shapely.contains_xy(reach, 250.0, 60.0)


def test_a_moved_photo_gets_extra_points_until_the_seeable_part_is_covered() -> None:
    from lmpath.waypoints.cover import seeable_region

    # photos the size of the cells: from a moved point the middle cell's footprint sees part of
    # it; extra points on both sides of the gap see the rest that reachable photos can see
    area = box(0, 0, 60, 20)
    cells = lattice_cells(area, along_m=20, across_m=20, angle=0.0)
    reach = box(0, 0, 60, 20).difference(box(22, 0, 38, 20))
    pl = place_photo_points(cells, reach, (20.0, 20.0))
    assert pl.moved.tolist() == [False, True, False] and pl.seen_share[1] < 0.9
    mine = pl.photo_cell == 1
    assert mine.sum() >= 2 and np.allclose(pl.photo_xy[mine][0], pl.xy[1])
    seeable = seeable_region(reach.buffer(-0.25), 0.0, (20.0, 20.0)).intersection(area)
    target = cells.pieces[1].intersection(seeable)
    seen = shapely.union_all(footprints(pl.photo_xy[mine], 0.0, (20.0, 20.0)))
    assert target.difference(seen).area < 1e-6 * target.area
    # the grounds split the covered part of the piece without overlap
    g = pl.photo_ground[mine]
    assert sum(x.area for x in g) == pytest.approx(shapely.union_all(g).area)
    assert pl.covered_share[1] == pytest.approx(shapely.union_all(g).area / 400.0)
    assert pl.covered_share[1] > pl.seen_share[1]
    assert pl.whole.tolist() == [True, False, True]
