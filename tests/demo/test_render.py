from __future__ import annotations

import numpy as np

from lmpath.demo import Town
from lmpath.demo.blueprint import Blueprint, Roof
from lmpath.demo.layouts import LAYOUTS
from lmpath.demo.render import Grid, burn_classes, render_image
from lmpath.vocabulary import SurfaceClass as C


def _mean(town: Town, cls: C) -> np.ndarray:
    return town.image.data[town.classes.data == cls].astype(float).mean(axis=0)


def test_class_colours_are_consistent_with_the_image(town: Town) -> None:
    grass, road, park = _mean(town, C.GRASS), _mean(town, C.ROAD), _mean(town, C.PARKING)
    water, trees, bare = _mean(town, C.WATER), _mean(town, C.TREES), _mean(town, C.BARE)
    assert grass[1] > road[1] + 20 and grass[1] > grass[0] and grass[1] > grass[2]
    assert trees[1] > trees[2] and trees.sum() < grass.sum()  # darker green
    assert park.sum() > road.sum()  # lots are lighter than streets
    assert water[2] > water[0] + 20  # blue-green
    assert bare[0] > bare[2] + 30  # tan


def _local_texture(town: Town, cls: C) -> float:
    """Mean absolute difference between horizontal neighbours that are both of class ``cls``."""
    img = town.image.data.astype(float)
    both = (town.classes.data[:, 1:] == cls) & (town.classes.data[:, :-1] == cls)
    return float(np.abs(img[:, 1:] - img[:, :-1]).sum(axis=2)[both].mean())


def test_textures_are_not_flat(town: Town) -> None:
    img = town.image.data.astype(float)
    for cls in (C.ROAD, C.GRASS, C.TREES):
        sd = img[town.classes.data == cls].std(axis=0)
        assert (sd > 3).all(), (cls, sd)
    assert _local_texture(town, C.WATER) < 0.6 * _local_texture(town, C.GRASS)  # water is smooth
    assert _local_texture(town, C.TREES) > _local_texture(town, C.GRASS)  # leafy crowns


def test_cars_show_in_the_image() -> None:
    rng = np.random.default_rng(3)
    bp = LAYOUTS.get("grid")(rng, 300.0, 200.0)
    grid = Grid.for_blueprint(bp, 0.5)
    classes = burn_classes(bp, grid)
    xy = np.array([[150.0, 100.0], [60.0, 40.0]])
    heading = np.array([0.0, 90.0])
    with_cars = render_image(bp, grid, classes, xy, heading, np.random.default_rng(1))
    without = render_image(bp, grid, classes, xy[:0], heading[:0], np.random.default_rng(1))
    rows = np.floor((grid.height * 0.5 - xy[:, 1]) / 0.5).astype(int)
    cols = np.floor(xy[:, 0] / 0.5).astype(int)
    diff = np.abs(with_cars.astype(int) - without.astype(int))
    changed = [
        (diff[r - 1 : r + 2, c - 1 : c + 2].sum(axis=2) > 30).mean()
        for r, c in zip(rows, cols, strict=True)
    ]
    assert min(changed) > 0.5


def test_gable_roofs_have_a_lit_and_a_shaded_slope() -> None:
    bp = Blueprint(60.0, 60.0)
    bp.roofs.append(Roof(30.0, 30.0, 30.0, 14.0, 0.0, (170, 90, 60), "gable", 8.0))
    bp.no_fly_polygon = None
    grid = Grid.for_blueprint(bp, 0.5)
    classes = burn_classes(bp, grid)
    img = render_image(bp, grid, classes, np.empty((0, 2)), np.empty(0), np.random.default_rng(0))
    south = img[62:70, 40:80].astype(float).mean()  # rows below the ridge (y < 30)
    north = img[50:58, 40:80].astype(float).mean()
    assert south > north + 15  # sun in the south


def test_bulk_mappings_match_shapely_geojson() -> None:
    import json

    import shapely

    from lmpath.demo.render import _mappings

    geoms = np.array(
        [
            shapely.box(0, 0, 2, 1),
            shapely.LineString([(0, 0), (1, 1), (2, 0)]),
            shapely.box(0, 0, 5, 5).difference(shapely.box(1, 1, 2, 2)),  # a hole: slow path
            shapely.box(0, 0, 1, 1).exterior,  # a ring: slow path
        ],
        dtype=object,
    )
    got = _mappings(geoms)
    for g, m in zip(geoms, got, strict=True):
        assert shapely.from_geojson(json.dumps(m)).equals(
            g if g.geom_type != "LinearRing" else shapely.LineString(g.coords)
        )
