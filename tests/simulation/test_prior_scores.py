"""Lift and MapScore rank score."""

from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import SimulationError
from lmpath.simulation.prior_scores import lift, rank_score, rank_scores


def test_uniform_scores_zero_and_lift_one() -> None:
    prior = np.full((10, 10), 0.01)
    mask = np.ones((10, 10), bool)
    targets = np.array([[0, 0], [5, 5], [9, 3]])
    assert rank_score(prior, mask, targets) == pytest.approx(0.0)
    assert lift(prior, mask, targets, radius_px=2) == pytest.approx(1.0)


def test_peak_on_target_scores_near_one() -> None:
    prior = np.zeros((100, 100))
    prior[40, 60] = 1.0
    mask = np.ones_like(prior, bool)
    r = rank_score(prior, mask, np.array([[40, 60]]))
    assert r == pytest.approx(1 - 1 / 10000)
    # the same map scores a target elsewhere below zero (it ties with almost every pixel)
    assert rank_score(prior, mask, np.array([[0, 0]])) < 0


def test_mask_excludes_pixels_and_targets() -> None:
    prior = np.arange(16, dtype=float).reshape(4, 4)
    mask = np.zeros((4, 4), bool)
    mask[:2] = True  # values 0..7
    # value 7 is the best of the 8 area pixels: r = 0.5 / 8
    assert rank_scores(prior, mask, np.array([[1, 3], [3, 3]])).tolist() == [
        pytest.approx((0.5 - 0.5 / 8) / 0.5)
    ]
    with pytest.raises(SimulationError, match="no target"):
        rank_score(prior, mask, np.array([[3, 3]]))


def test_lift_radius_counts_each_pixel_once() -> None:
    prior = np.ones((20, 20))
    prior[10, 10] = 21.0  # mean over the area: (399 + 21) / 400 = 1.05
    mask = np.ones_like(prior, bool)
    one = lift(prior, mask, np.array([[10, 10], [10, 10]]), radius_px=1)
    # the disc of radius 1 holds 5 pixels: (21 + 4) / 5 = 5 over a mean of 1.05
    assert one == pytest.approx(5.0 / 1.05)


def test_shape_mismatch_is_an_error() -> None:
    with pytest.raises(SimulationError, match="shape"):
        rank_score(np.ones((3, 3)), np.ones((2, 2), bool), np.array([[0, 0]]))
