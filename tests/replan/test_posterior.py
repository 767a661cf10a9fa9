from __future__ import annotations

import numpy as np
import pytest
from affine import Affine

from lmpath.errors import ConfigError
from lmpath.replan.posterior import look_counts, posterior
from lmpath.types import GeoRaster

HEAT = GeoRaster(np.full((10, 20), 1 / 200, np.float32), Affine(1, 0, 0, 0, -1, 10), "EPSG:32633")


def test_footprints_count_the_pixels_they_cover() -> None:
    # a 4 (across) x 6 (along) footprint at (10, 5), lines along x: 6 columns by 4 rows
    k = look_counts(HEAT, np.array([[10.0, 5.0]]), (4.0, 6.0), 0.0)
    assert k.sum() == 24 and k[3:7, 7:13].all()
    # turned 90 degrees: along y now, 6 rows by 4 columns
    k90 = look_counts(HEAT, np.array([[10.0, 5.0]]), (4.0, 6.0), np.pi / 2)
    assert k90.sum() == 24 and k90[2:8, 8:12].all()
    two = look_counts(HEAT, np.array([[10.0, 5.0], [12.0, 5.0]]), (4.0, 6.0), 0.0)
    assert two.max() == 2 and two.sum() == 48


def test_posterior_is_bayes_for_a_miss() -> None:
    photos = np.array([[10.0, 5.0], [10.0, 5.0], [3.0, 3.0]])
    post = posterior(HEAT, photos, (4.0, 6.0), 0.0, p_detect=0.8)
    k = look_counts(HEAT, photos, (4.0, 6.0), 0.0)
    want = (1 / 200) * 0.2**k
    assert np.allclose(post.data, want / want.sum(), rtol=1e-6)
    assert float(post.data.sum()) == pytest.approx(1.0)
    # the probability the photos would have found the target is what the miss removes
    assert np.allclose(post.data[k == 0], post.data[k == 0][0])


def test_no_probability_left_is_an_error() -> None:
    big = np.array([[10.0, 5.0]])
    with pytest.raises(ConfigError, match="nothing is left"):
        posterior(HEAT, big, (40.0, 40.0), 0.0, p_detect=1.0)
    with pytest.raises(ConfigError, match="p_detect"):
        posterior(HEAT, big, (4.0, 4.0), 0.0, p_detect=0.0)
