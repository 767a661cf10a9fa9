from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from affine import Affine

from lmpath.errors import SimulationError
from lmpath.raster_io import write_geotiff
from lmpath.simulation.real_scenes import load_scene, scene_names
from lmpath.types import GeoRaster


def _tiny_scene(folder: Path, gsd: float = 0.5) -> Path:
    """A 20 x 30 px scene: two cars and one tree (not a target) in targets.geojson."""
    folder.mkdir(parents=True)
    t = Affine(gsd, 0, 500_000, 0, -gsd, 5_400_000)
    img = GeoRaster(np.full((20, 30, 3), 100, np.uint8), t, "EPSG:32632")
    write_geotiff(folder / "image.tif", img)
    write_geotiff(folder / "image_context.tif", img)
    feats = [
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": [9.0, 48.7]},
         "properties": {"class": c, "px_x": x, "px_y": y}}
        for c, x, y in [("car", 5.5, 3.2), ("truck", 20.0, 15.9), ("tree", 1.0, 1.0)]
    ]  # fmt: skip
    (folder / "targets.geojson").write_text(
        json.dumps({"type": "FeatureCollection", "features": feats})
    )
    meta = {
        "name": folder.name,
        "gsd_m": gsd,
        "target_words": {"car": ["car", "truck"]},
        "fence": {"inset_m": 1.0, "area_m2": 13.0 * 8.0},
    }
    (folder / "scene.json").write_text(json.dumps(meta))
    return folder


def test_load_scene_keeps_the_words_classes_and_masks_the_fence(tmp_path: Path) -> None:
    s = load_scene(_tiny_scene(tmp_path / "tiny"))
    assert s.word == "car" and s.gsd_m == 0.5
    assert s.targets_rc.tolist() == [[3, 5], [15, 20]]  # the tree is not a target
    np.testing.assert_allclose(s.targets_xy[0], [500_000 + 5.5 * 0.5, 5_400_000 - 3.2 * 0.5])
    # 1 m inset at 0.5 m/px: two pixel rows/cols off each side
    assert s.mask.shape == (20, 30) and s.mask.sum() == 16 * 26
    assert not s.mask[:2].any() and s.mask[2:18, 2:28].all()
    assert set(s.images) == {"context", "visible"}
    assert scene_names(tmp_path) == ["tiny"]


def test_a_broken_scene_is_a_simulation_error(tmp_path: Path) -> None:
    folder = _tiny_scene(tmp_path / "broken")
    (folder / "scene.json").write_text("{}")
    with pytest.raises(SimulationError, match="malformed"):
        load_scene(folder)
    with pytest.raises(SimulationError, match="cannot read"):
        load_scene(tmp_path / "absent")


def test_every_shared_scene_loads_with_its_targets_inside_the_fence(shared_dir: Path) -> None:
    root = shared_dir / "scenes"
    names = scene_names(root)
    assert len(names) >= 10
    for name in names:
        s = load_scene(root / name)
        meta = json.loads((root / name / "scene.json").read_text())
        assert len(s.targets_rc) == meta["n_targets"], name
        assert s.mask[s.targets_rc[:, 0], s.targets_rc[:, 1]].all(), name
