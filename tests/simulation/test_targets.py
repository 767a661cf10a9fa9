from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from affine import Affine

from lmpath.errors import SimulationError
from lmpath.geo.frame import LocalFrame
from lmpath.simulation.targets import (
    count_objects,
    load_target_points,
    sample_from_classes,
    sample_from_density,
)
from lmpath.types import GeoRaster

FRAME = LocalFrame("EPSG:32633")


def grid(data: np.ndarray, valid: np.ndarray | None = None) -> GeoRaster:
    """A 1 m raster with its top-left corner at (500000, 5800000)."""
    return GeoRaster(data, Affine(1, 0, 500_000, 0, -1, 5_800_000), "EPSG:32633", valid)


def write_geojson(path: Path, geoms: list[dict]) -> Path:
    feats = [{"type": "Feature", "geometry": g, "properties": {}} for g in geoms]
    path.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    return path


def test_load_points_round_trips_through_the_frame(tmp_path: Path) -> None:
    xy = np.array([[500_010.0, 5_800_020.0], [500_100.0, 5_800_200.0], [500_300.0, 5_799_000.0]])
    ll = FRAME.to_wgs84(xy)
    p = write_geojson(
        tmp_path / "t.geojson",
        [
            {"type": "Point", "coordinates": ll[0].tolist()},
            {"type": "MultiPoint", "coordinates": ll[1:].tolist()},
            {"type": "LineString", "coordinates": ll.tolist()},  # not a target: ignored
        ],
    )
    np.testing.assert_allclose(load_target_points(p, FRAME), xy, atol=1e-6)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("{not json", "not JSON"),
        ("[1, 2]", "not a GeoJSON"),
        ('{"type": "FeatureCollection", "features": []}', "no Point"),
        (
            '{"type": "Feature", "geometry": {"type": "Point", "coordinates": [52.4, 113.0]}}',
            "out of range",
        ),
        (
            '{"type": "Feature", "geometry": {"type": "Point", "coordinates": ["a"]}}',
            "malformed",
        ),
    ],
)
def test_bad_point_files_name_the_file(tmp_path: Path, text: str, match: str) -> None:
    p = tmp_path / "bad.geojson"
    p.write_text(text)
    with pytest.raises(SimulationError, match=match) as err:
        load_target_points(p, FRAME)
    assert "bad.geojson" in str(err.value)


def test_missing_point_file(tmp_path: Path) -> None:
    with pytest.raises(SimulationError, match="cannot read"):
        load_target_points(tmp_path / "none.geojson", FRAME)


def test_density_sampling_follows_the_mass_and_is_seeded() -> None:
    d = np.zeros((4, 4))
    d[0, 0], d[3, 3] = 3.0, 1.0
    r = grid(d)
    pts = sample_from_density(r, 8000, rng=1)
    rows, cols = r.xy_to_rowcol(pts)
    at = set(zip(rows.tolist(), cols.tolist(), strict=True))
    assert at == {(0, 0), (3, 3)}
    assert np.mean(rows == 0) == pytest.approx(0.75, abs=0.02)
    np.testing.assert_array_equal(pts, sample_from_density(r, 8000, rng=1))


def test_density_sampling_respects_masks() -> None:
    d = np.ones((3, 3))
    within = np.zeros((3, 3), bool)
    within[1, 2] = True
    rows, cols = grid(d).xy_to_rowcol(sample_from_density(grid(d), 50, within=within))
    assert set(rows.tolist()) == {1} and set(cols.tolist()) == {2}
    valid = np.ones((3, 3), bool)
    valid[1, 2] = False
    with pytest.raises(SimulationError, match="no positive mass"):
        sample_from_density(grid(d, valid), 5, within=within)


@pytest.mark.parametrize(
    ("data", "match"),
    [(np.array([[1.0, -1.0]]), "negative"), (np.zeros((2, 2)), "no positive mass")],
)
def test_bad_density(data: np.ndarray, match: str) -> None:
    with pytest.raises(SimulationError, match=match):
        sample_from_density(grid(data), 3)


def test_class_sampling_per_pixel_stays_on_the_class() -> None:
    cls = np.zeros((10, 10), np.uint8)
    cls[2:4, 5:9] = 5
    r = grid(cls)
    rows, cols = r.xy_to_rowcol(sample_from_classes(r, 5, 300, rng=0))
    assert (cls[rows, cols] == 5).all()
    assert len(set(zip(rows.tolist(), cols.tolist(), strict=True))) == 8


def test_class_sampling_per_object_uses_centroids_once_each_then_repeats() -> None:
    cls = np.zeros((20, 20), np.uint8)
    cls[1:3, 1:5] = 5  # centroid col 3, row 2 -> x 500003, y 5799998
    cls[10:14, 10:12] = 5
    cls[18, 18] = 5
    cls[19, 19] = 5  # diagonal neighbour: same object under 8-connectivity
    r = grid(cls)
    assert count_objects(r, 5) == 3
    three = sample_from_classes(r, 5, 3, per="object", rng=0)
    assert len({tuple(p) for p in three.tolist()}) == 3
    assert [500_003.0, 5_799_998.0] in three.tolist()
    many = sample_from_classes(r, 5, 50, per="object", rng=0)
    assert len({tuple(p) for p in many.tolist()}) == 3


def test_class_sampling_errors_list_the_classes_present() -> None:
    r = grid(np.array([[1, 2], [2, 3]], np.uint8))
    with pytest.raises(SimulationError, match=r"class 5 .*1, 2, 3"):
        sample_from_classes(r, 5, 10)
    with pytest.raises(SimulationError, match="unknown target sampling"):
        sample_from_classes(r, 1, 10, per="blob")
    with pytest.raises(SimulationError, match=">= 1"):
        sample_from_classes(r, 1, 0)


def test_fewer_objects_than_targets_is_warned(caplog: pytest.LogCaptureFixture) -> None:
    cls = np.zeros((20, 20), np.uint8)
    cls[5, :] = 7  # one road across the raster: one object
    cls[:, 5] = 7
    r = grid(cls)
    with caplog.at_level("WARNING", logger="lmpath"):
        sample_from_classes(r, 7, 1, per="object", rng=0)
    assert not caplog.records
    with caplog.at_level("WARNING", logger="lmpath"):
        pts = sample_from_classes(r, 7, 20, per="object", rng=0)
    assert len({tuple(p) for p in pts.tolist()}) == 1
    [rec] = caplog.records
    assert "1 object(s) here for 20 targets" in rec.getMessage()
    assert "--per pixel" in rec.getMessage()
