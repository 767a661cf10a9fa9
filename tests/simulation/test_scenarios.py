from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lmpath.errors import SimulationError
from lmpath.geo.frame import LocalFrame
from lmpath.raster_io import read_geotiff
from lmpath.simulation.scenarios import pick_targets, potsdam_scenario, write_scenario
from lmpath.simulation.targets import load_target_points


def test_pick_targets_without_then_with_replacement_and_seeded() -> None:
    c = np.column_stack([np.arange(20.0), np.zeros(20)])
    some = pick_targets(c, 20, rng=3)
    assert sorted(some[:, 0].tolist()) == c[:, 0].tolist()
    many = pick_targets(c, 500, rng=3)
    assert set(many[:, 0].tolist()) <= set(c[:, 0].tolist()) and len(many) == 500
    np.testing.assert_array_equal(many, pick_targets(c, 500, rng=3))
    with pytest.raises(SimulationError, match="no candidate"):
        pick_targets(np.zeros((0, 2)), 3, rng=0)
    with pytest.raises(SimulationError, match=">= 1"):
        pick_targets(c, 0, rng=0)


def test_potsdam_scenario_is_georeferenced_with_its_four_cars(shared_dir: Path) -> None:
    s = potsdam_scenario(shared_dir)
    assert s.image.data.shape == (512, 512, 3) and s.image.pixel_size == (0.05, 0.05)
    assert s.image.crs == "EPSG:32633"
    assert len(s.candidates_xy) == 4
    assert s.classes is not None
    rows, cols = s.classes.xy_to_rowcol(s.candidates_xy)
    assert (s.classes.data[rows, cols] == 5).all()  # each centroid lies on its car
    fence = s.plan["geoFence"]["polygons"][0]
    assert fence["inclusion"] and len(fence["polygon"]) == 4


def test_potsdam_scenario_missing_folder_names_it(tmp_path: Path) -> None:
    with pytest.raises(SimulationError, match="no such image") as err:
        potsdam_scenario(tmp_path)
    assert "pseudo_potsdam_dataset" in str(err.value)


def test_write_scenario_round_trips(shared_dir: Path, tmp_path: Path) -> None:
    s = potsdam_scenario(shared_dir)
    files = write_scenario(s, tmp_path)
    assert json.loads(files.plan.read_text())["fileType"] == "Plan"
    back = read_geotiff(files.image)
    np.testing.assert_array_equal(back.data, s.image.data)
    cars = load_target_points(files.cars, LocalFrame(s.image.crs))
    np.testing.assert_allclose(cars, s.candidates_xy, atol=1e-3)
    assert files.classes is not None and read_geotiff(files.classes).data.max() == 5


def test_town_scenario_keeps_the_towns_cars_and_plan() -> None:
    from lmpath.demo import make_town
    from lmpath.simulation.scenarios import town_scenario

    s = town_scenario(1, layout="suburb", size_m=(300.0, 200.0), gsd_m=1.0)
    town = make_town(1, layout="suburb", size_m=(300.0, 200.0), gsd_m=1.0)
    assert s.name == "town-suburb-s1"
    np.testing.assert_array_equal(s.candidates_xy, town.cars_xy)
    assert s.plan == town.plan and s.classes is not None
    assert str(len(town.cars_xy)) in s.notes
