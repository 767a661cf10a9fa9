from __future__ import annotations

import numpy as np

from lmpath.demo.blueprint import Blueprint, Roof, parking_lot
from lmpath.demo.render import Grid, burn_classes, render_image
from lmpath.demo.texture import noise
from lmpath.vocabulary import SurfaceClass as C


def test_noise_has_unit_spread_and_is_seeded() -> None:
    a = noise(np.random.default_rng(0), (100, 120), 8)
    b = noise(np.random.default_rng(0), (100, 120), 8)
    assert a.shape == (100, 120) and abs(float(a.std()) - 1.0) < 1e-3
    np.testing.assert_array_equal(a, b)


def test_car_parks_differ_in_surface_brightness() -> None:
    bp = Blueprint(400.0, 60.0)
    centres = np.arange(25.0, 400.0, 50.0)
    for x in centres:
        parking_lot(bp, float(x), 30.0, 40.0, 40.0, 0.0)
    grid = Grid.for_blueprint(bp, 0.5)
    classes = burn_classes(bp, grid)
    img = render_image(bp, grid, classes, np.empty((0, 2)), np.empty(0), np.random.default_rng(2))
    cuts = [slice(int((x - 15) / 0.5), int((x + 15) / 0.5)) for x in centres]
    means = [img[40:80, c].mean() for c in cuts]
    assert all((classes[40:80, c] == C.PARKING).all() for c in cuts)
    assert np.std(means) > 4.0  # asphalt to concrete, not one grey


def test_some_gable_roofs_carry_solar_panels_on_the_sunny_slope() -> None:
    bp = Blueprint(600.0, 40.0)
    for i in range(40):
        bp.roofs.append(Roof(7.5 + 15 * i, 20.0, 12.0, 10.0, 0.0, (170, 90, 60), "gable", 7.0))
    grid = Grid.for_blueprint(bp, 0.5)
    img = render_image(
        bp, grid, burn_classes(bp, grid), np.empty((0, 2)), np.empty(0), np.random.default_rng(5)
    )
    south = img[42:48].astype(float)  # y 16-19 m: the south (sunny) slope
    north = img[32:38].astype(float)
    blue_south = (south[:, :, 2] > south[:, :, 0] + 15).any(axis=0)
    blue_north = (north[:, :, 2] > north[:, :, 0] + 15).any(axis=0)
    assert 0 < blue_south.mean() < 0.6 and not blue_north.any()
