from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lmpath.params import PriorParams
from lmpath.prior import build_prior, write_prior
from lmpath.raster_io import read_geotiff

from .helpers import ChannelSegmenter, labelset, utm_image


def test_write_prior_round_trips_heatmap_and_labels(tmp_path: Path) -> None:
    img = utm_image(30, 40)
    mask = np.ones((30, 40), bool)
    mask[:5] = False
    prior = build_prior(
        img, labelset("red", "green"), PriorParams(window_m=10.0), mask=mask,
        segmenter=ChannelSegmenter(),
    )  # fmt: skip
    paths = write_prior(
        prior,
        tmp_path / "heat.tif",
        per_label_dir=tmp_path / "labels",
        overlay_png=tmp_path / "overlay.png",
        image=img,
    )
    assert [p.name for p in paths] == ["heat.tif", "red.tif", "green.tif", "overlay.png"]
    back = read_geotiff(tmp_path / "heat.tif")
    assert back.data.dtype == np.float32 and back.crs == img.crs
    assert back.transform == img.transform
    np.testing.assert_array_equal(back.data, prior.heatmap.data)
    assert float(back.data.sum(dtype=np.float64)) == pytest.approx(1.0, abs=1e-5)
    red = read_geotiff(tmp_path / "labels" / "red.tif")
    np.testing.assert_array_equal(red.data, prior.per_label["red"].data)
    assert (tmp_path / "overlay.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.tmp"))


def test_write_heatmap_only(tmp_path: Path) -> None:
    img = utm_image(10, 10)
    prior = build_prior(
        img, labelset("blue"), PriorParams(window_m=5.0), segmenter=ChannelSegmenter()
    )
    assert write_prior(prior, tmp_path / "h.tif") == [tmp_path / "h.tif"]
    write_prior(prior, tmp_path / "h2.tif", overlay_png=tmp_path / "o.png")  # no image under it
    assert (tmp_path / "o.png").stat().st_size > 0
