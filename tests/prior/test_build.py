from __future__ import annotations

import numpy as np
import pytest
from affine import Affine
from hypothesis import given, settings
from hypothesis import strategies as st

from lmpath.errors import ConfigError, SegmentationError
from lmpath.params import PriorParams
from lmpath.prior import Prior, ProcessPoolWindowExecutor, build_prior
from lmpath.types import GeoRaster

from .helpers import ChannelSegmenter, assert_prior_invariants, labelset, utm_image


class CountingProgress:
    def __init__(self) -> None:
        self.total: int | None = None
        self.steps = 0
        self.closed = False

    def __call__(self, total: int | None, desc: str) -> CountingProgress:
        self.total = total
        return self

    def update(self, n: int = 1) -> None:
        self.steps += n

    def set_postfix_str(self, s: str) -> None:
        pass

    def close(self) -> None:
        self.closed = True


def _run(image: GeoRaster, *names: str, **kw: object) -> Prior:
    params = PriorParams(**{"window_m": 20.0, **kw.pop("params", {})})  # type: ignore[arg-type]
    return build_prior(image, labelset(*names), params, segmenter=ChannelSegmenter(), **kw)  # type: ignore[arg-type]


def test_sum_rule_reproduces_the_paper_formula() -> None:
    img = utm_image()
    prior = _run(img, "red", "green")
    # A pixel-wise segmenter: every window agrees, so M_l is the channel itself.
    want = img.data[..., 0].astype(np.float64) + img.data[..., 1]
    np.testing.assert_allclose(prior.heatmap.data, want / want.sum(), rtol=1e-4)
    np.testing.assert_allclose(prior.per_label["red"].data, img.data[..., 0] / 255, rtol=1e-5)
    assert prior.heatmap.data.dtype == np.float32
    assert prior.heatmap.transform == img.transform and prior.heatmap.crs == img.crs
    assert prior.weights_used == {"red": 1.0, "green": 1.0}
    assert prior.n_windows > 1 and prior.unsupported == () and prior.warnings == ()


def test_mask_pixels_outside_carry_no_mass() -> None:
    img = utm_image()
    mask = np.zeros((img.height, img.width), bool)
    mask[10:40, 5:50] = True
    prior = _run(img, "blue", mask=mask)
    h = prior.heatmap.data
    assert float(h[~mask].sum()) == 0.0
    assert float(h[mask].sum(dtype=np.float64)) == pytest.approx(1.0, abs=1e-5)
    full = _run(img, "blue")
    assert prior.n_windows < full.n_windows


def test_weighted_and_max_rules() -> None:
    img = utm_image()
    params = PriorParams(window_m=20.0, fusion="weighted")
    labels = labelset("red", "green", weights=[1.0, 0.25])
    prior = build_prior(img, labels, params, segmenter=ChannelSegmenter())
    want = img.data[..., 0] + 0.25 * img.data[..., 1].astype(np.float64)
    np.testing.assert_allclose(prior.heatmap.data, want / want.sum(), rtol=1e-4)
    assert prior.weights_used == {"red": 1.0, "green": 0.25}
    mx = _run(img, "red", "green", params={"fusion": "max"})
    want = np.maximum(img.data[..., 0], img.data[..., 1]).astype(np.float64)
    np.testing.assert_allclose(mx.heatmap.data, want / want.sum(), rtol=1e-4)


def test_unsupported_labels_are_reported_and_empty_prior_is_uniform_with_warning() -> None:
    img = utm_image()
    prior = _run(img, "never", "volcano")
    assert prior.unsupported == ("volcano",)
    assert any("volcano" in w for w in prior.warnings)
    assert any("uniform" in w for w in prior.warnings)
    assert np.allclose(prior.heatmap.data, 1.0 / (img.height * img.width))
    none = _run(img, "volcano")
    assert none.n_windows == 0 and any("uniform" in w for w in none.warnings)


def test_window_side_is_ground_metres_in_web_mercator() -> None:
    # At 60 N one EPSG:3857 metre is half a ground metre: a 20 m window is 40 px wide.
    data = np.zeros((100, 100, 3), np.uint8)
    img = GeoRaster(data, Affine(1, 0, 0, 0, -1, 8_399_737.89), "EPSG:3857")
    seg = ChannelSegmenter()
    build_prior(img, labelset("red"), PriorParams(window_m=20.0), segmenter=seg)
    assert {shape for shape, _ in seg.calls} == {(40, 40)}


def test_progress_steps_once_per_window_and_process_pool_matches_serial() -> None:
    img = utm_image(40, 50)
    bar = CountingProgress()
    serial = _run(img, "red", progress=bar)
    assert bar.total == serial.n_windows == bar.steps and bar.closed
    pooled = _run(img, "red", executor=ProcessPoolWindowExecutor(2))
    np.testing.assert_array_equal(serial.heatmap.data, pooled.heatmap.data)


def test_registry_builds_the_default_segmenter_and_rejects_unknown_names() -> None:
    img = utm_image(30, 30)
    prior = build_prior(img, labelset("grass", "volcano"), PriorParams(window_m=20.0))
    assert prior.unsupported == ("volcano",) and "grass" in prior.per_label
    assert_prior_invariants(prior, np.ones((30, 30), bool), 1)
    with pytest.raises(ConfigError, match="default"):
        build_prior(img, labelset("grass"), PriorParams(segmenter="nope"))


def test_bad_inputs_are_typed_errors() -> None:
    img = utm_image(20, 20)
    grey = img.with_data(img.data[..., 0])
    with pytest.raises(SegmentationError, match="RGB uint8"):
        _run(grey, "red")
    with pytest.raises(SegmentationError, match="shape"):
        _run(img, "red", mask=np.ones((3, 3), bool))
    with pytest.raises(SegmentationError, match="no pixel"):
        _run(img, "red", mask=np.zeros((20, 20), bool))
    with pytest.raises(ConfigError, match="fusion"):
        _run(img, "red", params={"fusion": "avg"})


class BadSegmenter(ChannelSegmenter):
    def segment(self, window: np.ndarray, labels: object) -> np.ndarray:
        return np.full((1, 2, 2), 2.0, np.float32)


def test_a_misbehaving_segmenter_is_caught() -> None:
    with pytest.raises(SegmentationError, match="shape"):
        build_prior(utm_image(10, 10), labelset("red"), PriorParams(), segmenter=BadSegmenter())


def test_a_repeated_label_is_served_once_with_a_warning() -> None:
    img = utm_image(20, 20)
    prior = _run(img, "red", "red", "green")
    assert list(prior.per_label) == ["red", "green"]
    assert any("more than once" in w for w in prior.warnings)
    single = _run(img, "red", "green")
    np.testing.assert_array_equal(prior.heatmap.data, single.heatmap.data)


def test_the_callers_mask_is_not_aliased() -> None:
    img = utm_image(20, 20)
    mask = np.ones((20, 20), bool)
    prior = _run(img, "red", mask=mask)
    mask[:] = False
    assert prior.heatmap.valid is not None and prior.heatmap.valid.all()


class RandomSegmenter(ChannelSegmenter):
    """Window masks drawn from a generator seeded by the window's pixels (deterministic)."""

    def segment(self, window: np.ndarray, labels: object) -> np.ndarray:
        rng = np.random.default_rng(int(window.sum()))
        n = len(labels)  # type: ignore[arg-type]
        return (rng.random((n, *window.shape[:2])) > 0.7).astype(np.float32)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 1000),
    window_m=st.floats(3.0, 40.0),
    overlap=st.sampled_from([0.0, 0.5, 0.75]),
    fusion=st.sampled_from(["sum", "max", "weighted"]),
)
def test_prior_invariants_hold_for_any_grid_and_rule(
    seed: int, window_m: float, overlap: float, fusion: str
) -> None:
    rng = np.random.default_rng(seed)
    img = utm_image(int(rng.integers(5, 40)), int(rng.integers(5, 40)), seed=seed)
    mask = rng.random((img.height, img.width)) > 0.4
    mask[0, 0] = True
    params = PriorParams(window_m=window_m, overlap=overlap, fusion=fusion)
    labels = labelset("red", "green", weights=[1.0, 0.3])
    prior = build_prior(img, labels, params, mask=mask, segmenter=RandomSegmenter())
    assert_prior_invariants(prior, mask, 2)
