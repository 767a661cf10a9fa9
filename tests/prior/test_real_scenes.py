"""Regression guard on the real scenes (``../shared/data/scenes``): the floors the priors reach.

Figures from ``bench/real_scenes.py`` (bench/RESULTS.md), each floor a little under the measured
value (lift 0.05, rank 0.03; with target evidence, whose lifts reach 33, lift 3 % + 0.05), so a
change that loses on real imagery fails here even when it gains on the synthetic towns. The small scenes run by default; every scene runs with ``-m slow``.
The default segmenter's own floors are in ``test_default_real.py``.
The learned context prior is fitted here on the other scenes' erased images and scored on the one
left out (one cheap fold by default, all ten with ``-m slow``).
Skipped with a reason where ``../shared`` is absent.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from lmpath.labels import get_labels
from lmpath.params import LabelParams, PriorParams
from lmpath.prior import build_prior
from lmpath.simulation.prior_scores import lift, rank_score
from lmpath.simulation.real_scenes import RealScene

from .helpers import real_scene

LIFT_MARGIN, RANK_MARGIN = 0.05, 0.03

SMALL = ("vedai_00000057", "vedai_00000096", "kit_munich_munichstreet02_mos90")


def _scores(scene: RealScene, protocol: str, params: PriorParams) -> tuple[float, float]:
    labels = get_labels(scene.word, LabelParams())
    heat = build_prior(scene.images[protocol], labels, params, mask=scene.mask).heatmap.data
    radius = 3.0 / scene.gsd_m
    return (
        lift(heat, scene.mask, scene.targets_rc, radius_px=radius),
        rank_score(heat, scene.mask, scene.targets_rc),
    )


#: scene -> measured (lift, rank) with target evidence at weight 0.95 (the setting
#: bench/target_evidence.py picks on the other scenes for every scene), visible protocol.
EVIDENCE_VISIBLE = {
    "dota_p0706": (2.32, 0.46),
    "kit_munich_mos179": (4.51, 0.70),
    "kit_munich_munichstreet02_mos90": (4.01, 0.49),
    "minsk_dji_0005_0018": (3.57, 0.39),
    "minsk_dji_0013_0028": (8.54, 0.40),
    "minsk_dji_00760_00022": (3.13, 0.64),
    "sdd_deathcircle_video2": (0.97, 0.69),
    "sdd_nexus_video5": (1.44, 0.45),
    "vedai_00000057": (9.70, 0.35),
    "vedai_00000096": (32.75, 1.00),
}
EVIDENCE_WEIGHT = 0.95


def _check_evidence(shared_dir: Path, name: str) -> None:
    scene = real_scene(shared_dir, name)
    plain = _scores(scene, "visible", PriorParams())
    got = _scores(scene, "visible", PriorParams(target_evidence=EVIDENCE_WEIGHT))
    want_lift, want_rank = EVIDENCE_VISIBLE[name]
    assert got[0] >= want_lift * 0.97 - LIFT_MARGIN, (name, got)
    assert got[1] >= want_rank - RANK_MARGIN, (name, got)
    assert got[1] > plain[1], (name, plain, got)  # the targets rank higher than without it


@pytest.mark.parametrize("name", SMALL)
def test_target_evidence_holds_its_floor_on_small_visible_scenes(
    shared_dir: Path, name: str
) -> None:
    """Visible protocol (the targets are in the image): evidence lifts the prior at them."""
    _check_evidence(shared_dir, name)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(set(EVIDENCE_VISIBLE) - set(SMALL)))
def test_target_evidence_holds_its_floor_on_every_visible_scene(
    shared_dir: Path, name: str
) -> None:
    _check_evidence(shared_dir, name)


# -- the learned context prior (``--segmenter context``), leave one scene out ------------------

#: scene -> measured (lift, rank) of ``--segmenter context`` with a model fitted on the other
#: nine scenes (``bench/real_scenes.py`` source ``context-loso``), context protocol.
CONTEXT_LOSO = {
    "dota_p0706": (1.79, 0.26),
    "kit_munich_mos179": (1.18, 0.17),
    "kit_munich_munichstreet02_mos90": (1.40, 0.40),
    "minsk_dji_0005_0018": (1.23, 0.17),
    "minsk_dji_0013_0028": (2.48, 0.54),
    "minsk_dji_00760_00022": (1.74, 0.39),
    "sdd_deathcircle_video2": (1.84, 0.59),
    "sdd_nexus_video5": (1.15, 0.12),
    "vedai_00000057": (0.80, 0.09),
    "vedai_00000096": (1.36, 0.60),
}
#: A cheap fold for the default run: fitted on three small scenes only, scored on a fourth.
QUICK_TRAIN = ("kit_munich_mos179", "kit_munich_munichstreet02_mos90", "vedai_00000057")
QUICK_SCENE, QUICK_FLOOR = "vedai_00000096", (1.92, 0.74)  # measured: lift 1.92, rank 0.748


#: The same with the opt-in version-2 training (``train_nested``; source ``context-loso-v2``).
CONTEXT_LOSO_V2 = {
    "dota_p0706": (1.78, 0.16),
    "kit_munich_mos179": (1.14, 0.32),
    "kit_munich_munichstreet02_mos90": (1.55, 0.38),
    "minsk_dji_0005_0018": (1.38, 0.41),
    "minsk_dji_0013_0028": (4.06, 0.61),
    "minsk_dji_00760_00022": (2.00, 0.34),
    "sdd_deathcircle_video2": (1.85, 0.57),
    "sdd_nexus_video5": (1.19, 0.09),
    "vedai_00000057": (0.60, 0.26),
    "vedai_00000096": (0.70, 0.66),
}
QUICK_FLOOR_V2 = (1.43, 0.81)  # the same cheap fold, version 2: measured lift 1.43, rank 0.814


#: The opt-in version 3 (geometry features; source ``context-loso-v3``), measured end to end
#: (``bench/real_scenes.py``, 2026-12-15) and floored to two decimals.
CONTEXT_LOSO_V3 = {
    "dota_p0706": (2.20, 0.27),
    "kit_munich_mos179": (1.37, 0.33),
    "kit_munich_munichstreet02_mos90": (1.31, 0.34),
    "minsk_dji_0005_0018": (1.19, 0.21),
    "minsk_dji_0013_0028": (2.48, 0.54),
    "minsk_dji_00760_00022": (1.73, 0.35),
    "sdd_deathcircle_video2": (1.82, 0.51),
    "sdd_nexus_video5": (1.27, 0.17),
    "vedai_00000057": (0.84, 0.16),
    "vedai_00000096": (1.68, 0.63),
}
QUICK_FLOOR_V3 = (1.54, 0.67)  # the same cheap fold, version 3: measured lift 1.547, rank 0.673


def _context_scores(
    shared_dir: Path, name: str, train_on: tuple[str, ...], tmp_path: Path, variant: str
) -> tuple[float, float]:
    from lmpath.prior.context_train import train, train_nested

    scenes = [real_scene(shared_dir, n) for n in train_on]
    model = (
        train_nested(scenes) if variant == "v2-nested" else train(scenes, version=VERSIONS[variant])
    )
    assert name not in model.trained_on and model.version == VERSIONS[variant]
    path = model.save(tmp_path / "context.npz")
    return _scores(real_scene(shared_dir, name), "context", PriorParams("context", str(path)))


#: variant -> its model version, its quick floor and its per-scene floors.
VERSIONS = {"v1": 1, "v2-nested": 2, "v3": 3}
QUICK_FLOORS = {"v1": QUICK_FLOOR, "v2-nested": QUICK_FLOOR_V2, "v3": QUICK_FLOOR_V3}
LOSO_FLOORS = {"v1": CONTEXT_LOSO, "v2-nested": CONTEXT_LOSO_V2, "v3": CONTEXT_LOSO_V3}


@pytest.mark.parametrize("variant", sorted(VERSIONS))
def test_context_prior_holds_its_floor_on_a_scene_it_never_saw(
    shared_dir: Path, tmp_path: Path, variant: str
) -> None:
    """A model fitted on three small scenes still ranks the fourth's targets above uniform
    (version 2: penalty and power by inner folds over the three training scenes; version 3:
    the geometry features)."""
    got = _context_scores(shared_dir, QUICK_SCENE, QUICK_TRAIN, tmp_path, variant)
    assert got[0] >= QUICK_FLOORS[variant][0] - LIFT_MARGIN, got
    assert got[1] >= QUICK_FLOORS[variant][1] - RANK_MARGIN, got


@pytest.mark.slow
@pytest.mark.parametrize(
    ("variant", "name"), [(v, n) for v in sorted(VERSIONS) for n in sorted(LOSO_FLOORS[v])]
)
def test_context_prior_holds_its_floor_leaving_each_scene_out(
    shared_dir: Path, tmp_path: Path, variant: str, name: str
) -> None:
    floors = LOSO_FLOORS[variant]
    others = tuple(n for n in sorted(floors) if n != name)
    got = _context_scores(shared_dir, name, others, tmp_path, variant)
    want_lift, want_rank = floors[name]
    assert got[0] >= want_lift - LIFT_MARGIN, (name, got)
    assert got[1] >= want_rank - RANK_MARGIN, (name, got)
