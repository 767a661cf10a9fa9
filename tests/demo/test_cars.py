from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lmpath.demo import Town
from lmpath.demo.cars import SHARES, car_count, kerb_slots, place_cars, quotas
from lmpath.demo.layouts import LAYOUTS
from lmpath.demo.render import Grid, burn_classes, car_polygons
from lmpath.vocabulary import SurfaceClass as C


def test_count_is_proportional_to_area() -> None:
    assert car_count(600.0, 400.0) == 90
    assert car_count(1200.0, 800.0) == 360
    assert car_count(200.0, 200.0) == 15


@pytest.mark.parametrize("n", [8, 15, 90, 361])
def test_quotas_follow_the_rule(n: int) -> None:
    q = quotas(n)
    assert sum(q.values()) == n
    for kind, share in SHARES[:-1]:
        assert abs(q[kind] - share * n) <= 0.5


def test_placement_shares_match_the_documented_rule(town: Town) -> None:
    n = len(town.cars_xy)
    kinds, counts = np.unique(town.car_placement, return_counts=True)
    got = dict(zip(kinds.tolist(), counts.tolist(), strict=True))
    for kind, share in SHARES:
        assert abs(got.get(kind, 0) / n - share) <= 0.02, (town.layout, got)


def test_context_matches_placement(town: Town) -> None:
    ctx, kind = town.car_context, town.car_placement
    assert (ctx[kind == "parking"] == C.PARKING).all()
    assert (ctx[kind == "kerb"] == C.ROAD).all()
    assert np.isin(ctx[kind == "driveway"], [C.PARKING, C.ROAD]).all()
    assert np.isin(ctx[kind == "other"], [C.GRASS, C.BARE]).all()
    share_paved = np.isin(ctx, [C.PARKING, C.ROAD]).mean()
    assert share_paved >= 0.93


def test_no_car_touches_a_building_water_or_tree(town: Town) -> None:
    from rasterio.features import rasterize

    bodies, _ = car_polygons(town.cars_xy, town.car_heading_deg)
    ids = rasterize(
        [(b, i + 1) for i, b in enumerate(bodies)],
        town.classes.data.shape,
        transform=town.classes.transform,
        dtype="int32",
        all_touched=False,
    )
    under = town.classes.data[ids > 0]
    assert len(np.unique(ids)) - 1 == len(bodies)  # each car covers pixels of its own
    assert not np.isin(under, [C.BUILDING, C.WATER, C.TREES]).any()


def test_cars_do_not_overlap(town: Town) -> None:
    xy = town.cars_xy
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    assert d.min() > 1.8  # side by side in neighbouring stalls is 2.5 m


def test_kerb_cars_are_aligned_with_their_street() -> None:
    rng = np.random.default_rng(4)
    bp = LAYOUTS.get("grid")(rng, 400.0, 300.0)
    slots = kerb_slots(bp)
    assert len(slots) > 50
    grid = Grid.for_blueprint(bp, 0.5)
    cars = place_cars(bp, grid, burn_classes(bp, grid), np.random.default_rng(0), 90)
    kerb = cars.placement == "kerb"
    import shapely

    lines = [r.centre for r in bp.roads]
    for (x, y), h in zip(cars.xy[kerb], cars.heading[kerb], strict=True):
        p = shapely.Point(x, y)
        line = min(lines, key=p.distance)
        s = line.project(p)
        a, b = line.interpolate(max(s - 1, 0)), line.interpolate(s + 1)
        road_dir = np.degrees(np.arctan2(b.y - a.y, b.x - a.x))
        off = (h - road_dir) % 180.0
        assert min(off, 180.0 - off) < 2.0


def test_same_generator_same_cars() -> None:
    bp = LAYOUTS.get("grid")(np.random.default_rng(9), 300.0, 200.0)
    grid = Grid.for_blueprint(bp, 0.5)
    classes = burn_classes(bp, grid)
    a = place_cars(bp, grid, classes, np.random.default_rng(1), 30)
    b = place_cars(bp, grid, classes, np.random.default_rng(1), 30)
    c = place_cars(bp, grid, classes, np.random.default_rng(2), 30)
    np.testing.assert_array_equal(a.xy, b.xy)
    assert not np.array_equal(a.xy, c.xy)


def test_shortfall_goes_to_other_with_a_warning(caplog: pytest.LogCaptureFixture) -> None:
    bp = LAYOUTS.get("grid")(np.random.default_rng(9), 300.0, 200.0)
    bp.driveways.clear()
    grid = Grid.for_blueprint(bp, 0.5)
    with caplog.at_level("WARNING", logger="lmpath"):
        cars = place_cars(bp, grid, burn_classes(bp, grid), np.random.default_rng(1), 40)
    assert "driveway" in caplog.text
    assert (
        len(cars.xy) == 40
        and (cars.placement == "other").sum() == quotas(40)["other"] + quotas(40)["driveway"]
    )


@given(st.integers(min_value=8, max_value=20_000))
def test_quotas_property(n: int) -> None:
    q = quotas(n)
    assert sum(q.values()) == n and min(q.values()) >= 0
    for kind, share in SHARES[:-1]:
        assert abs(q[kind] - share * n) <= 0.5
    assert abs(q["other"] - SHARES[-1][1] * n) <= 1.5
