from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lmpath.context.osm_file import read_osm_file
from lmpath.context.raster import label_masks
from lmpath.context.rules import RULES
from lmpath.demo import LAYOUTS, make_town, write_town
from lmpath.vocabulary import SurfaceClass as C

#: label -> the town classes its map features must cover
CHECKS = {"road": (C.ROAD,), "building": (C.BUILDING,), "water": (C.WATER,)}


@pytest.mark.parametrize("layout", sorted(LAYOUTS))
def test_town_map_matches_the_town_classes(layout: str, tmp_path: Path) -> None:
    town = make_town(1, layout=layout, size_m=(300.0, 240.0), gsd_m=1.0)
    path = write_town(town, tmp_path)["map"]
    rules = [RULES[k] for k in ("road", "building", "water", "parking lot", "driveway")]
    feats = read_osm_file(path, None, rules)
    masks, counts = label_masks(feats, rules, town.classes)
    cls = town.classes.data
    for label, classes in CHECKS.items():
        truth = np.isin(cls, classes)
        if not truth.any():
            continue
        drawn = masks[label] > 0.5
        iou = (drawn & truth).sum() / (drawn | truth).sum()
        assert iou > 0.9, (label, iou)
    paved = (masks["parking lot"] > 0.5) | (masks["driveway"] > 0.5)
    truth = cls == C.PARKING
    assert (paved & truth).sum() / (paved | truth).sum() > 0.9
    # roofs of a rotated layout can lie off the image; the map keeps them all
    assert 0.8 * len(town.blueprint.roofs) <= counts["building"] <= len(town.blueprint.roofs)  # type: ignore[union-attr]


def test_town_map_is_deterministic_and_tagged(tmp_path: Path) -> None:
    a = write_town(make_town(4, size_m=(250.0, 200.0), gsd_m=1.0), tmp_path / "a")["map"]
    b = write_town(make_town(4, size_m=(250.0, 200.0), gsd_m=1.0), tmp_path / "b")["map"]
    text = a.read_text()
    assert text == b.read_text()
    for tag in (
        'k="highway" v="residential"',
        'k="lanes"',
        'k="building" v="yes"',
        'k="natural" v="tree"',
    ):
        assert tag in text
