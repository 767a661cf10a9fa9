from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from affine import Affine

from lmpath.errors import SegmentationError
from lmpath.params import PriorParams
from lmpath.prior import DefaultSegmenter, Prior, build_prior, ground_pixel_size, segmenters
from lmpath.prior.default import ReferenceSegmenter, class_scores
from lmpath.prior.features import colour_features, compute_features, window_features
from lmpath.types import GeoRaster, Label, LabelSet
from lmpath.vocabulary import SurfaceClass as C

from .helpers import assert_segmenter_contract
from .scenes import GSD_M, mini_town


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))


@pytest.fixture(scope="module")
def town() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    img, truth = mini_town()
    return img, truth, class_scores(img, GSD_M)


@pytest.mark.parametrize(
    ("cls", "min_iou"),
    [
        (C.ROAD, 0.8),
        (C.PARKING, 0.7),
        (C.BUILDING, 0.7),
        (C.GRASS, 0.8),
        (C.TREES, 0.5),
        (C.WATER, 0.8),
        (C.BARE, 0.8),
    ],
)
def test_each_class_is_found_in_the_mini_town(
    town: tuple[np.ndarray, np.ndarray, np.ndarray], cls: C, min_iou: float
) -> None:
    _, truth, scores = town
    pred = scores.argmax(axis=0)
    assert _iou(pred == cls, truth == cls) >= min_iou


def test_scores_are_a_sub_probability(town: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
    _, _, scores = town
    assert scores.dtype == np.float32 and scores.shape[0] == len(C)
    assert scores.min() >= 0 and float(scores.sum(axis=0).max()) <= 1.0 + 1e-5


def test_segmenter_contract_and_label_mapping(
    town: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> None:
    img, _, scores = town
    seg = DefaultSegmenter(gsd_m=GSD_M)
    masks = assert_segmenter_contract(seg, img, ["parking lot", "roads", "pavement"])
    np.testing.assert_allclose(masks[0], scores[C.PARKING], atol=1e-6)
    np.testing.assert_allclose(masks[1], scores[C.ROAD], atol=1e-6)
    want = np.minimum(scores[C.ROAD] + scores[C.PARKING], 1.0)
    np.testing.assert_allclose(masks[2], want, atol=1e-6)


def test_unsupported_labels() -> None:
    seg = DefaultSegmenter(gsd_m=0.5)
    assert not seg.supports("volcano") and seg.supports("Car park")
    with pytest.raises(SegmentationError, match="volcano"):
        seg.segment(np.zeros((8, 8, 3), np.uint8), ["volcano"])
    with pytest.raises(SegmentationError, match="uint8"):
        seg.segment(np.zeros((8, 8, 3), np.float32), ["road"])
    with pytest.raises(SegmentationError, match="gsd_m"):
        DefaultSegmenter(gsd_m=0.0)


def test_panchromatic_window_gets_no_colour_classes(
    town: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> None:
    img, truth, _ = town
    grey = np.repeat(img.mean(axis=2, keepdims=True).astype(np.uint8), 3, axis=2)
    scores = class_scores(grey, GSD_M)
    for cls in (C.GRASS, C.TREES, C.WATER, C.BARE):
        assert float(scores[cls].max()) == 0.0
    imperv = (scores[C.ROAD] + scores[C.PARKING] + scores[C.BUILDING]) > 0.5
    assert imperv[truth == C.ROAD].mean() > 0.5  # the road is still seen


def test_registry_factory_uses_the_ground_sample_distance() -> None:
    seg = segmenters.create("default", PriorParams(window_m=50.0), gsd_m=0.25)
    assert isinstance(seg, DefaultSegmenter) and seg.gsd_m == 0.25


@pytest.mark.parametrize(
    ("label", "cls"), [("building", 2), ("impervious surface", 1)], ids=["roofs", "street"]
)
def test_potsdam_beats_the_all_pixels_baseline(shared_dir: Path, label: str, cls: int) -> None:
    from PIL import Image

    base = shared_dir / "imagery" / "mmseg_testdata_isprs_loveda" / "pseudo_potsdam_dataset"
    img = np.asarray(Image.open(base / "img_dir" / "2_10_0_0_512_512.png").convert("RGB"))
    ann = np.asarray(Image.open(base / "ann_dir" / "2_10_0_0_512_512.png"))
    valid = ann != 0
    mask = DefaultSegmenter(gsd_m=0.05).segment(img, [label])[0]
    truth = (ann == cls) & valid
    pred = (mask > 0.5) & valid
    assert _iou(pred, truth) > truth.sum() / valid.sum()  # "everything is the class"


def test_a_thin_paved_band_crossing_the_window_is_road() -> None:
    # A 4 m grey band across a 10 m window: too short for the length rule (the window cuts it),
    # but a street that crosses the whole view is road, not a roof.
    rng = np.random.default_rng(0)
    win = np.empty((100, 100, 3), np.uint8)
    win[:] = (70, 140, 60)
    win[30:70] = (128, 128, 130)
    win = np.clip(win + rng.normal(0, 4, win.shape), 0, 255).astype(np.uint8)
    road, building = DefaultSegmenter(gsd_m=0.1).segment(win, ["road", "building"])
    assert road[35:65].mean() > 0.5 and building[35:65].mean() < 0.2


def _reference_prior(image: GeoRaster, labels: LabelSet, params: PriorParams) -> Prior:
    """The prior through the per-window path with the plain scipy morphology, every class."""
    gsd = float(np.mean(ground_pixel_size(image)))  # as build_prior measures it
    return build_prior(image, labels, params, segmenter=ReferenceSegmenter(gsd))


_ALL = ("parking lot", "road", "building", "grass", "trees", "water", "bare soil")


def _town_raster(gsd: float) -> GeoRaster:
    img, _ = mini_town(seed=1)
    return GeoRaster(img[:, :200], Affine(gsd, 0, 500_000, 0, -gsd, 5_000_000), "EPSG:32633")


@pytest.mark.parametrize(
    ("gsd", "window_m"),
    [(0.02, 2.0), (0.3, 30.0), (1.0, 100.0), (0.3, 500.0)],
    ids=["2cm", "30cm", "1m", "area-smaller-than-a-window"],
)
def test_fast_path_equals_the_plain_scipy_per_window_path(gsd: float, window_m: float) -> None:
    image = _town_raster(gsd)
    labels = LabelSet("t", tuple(Label(n) for n in _ALL), "t")
    params = PriorParams(window_m=window_m)
    fast = build_prior(image, labels, params)
    ref = _reference_prior(image, labels, params)
    assert fast.n_windows == ref.n_windows and fast.n_windows > (1 if window_m < 400 else 0)
    for name in _ALL:
        np.testing.assert_array_equal(fast.per_label[name].data, ref.per_label[name].data)
    np.testing.assert_array_equal(fast.heatmap.data, ref.heatmap.data)
    # Not a vacuous match: several of the scene's classes are found.
    found = [n for n in _ALL if float(fast.per_label[n].data.max()) > 0.5]
    assert len(found) >= 3, found


def test_fast_path_equals_the_scipy_path_on_a_real_loveda_crop(shared_dir: Path) -> None:
    from PIL import Image

    base = shared_dir / "imagery" / "mmseg_testdata_isprs_loveda" / "pseudo_loveda_dataset"
    img = np.asarray(Image.open(base / "img_dir" / "0.png").convert("RGB"))[:250, :250]
    image = GeoRaster(
        np.ascontiguousarray(img), Affine(0.3, 0, 500_000, 0, -0.3, 5_000_000), "EPSG:32633"
    )
    labels = LabelSet("t", tuple(Label(n) for n in _ALL), "t")
    params = PriorParams(window_m=40.0)
    fast = build_prior(image, labels, params)
    ref = _reference_prior(image, labels, params)
    assert fast.n_windows == ref.n_windows > 1
    for name in _ALL:
        np.testing.assert_array_equal(fast.per_label[name].data, ref.per_label[name].data)


def test_colour_features_sliced_from_a_block_equal_the_windows_own() -> None:
    img, _ = mini_town(seed=2)
    block = colour_features(img)
    for rows, cols in [(np.s_[0:100], np.s_[0:100]), (np.s_[37:240], np.s_[150:221])]:
        own = compute_features(img[rows, cols], 0.3)
        cut = window_features(block.crop(rows, cols), 0.3)
        for key, value in vars(own).items():
            np.testing.assert_array_equal(getattr(cut, key), value, err_msg=key)


def test_rows_of_windows_in_a_process_pool_equal_the_serial_run() -> None:
    image = _town_raster(0.3)
    labels = LabelSet("t", tuple(Label(n) for n in _ALL[:3]), "t")
    serial = build_prior(image, labels, PriorParams(window_m=30.0))
    pooled = build_prior(image, labels, PriorParams(window_m=30.0, workers=2))
    assert pooled.n_windows == serial.n_windows > 1
    np.testing.assert_array_equal(pooled.heatmap.data, serial.heatmap.data)


@pytest.mark.parametrize("gsd", [0.3, 1.0])
def test_car_labels_skip_the_roof_rule_within_float_tolerance(gsd: float) -> None:
    # Road and parking need neither BUILDING nor BARE: the roof rule, which only moves mass
    # between those two, is skipped; the classes' total is then summed in another order.
    image = _town_raster(gsd)
    labels = LabelSet("t", tuple(Label(n) for n in ("parking lot", "road", "driveway")), "t")
    params = PriorParams(window_m=100 * gsd)
    fast = build_prior(image, labels, params)
    ref = _reference_prior(image, labels, params)
    assert fast.n_windows == ref.n_windows > 1
    for name in ("parking lot", "road", "driveway"):
        np.testing.assert_allclose(fast.per_label[name].data, ref.per_label[name].data, rtol=1e-6)
        assert float(fast.per_label[name].data.max()) > 0.5, name
