from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import SegmentationError
from lmpath.params import PriorParams
from lmpath.prior import build_prior, segmenters
from lmpath.prior.learned import (
    MODEL_CLASSES,
    LearnedSegmenter,
    PixelModel,
    load_model,
    pixel_features,
)
from lmpath.vocabulary import SurfaceClass as C

from .helpers import assert_segmenter_contract, labelset, utm_image
from .scenes import GSD_M, mini_town


def test_the_packaged_model_loads_offline_and_is_small() -> None:
    from importlib import resources

    model = load_model()
    assert model.classes == MODEL_CLASSES
    ref = resources.files("lmpath.prior") / "models" / "learned.npz"
    assert ref.is_file() and len(ref.read_bytes()) < 5 * 1024 * 1024


def test_contract_on_a_random_window() -> None:
    seg = LearnedSegmenter(gsd_m=0.3)
    window = np.random.default_rng(1).integers(0, 256, (40, 50, 3), dtype=np.uint8)
    assert_segmenter_contract(seg, window, ["road", "grass", "water", "building"])


def test_it_finds_the_mini_towns_lawn_and_pond() -> None:
    """Only real crops trained it: the synthetic road's flat colour is not read as impervious."""
    img, truth = mini_town()
    proba = LearnedSegmenter(gsd_m=GSD_M).class_proba(img)
    pred = proba.argmax(axis=0)
    for cls, name in [(C.GRASS, "low_vegetation"), (C.WATER, "water")]:
        share = float((pred[truth == cls] == MODEL_CLASSES.index(name)).mean())
        assert share > 0.5, (cls.name, share)


def test_features_are_in_metres_so_a_coarser_copy_reads_alike() -> None:
    """The same ground at 0.5 m and at 1 m (2x2 block means): the class shares agree."""
    img, _ = mini_town()
    fine = img[: img.shape[0] // 2 * 2, : img.shape[1] // 2 * 2]
    h, w = fine.shape[0] // 2, fine.shape[1] // 2
    coarse = fine.reshape(h, 2, w, 2, 3).mean(axis=(1, 3)).round().astype(np.uint8)
    seg_f, seg_c = LearnedSegmenter(gsd_m=GSD_M), LearnedSegmenter(gsd_m=2 * GSD_M)
    share_f = (
        np.bincount(seg_f.class_proba(fine).argmax(0).ravel(), minlength=5) / fine[..., 0].size
    )
    share_c = (
        np.bincount(seg_c.class_proba(coarse).argmax(0).ravel(), minlength=5) / coarse[..., 0].size
    )
    # within 12 points: at 1 m/px the 0.5 m grain that tells trees from lawn is averaged away
    np.testing.assert_allclose(share_f, share_c, atol=0.12)


def test_an_image_smaller_than_every_scale_is_still_segmented() -> None:
    image = utm_image(6, 7, gsd=0.05)  # 30 x 35 cm: smaller than the 0.5 m box
    prior = build_prior(image, labelset("road", "grass"), PriorParams(segmenter="learned"))
    assert prior.n_windows == 1 and prior.per_label["road"].data.shape == (6, 7)


def test_registry_and_unsupported_labels() -> None:
    seg = segmenters.create("learned", PriorParams(), gsd_m=0.5)
    assert isinstance(seg, LearnedSegmenter)
    assert seg.supports("parking lot") and not seg.supports("beach")  # no bare-ground training
    with pytest.raises(SegmentationError, match="cannot serve"):
        seg.segment(np.zeros((4, 4, 3), np.uint8), ["volcano"])
    with pytest.raises(SegmentationError, match="gsd_m"):
        pixel_features(np.zeros((4, 4, 3), np.uint8), 0.0)


def test_a_model_file_with_other_classes_is_refused() -> None:
    z = {k: getattr(load_model(), k) for k in ("mean", "scale", "w1", "b1", "w2", "b2")}
    with pytest.raises(SegmentationError, match="classes"):
        PixelModel({**z, "classes": np.array(["a", "b", "c", "d", "e"])})
    with pytest.raises(SegmentationError, match="lacks"):
        PixelModel({"mean": z["mean"]})
