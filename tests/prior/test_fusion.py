from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import ConfigError, SegmentationError
from lmpath.prior.fusion import Fusion, MaskAccumulator, fuse, mix_uniform, normalise
from lmpath.prior.windows import window_grid


def test_accumulator_mean_equals_brute_force_mean_over_containing_windows() -> None:
    rng = np.random.default_rng(3)
    shape = (23, 31)
    specs = window_grid(shape, (8, 10), 0.75)
    acc = MaskAccumulator(2, shape)
    per_window = [rng.random((2, s.height, s.width), dtype=np.float32) for s in specs]
    for s, m in zip(specs, per_window, strict=True):
        acc.add(s, m)
    means = acc.means()
    for r, c in [(0, 0), (11, 17), (22, 30), (5, 29)]:
        vals = [
            m[:, r - s.row0, c - s.col0]
            for s, m in zip(specs, per_window, strict=True)
            if s.row0 <= r < s.row0 + s.height and s.col0 <= c < s.col0 + s.width
        ]
        np.testing.assert_allclose(means[:, r, c], np.mean(vals, axis=0), rtol=1e-5)
    assert means.dtype == np.float32


def test_uncovered_pixels_get_zero_mean() -> None:
    acc = MaskAccumulator(1, (4, 4))
    specs = window_grid((4, 4), (2, 2), 0.0)
    acc.add(specs[0], np.ones((1, 2, 2), np.float32))
    means = acc.means()
    assert means[0, :2, :2].tolist() == [[1.0, 1.0], [1.0, 1.0]]
    assert float(means[0, 2:, 2:].sum()) == 0.0


def test_fusion_rules() -> None:
    m = np.stack([np.full((2, 2), 0.2, np.float32), np.full((2, 2), 0.6, np.float32)])
    assert fuse(m, [1.0, 0.5], Fusion.SUM)[0, 0] == pytest.approx(0.8)
    assert fuse(m, [1.0, 0.5], Fusion.WEIGHTED)[0, 0] == pytest.approx(0.5)
    assert fuse(m, [1.0, 0.5], Fusion.MAX)[0, 0] == pytest.approx(0.6)
    with pytest.raises(SegmentationError):
        fuse(m, [1.0], Fusion.SUM)


def test_parse_lists_choices() -> None:
    assert Fusion.parse("max") is Fusion.MAX
    with pytest.raises(ConfigError, match="sum, max, weighted"):
        Fusion.parse("mean")


def test_normalise_sums_to_one_over_mask_and_zero_outside() -> None:
    rng = np.random.default_rng(0)
    score = rng.random((10, 12), dtype=np.float32)
    mask = rng.random((10, 12)) > 0.3
    h, empty = normalise(score.copy(), mask)
    assert not empty
    assert float(h[mask].sum(dtype=np.float64)) == pytest.approx(1.0, abs=1e-5)
    assert float(np.abs(h[~mask]).sum()) == 0.0
    np.testing.assert_allclose(h[mask] / h[mask].max(), score[mask] / score[mask].max(), rtol=1e-5)


def test_normalise_empty_falls_back_to_uniform_and_empty_mask_is_an_error() -> None:
    mask = np.zeros((3, 3), bool)
    mask[1:, 1:] = True
    h, empty = normalise(np.zeros((3, 3), np.float32), mask)
    assert empty
    assert np.allclose(h[mask], 0.25) and h[~mask].sum() == 0
    with pytest.raises(SegmentationError, match="no pixel"):
        normalise(np.ones((3, 3), np.float32), np.zeros((3, 3), bool))


def test_mix_uniform_hedges_the_prior_and_keeps_its_total() -> None:
    rng = np.random.default_rng(3)
    mask = rng.random((20, 30)) > 0.2
    heat, _ = normalise(rng.random((20, 30)).astype(np.float32) ** 8, mask)
    mixed = mix_uniform(heat, mask, 0.25)
    assert float(mixed.sum(dtype=np.float64)) == pytest.approx(1.0, abs=1e-5)
    assert (mixed[~mask] == 0).all() and mixed[mask].min() >= 0.25 / mask.sum() - 1e-9
    np.testing.assert_allclose(mixed[mask], 0.75 * heat[mask] + 0.25 / mask.sum(), rtol=1e-5)
    assert mix_uniform(heat, mask, 0.0) is heat
    with pytest.raises(ConfigError, match="uniform share"):
        mix_uniform(heat, mask, 1.0)
