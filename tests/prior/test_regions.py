"""The fast morphology and per-component statistics give exactly what the plain scipy calls give."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage as ndi

from lmpath.prior.regions import FAST, SCIPY


def _masks() -> list[np.ndarray]:
    rng = np.random.default_rng(7)
    out = []
    for shape, blur in [((60, 80), 1), ((60, 80), 4), ((97, 41), 9), ((33, 33), 2)]:
        noise = rng.random(shape)
        out.append(ndi.uniform_filter(noise, blur) > 0.5 if blur > 1 else noise > 0.6)
    full = np.ones((40, 50), bool)
    touching = np.zeros((40, 50), bool)
    touching[:25, :] = True  # a band along the top edge, full width
    touching[30:, 44:] = True  # a block in the bottom-right corner
    corner_hole = np.ones((40, 50), bool)
    corner_hole[0, 0] = False
    island = np.zeros((60, 70), bool)
    island[25:33, 30:41] = True  # far from every edge: the crops stay inside the array
    island[28:30, 33:36] = False
    island[27, 45] = True
    return [*out, full, ~full, touching, corner_hole, np.ones((1, 1), bool), island]


MASKS = _masks()
IDS = ["sparse", "blobs", "tall", "small", "full", "empty", "edges", "corner-hole", "1px", "island"]


@pytest.mark.parametrize("mask", MASKS, ids=IDS)
@pytest.mark.parametrize("radius", [1.0, 2.5, 5.000000000000001, 12.0])
def test_opening_is_the_same(mask: np.ndarray, radius: float) -> None:
    np.testing.assert_array_equal(FAST.opening(mask, radius), SCIPY.opening(mask, radius))


@pytest.mark.parametrize("mask", MASKS, ids=IDS)
def test_edt_closing_holes_erosion_dilation_are_the_same(mask: np.ndarray) -> None:
    np.testing.assert_array_equal(FAST.edt(mask), SCIPY.edt(mask))
    for k in (1, 3):
        np.testing.assert_array_equal(FAST.closing(mask, k), SCIPY.closing(mask, k))
        np.testing.assert_array_equal(FAST.erode(mask, k), SCIPY.erode(mask, k))
        np.testing.assert_array_equal(FAST.dilate(mask, k), SCIPY.dilate(mask, k))
    for area in (1.0, 6.0, 1e9):
        np.testing.assert_array_equal(FAST.small_holes(mask, area), SCIPY.small_holes(mask, area))


@pytest.mark.parametrize("mask", MASKS, ids=IDS)
def test_component_statistics_are_the_same(mask: np.ndarray) -> None:
    rng = np.random.default_rng(3)
    labels, n = FAST.label(mask)
    ref_labels, ref_n = SCIPY.label(mask)
    assert n == ref_n
    # The numbering may differ; the components (as pixel sets) may not.
    pairs = set(zip(labels[mask].tolist(), ref_labels[mask].tolist(), strict=True))
    assert len(pairs) == n
    if not n:
        return
    values = rng.random(mask.shape).astype(np.float32)
    inside = rng.random(mask.shape) > 0.5
    wanted = rng.random(n) > 0.3
    inner = labels * FAST.erode(mask, 1)  # some components keep no pixel
    np.testing.assert_array_equal(
        FAST.comp_max(values, labels, n), SCIPY.comp_max(values, labels, n)
    )
    np.testing.assert_array_equal(
        FAST.comp_any(inside, labels, n), SCIPY.comp_any(inside, labels, n)
    )
    np.testing.assert_array_equal(
        FAST.comp_count(inside, labels, n), SCIPY.comp_count(inside, labels, n)
    )
    np.testing.assert_array_equal(
        FAST.comp_mean(values, inner, n), SCIPY.comp_mean(values, inner, n)
    )
    fast_med = FAST.comp_median(values, labels, n, wanted)
    np.testing.assert_array_equal(
        fast_med[wanted], SCIPY.comp_median(values, labels, n, wanted)[wanted]
    )
    for ring in (1, 4):
        np.testing.assert_array_equal(
            FAST.ring_share(labels, n, inside, ring), SCIPY.ring_share(labels, n, inside, ring)
        )


@pytest.mark.parametrize("mask", MASKS, ids=IDS)
def test_component_boxes_and_areas_are_the_same(mask: np.ndarray) -> None:
    fast, ref = FAST.components(mask), SCIPY.components(mask)
    assert fast.n == ref.n
    if not fast.n:
        return
    # Match the numberings through one pixel of each component.
    first = {}
    for lab, ref_lab in zip(fast.labels[mask].tolist(), ref.labels[mask].tolist(), strict=True):
        first.setdefault(lab, ref_lab)
    order = np.array([first[i] - 1 for i in range(1, fast.n + 1)])
    for key in ("top", "left", "bottom", "right", "area"):
        np.testing.assert_array_equal(getattr(fast, key), getattr(ref, key)[order], err_msg=key)
