"""Fitting the context prior on more than one image of a scene (``train(images=...)``, issue 12).

The default (``image_context.tif`` alone) must reproduce the older fit; both images weigh one
unit each; ``filled_copy`` inpaints spots away from the targets only. On the real KIT crops
(skipped with a reason where ``../shared`` is absent) the both-images model keeps its prior on
the unseen car scenes' ``image.tif``, where the erased-images model collapsed.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from lmpath.prior.context_model import context_map
from lmpath.prior.context_train import (
    IMAGES,
    filled_copy,
    scene_cells,
    train,
    train_cells,
)
from lmpath.simulation.prior_scores import lift

from .helpers import real_scene

KIT = ("kit_munich_mos179", "kit_munich_munichstreet02_mos90")
#: The eight scenes a KIT-only model never saw, and the car scenes among them.
UNSEEN_CARS = (
    "minsk_dji_0005_0018",
    "minsk_dji_0013_0028",
    "minsk_dji_00760_00022",
    "vedai_00000057",
    "vedai_00000096",
)


def _scene(name: str, seed: int, gsd: float = 0.5) -> Any:
    """A fake scene, 80 x 80 m: grey strips with targets on them, grass elsewhere.

    ``image_context`` has the targets erased (grey), ``image`` shows them as red blocks.
    """
    rng = np.random.default_rng(seed)
    n = int(80 / gsd)
    img = np.zeros((n, n, 3), np.uint8)
    img[...] = (60, 130, 50)  # grass
    rows = (np.arange(n) // int(20 / gsd)) % 2 == 0
    img[rows] = (120, 120, 118)  # grey strips
    img = np.clip(img + rng.integers(-8, 9, img.shape), 0, 255).astype(np.uint8)
    grey_rows = np.nonzero(rows)[0]
    targets = np.column_stack(
        [rng.choice(grey_rows[4:-4], 12), rng.integers(10, n - 10, 12)]
    ).astype(np.int64)
    visible = img.copy()
    for r, c in targets:
        visible[r - 2 : r + 3, c - 4 : c + 5] = (200, 30, 30)
    return SimpleNamespace(
        name=name,
        gsd_m=gsd,
        images={"context": SimpleNamespace(data=img), "visible": SimpleNamespace(data=visible)},
        mask=np.ones((n, n), bool),
        targets_rc=targets,
        target_length_m=4.5,
    )


def _same(a: Any, b: Any) -> None:
    for k in ("mean", "scale", "coef"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    assert (a.intercept, a.power, a.trained_on) == (b.intercept, b.power, b.trained_on)


def test_the_default_images_reproduce_the_erased_image_fit() -> None:
    scenes = [_scene("a", 0), _scene("b", 1)]
    assert IMAGES == ("context",)
    old = train_cells([scene_cells(s) for s in scenes], ("a", "b"))  # the older path
    _same(train(scenes), old)
    _same(train(scenes, images=("context",)), old)


def test_both_images_are_one_unit_each_and_the_scenes_are_recorded_once() -> None:
    scenes = [_scene("a", 0), _scene("b", 1)]
    both = train(scenes, images=("context", "visible"))
    cells = [scene_cells(s, image=i) for s in scenes for i in ("context", "visible")]
    want = train_cells(cells, ("a", "a", "b", "b"))
    np.testing.assert_array_equal(both.coef, want.coef)
    assert both.trained_on == ("a", "b")
    assert not np.array_equal(both.coef, train(scenes).coef)  # the visible image entered
    _same(both, train(scenes, images=("context", "visible")))  # deterministic


def test_bad_image_names_are_errors() -> None:
    s = _scene("a", 0)
    with pytest.raises(ValueError, match="unknown image 'thermal'"):
        scene_cells(s, image="thermal")
    with pytest.raises(ValueError, match="distinct and not empty"):
        train([s], images=())
    with pytest.raises(ValueError, match="distinct and not empty"):
        train([s], images=("context", "context"))


def test_filled_copy_inpaints_only_away_from_the_targets_and_is_seeded() -> None:
    s = _scene("a", 0)
    base = s.images["context"].data
    out = filled_copy(s)
    changed = (out != base).any(axis=2)
    assert changed.any()
    r_px = (0.5 * 1.25 * s.target_length_m + 0.5) / s.gsd_m
    rr, cc = np.nonzero(changed)
    d = np.min(np.hypot(rr[:, None] - s.targets_rc[:, 0], cc[:, None] - s.targets_rc[:, 1]), 1)
    assert d.min() * s.gsd_m >= 8.0 - r_px * s.gsd_m - 1.0  # a disc's edge, never a target
    np.testing.assert_array_equal(out, filled_copy(s))
    assert not np.array_equal(out, filled_copy(s, seed=1))


def _visible_lift(model: Any, scene: Any) -> float:
    heat = context_map(np.asarray(scene.images["visible"].data), scene.gsd_m, model) * scene.mask
    return lift(heat, scene.mask, scene.targets_rc, radius_px=3.0 / scene.gsd_m)


def test_kit_model_on_both_images_keeps_its_prior_with_the_cars_visible(shared_dir: Path) -> None:
    """Measured (bench/RESULTS.md, fifth session), whole image, the five unseen car scenes'
    ``image.tif``: erased-images model mean lift 0.58, both-images model 2.36."""
    kit = [real_scene(shared_dir, n) for n in KIT]
    both = train(kit, images=("context", "visible"))
    assert both.trained_on == KIT
    _same(both, train(kit, images=("context", "visible")))  # same data, same arrays
    erased = train(kit)
    scenes = [real_scene(shared_dir, n) for n in UNSEEN_CARS]
    lb = [_visible_lift(both, s) for s in scenes]
    le = [_visible_lift(erased, s) for s in scenes]
    assert np.mean(lb) >= 2.2
    assert np.mean(lb) > np.mean(le) + 1.0
