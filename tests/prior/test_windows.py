from __future__ import annotations

import numpy as np
import pytest
from affine import Affine
from hypothesis import given, settings
from hypothesis import strategies as st

from lmpath.errors import ConfigError
from lmpath.prior.windows import (
    ProcessPoolWindowExecutor,
    SerialExecutor,
    ground_pixel_size,
    make_executor,
    window_grid,
)
from lmpath.types import GeoRaster


def _coverage(shape: tuple[int, int], specs: list) -> np.ndarray:
    cov = np.zeros(shape, np.int32)
    for s in specs:
        cov[s.slices] += 1
    return cov


@settings(max_examples=60, deadline=None)
@given(
    h=st.integers(1, 70),
    w=st.integers(1, 70),
    side=st.integers(1, 40),
    overlap=st.sampled_from([0.0, 0.5, 0.75, 0.9]),
)
def test_grid_covers_every_pixel_with_full_size_windows(
    h: int, w: int, side: int, overlap: float
) -> None:
    specs = window_grid((h, w), (side, side), overlap)
    assert _coverage((h, w), specs).min() >= 1
    for s in specs:
        assert (s.height, s.width) == (min(side, h), min(side, w))
        assert s.row0 >= 0 and s.col0 >= 0
        assert s.row0 + s.height <= h and s.col0 + s.width <= w
    assert [s.index for s in specs] == list(range(len(specs)))


def test_stride_follows_overlap_and_last_window_is_flush() -> None:
    specs = window_grid((100, 100), (40, 40), 0.75)
    rows = sorted({s.row0 for s in specs})
    assert rows[:3] == [0, 10, 20]
    assert rows[-1] == 60  # flush with the bottom edge
    # 75 % overlap: an interior pixel sits in (1 / 0.25)^2 = 16 windows
    assert _coverage((100, 100), specs)[50, 50] == 16


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), side=st.integers(2, 20))
def test_masked_grid_covers_every_mask_pixel_and_skips_empty_windows(seed: int, side: int) -> None:
    rng = np.random.default_rng(seed)
    mask = np.zeros((50, 60), bool)
    r, c = rng.integers(0, 40), rng.integers(0, 50)
    mask[r : r + rng.integers(1, 10), c : c + rng.integers(1, 10)] = True
    specs = window_grid(mask.shape, (side, side), 0.5, mask=mask)
    cov = _coverage(mask.shape, specs)
    assert cov[mask].min() >= 1
    assert all(mask[s.slices].any() for s in specs)
    assert len(specs) <= len(window_grid(mask.shape, (side, side), 0.5))


def test_empty_mask_gives_no_window_and_bad_overlap_is_refused() -> None:
    assert window_grid((5, 5), (2, 2), 0.5, mask=np.zeros((5, 5), bool)) == []
    with pytest.raises(ConfigError, match="overlap"):
        window_grid((5, 5), (2, 2), 1.0)


def test_ground_pixel_size_utm_webmercator_and_geographic() -> None:
    utm = GeoRaster(np.zeros((4, 4), np.uint8), Affine(0.5, 0, 500_000, 0, -0.5, 5e6), "EPSG:32632")
    sx, sy = ground_pixel_size(utm)
    assert sx == pytest.approx(0.5 / 0.9996, rel=1e-3) and sy == pytest.approx(
        0.5 / 0.9996, rel=2e-3
    )
    # Web Mercator at 60 degrees north: a CRS metre is half a ground metre.
    y60 = 8_399_737.89
    merc = GeoRaster(np.zeros((4, 4), np.uint8), Affine(1, 0, 0, 0, -1, y60), "EPSG:3857")
    mx, my = ground_pixel_size(merc)
    assert mx == pytest.approx(0.5, rel=5e-3) and my == pytest.approx(0.5, rel=5e-3)
    geo = GeoRaster(np.zeros((4, 4), np.uint8), Affine(1e-5, 0, 13.4, 0, -1e-5, 52.5), "EPSG:4326")
    gx, gy = ground_pixel_size(geo)
    assert gx == pytest.approx(0.678, rel=5e-3) and gy == pytest.approx(1.113, rel=5e-3)


def _square(x: int) -> int:
    return x * x


def test_executors_return_results_in_order() -> None:
    items = list(range(23))
    want = [x * x for x in items]
    assert list(SerialExecutor().map(_square, items)) == want
    assert list(ProcessPoolWindowExecutor(2, in_flight=3).map(_square, iter(items))) == want
    assert isinstance(make_executor(1), SerialExecutor)
    with pytest.raises(ConfigError, match="workers"):
        ProcessPoolWindowExecutor(0)
