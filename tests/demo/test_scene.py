from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from lmpath.demo import LAYOUTS, TOWN_CRS, Town, cars_geojson, make_town, write_town
from lmpath.errors import ConfigError
from lmpath.geo.area import build_search_area
from lmpath.geo.frame import LocalFrame
from lmpath.raster_io import read_geotiff
from lmpath.vocabulary import SurfaceClass as C
from tests.demo.helpers import bounds, plan_file


def test_public_exports() -> None:
    import lmpath.demo as demo

    assert set(demo.__all__) >= {"make_town", "write_town", "Town", "LAYOUTS"}


def test_default_town_grid_and_crs(default_town: Town) -> None:
    img, cls = default_town.image, default_town.classes
    assert img.data.shape == (800, 1200, 3) and img.data.dtype == np.uint8
    assert cls.data.shape == (800, 1200) and cls.data.dtype == np.uint8
    assert img.crs == cls.crs == TOWN_CRS
    assert img.transform == cls.transform and img.pixel_size == (0.5, 0.5)
    assert img.transform.e < 0  # north up
    minx, miny, maxx, maxy = bounds(img)
    assert (maxx - minx, maxy - miny) == (600.0, 400.0)
    lon, lat = LocalFrame(TOWN_CRS).to_wgs84([[(minx + maxx) / 2, (miny + maxy) / 2]])[0]
    assert LocalFrame.for_lonlat(lon, lat).crs == TOWN_CRS  # a real place in that UTM zone
    assert 60 <= len(default_town.cars_xy) <= 120


def test_every_pixel_classed_and_all_classes_present(town: Town) -> None:
    present = set(np.unique(town.classes.data).tolist())
    assert present == {int(c) for c in C if c != C.BACKGROUND}, town.layout


def test_same_seed_same_town_other_seed_differs() -> None:
    a = make_town(11, size_m=(300.0, 250.0))
    b = make_town(11, size_m=(300.0, 250.0))
    c = make_town(12, size_m=(300.0, 250.0))
    np.testing.assert_array_equal(a.image.data, b.image.data)
    np.testing.assert_array_equal(a.classes.data, b.classes.data)
    np.testing.assert_array_equal(a.cars_xy, b.cars_xy)
    np.testing.assert_array_equal(a.car_context, b.car_context)
    assert a.plan == b.plan
    assert not np.array_equal(a.image.data, c.image.data)
    assert not np.array_equal(a.classes.data, c.classes.data)
    assert a.plan != c.plan


def test_written_files_are_byte_identical(tmp_path: Path) -> None:
    t = make_town(5, size_m=(250.0, 200.0), gsd_m=1.0)
    p1 = write_town(t, tmp_path / "a")
    p2 = write_town(make_town(5, size_m=(250.0, 200.0), gsd_m=1.0), tmp_path / "b")
    assert set(p1) == {"image", "classes", "cars", "plan", "map"}
    for key in p1:
        assert p1[key].read_bytes() == p2[key].read_bytes(), key
    assert sorted(f.name for f in (tmp_path / "a").iterdir()) == [
        "cars.geojson",
        "classes.tif",
        "demo.plan",
        "image.tif",
        "map.osm",
    ]  # no temporary files left behind


def test_write_town_roundtrip(tmp_path: Path) -> None:
    t = make_town(2, size_m=(300.0, 200.0), gsd_m=1.0)
    paths = write_town(t, tmp_path)
    img = read_geotiff(paths["image"])
    cls = read_geotiff(paths["classes"])
    np.testing.assert_array_equal(img.data, t.image.data)
    np.testing.assert_array_equal(cls.data, t.classes.data)
    assert img.crs == TOWN_CRS and img.transform == t.image.transform
    assert json.loads(paths["plan"].read_text()) == t.plan
    gj = json.loads(paths["cars"].read_text())
    assert gj["type"] == "FeatureCollection" and len(gj["features"]) == len(t.cars_xy)
    lonlat = np.array([f["geometry"]["coordinates"] for f in gj["features"]])
    back = t.frame.to_local(lonlat)
    assert np.abs(back - t.cars_xy).max() < 0.01
    names = [f["properties"]["context"] for f in gj["features"]]
    assert names == [C(int(c)).name.lower() for c in t.car_context]


def test_write_town_refuses_a_file_as_folder(tmp_path: Path) -> None:
    f = tmp_path / "x"
    f.write_text("not a folder")
    with pytest.raises(ConfigError, match="not a folder"):
        write_town(make_town(0, size_m=(200.0, 200.0), gsd_m=2.0), f)


def test_write_town_under_a_file_is_a_config_error(tmp_path: Path) -> None:
    f = tmp_path / "x"
    f.write_text("not a folder")
    with pytest.raises(ConfigError, match="cannot write"):
        write_town(make_town(0, size_m=(200.0, 200.0), gsd_m=2.0), f / "sub")


def test_unknown_layout_lists_choices() -> None:
    with pytest.raises(ConfigError) as err:
        make_town(0, layout="venice")
    msg = str(err.value)
    assert "venice" in msg
    for name in LAYOUTS.names():
        assert name in msg


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"seed": True}, "seed"),
        ({"size_m": (50.0, 400.0)}, "size_m"),
        ({"size_m": (600.0, math.nan)}, "size_m"),
        ({"size_m": (600.0,)}, "size_m"),
        ({"size_m": "big"}, "size_m"),
        ({"gsd_m": 0.0}, "gsd_m"),
        ({"gsd_m": math.inf}, "gsd_m"),
        ({"size_m": (4000.0, 4000.0), "gsd_m": 0.1}, "pixels"),
    ],
)
def test_bad_arguments_are_config_errors(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        make_town(**kwargs)  # type: ignore[arg-type]


def test_cars_geojson_points_lie_in_the_image(default_town: Town) -> None:
    gj = cars_geojson(default_town)
    lonlat = np.array([f["geometry"]["coordinates"] for f in gj["features"]])
    xy = default_town.frame.to_local(lonlat)
    minx, miny, maxx, maxy = bounds(default_town.image)
    assert ((xy[:, 0] > minx) & (xy[:, 0] < maxx) & (xy[:, 1] > miny) & (xy[:, 1] < maxy)).all()
    assert {f["properties"]["placement"] for f in gj["features"]} == {
        "parking",
        "kerb",
        "driveway",
        "other",
    }


@pytest.mark.parametrize("layout", LAYOUTS.names())
def test_each_layout_is_deterministic_and_distinct(layout: str) -> None:
    a = make_town(3, layout=layout, size_m=(300.0, 250.0), gsd_m=1.0)
    b = make_town(3, layout=layout, size_m=(300.0, 250.0), gsd_m=1.0)
    np.testing.assert_array_equal(a.image.data, b.image.data)
    np.testing.assert_array_equal(a.cars_xy, b.cars_xy)
    assert a.plan == b.plan and a.layout == layout and a.seed == 3
    other = "grid" if layout != "grid" else "suburb"
    c = make_town(3, layout=other, size_m=(300.0, 250.0), gsd_m=1.0)
    assert not np.array_equal(a.classes.data, c.classes.data)


@pytest.mark.parametrize("layout", LAYOUTS.names())
@pytest.mark.parametrize("seed", range(4))
def test_small_towns_still_give_a_valid_plan(layout: str, seed: int) -> None:
    t = make_town(seed, layout=layout, size_m=(200.0, 240.0), gsd_m=2.0)
    area = build_search_area(plan_file(t.plan))
    assert len(area.no_fly) == 2 and area.area.area > 0.3 * area.fence.area
    assert len(t.cars_xy) == 18


def test_context_image_is_the_town_without_its_cars() -> None:
    plain = make_town(7, size_m=(240.0, 200.0), gsd_m=0.25)
    town = make_town(7, size_m=(240.0, 200.0), gsd_m=0.25, context_image=True)
    assert plain.context_image is None and town.context_image is not None
    np.testing.assert_array_equal(town.image.data, plain.image.data)  # unchanged by the option
    empty, full = town.context_image.data, town.image.data
    assert empty.shape == full.shape and empty.dtype == np.uint8
    assert town.context_image.transform == town.image.transform
    # pixels (row, col) of the car centres, and the distance of every pixel to the nearest one
    rows, cols = town.image.xy_to_rowcol(town.cars_xy)
    r, c = np.clip(rows, 0, full.shape[0] - 1), np.clip(cols, 0, full.shape[1] - 1)
    near = np.zeros(full.shape[:2], bool)
    near[r, c] = True
    dist_m = ndimage.distance_transform_edt(~near) * 0.25
    diff = np.any(empty != full, axis=2)
    assert diff.any()  # the cars were there
    assert not diff[dist_m > 5.0].any()  # and nothing else moved (a car is 4.5 m long)
    assert diff[r, c].all()  # every car's centre pixel changed: the body is gone there
