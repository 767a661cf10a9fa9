"""The learned context prior: its features, model file, loader and segmenter."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from affine import Affine

from lmpath.errors import SegmentationError
from lmpath.params import PriorParams
from lmpath.prior import build_prior, segmenters
from lmpath.prior.context_model import (
    DISTANCES,
    FEATURE_NAMES,
    SCALES_M,
    ContextModel,
    cell_factor,
    context_features,
    context_map,
    load_context_model,
    read_context_model,
)
from lmpath.prior.context_train import fit, pick_power
from lmpath.types import GeoRaster, Label, LabelSet

N = len(FEATURE_NAMES)


def raster(data: np.ndarray, gsd: float) -> GeoRaster:
    return GeoRaster(data, Affine(gsd, 0, 500_000, 0, -gsd, 5_000_000), "EPSG:32632")


def _model(coef: np.ndarray | None = None, power: float = 1.0) -> ContextModel:
    c = np.zeros(N) if coef is None else coef
    return ContextModel(np.zeros(N), np.ones(N), c, 0.0, power=power, trained_on=("a", "b"))


def _two_halves(gsd: float, side_m: float = 60.0) -> np.ndarray:
    """Grass on the left half, grey asphalt on the right."""
    n = round(side_m / gsd)
    img = np.empty((n, n, 3), np.uint8)
    img[:, : n // 2] = (70, 140, 50)
    img[:, n // 2 :] = (120, 120, 122)
    return img


@pytest.mark.parametrize("gsd", [0.03, 0.25, 1.0, 2.0])
def test_features_are_in_metres_at_any_gsd(gsd: float) -> None:
    """The same scene at 3 cm, 25 cm, 1 m and 2 m gives the same features, cell for cell."""
    feats, k = context_features(_two_halves(gsd), gsd)
    assert feats.shape[0] == N
    assert k == cell_factor(gsd) and k * gsd == pytest.approx(max(1.0, gsd), rel=0.2)
    cell_m = k * gsd
    grey = FEATURE_NAMES.index(f"grey@{SCALES_M[0]:g}m")
    row = feats[grey, feats.shape[1] // 2]
    x = (np.arange(len(row)) + 0.5) * cell_m
    # far from the edge (half a box and more): all grass on the left, all grey on the right
    far = SCALES_M[0] / 2 + cell_m
    assert np.all(row[x < 30 - far] < 0.01) and np.all(row[x > 30 + far] > 0.99)
    dist = feats[FEATURE_NAMES.index("to_grey"), feats.shape[1] // 2]
    got_m = np.expm1(dist[np.argmin(np.abs(x - 10))])
    assert got_m == pytest.approx(20.0, abs=1.5 * cell_m)  # 10 m from the 30 m edge


def test_an_image_smaller_than_a_box_and_a_cell_is_still_served() -> None:
    img = np.full((3, 2, 3), 100, np.uint8)  # 0.75 x 0.5 m at 0.25 m: less than one 1 m cell
    m = context_map(img, 0.25, _model(np.linspace(-1, 1, N)))
    assert m.shape == (3, 2) and np.all(np.isfinite(m)) and np.all(m > 0)


def test_features_ignore_a_car_sized_fill() -> None:
    """The leakage guard: no feature sees texture, so a smooth car-sized patch of the surrounding
    colour (what the scenes' harmonic fill is) on grainy asphalt barely moves any feature."""
    rng = np.random.default_rng(0)
    gsd = 0.1
    grain = rng.normal(0, 15, (400, 400, 1)) + rng.normal(0, 2, (400, 400, 3))
    img = np.clip(110 + grain, 0, 255).astype(np.uint8)
    filled = img.copy()
    filled[180:205, 170:230] = 110  # 2.5 x 6 m of plain fill
    a, _ = context_features(img, gsd)
    b, _ = context_features(filled, gsd)
    # against the contrast between grass and asphalt (distances: against their 50 m cap)
    grass, _ = context_features(np.full((100, 100, 3), (70, 140, 50), np.uint8), gsd)
    road, _ = context_features(np.full((100, 100, 3), (110, 110, 110), np.uint8), gsd)
    ref = np.abs(grass.mean(axis=(1, 2)) - road.mean(axis=(1, 2)))
    ref[-len(DISTANCES) :] = np.log1p(50.0)
    change = np.abs(a - b).max(axis=(1, 2)) / np.maximum(ref, 0.05)
    assert change.max() < 0.05, dict(zip(FEATURE_NAMES, change.round(3), strict=True))


def test_model_round_trips_through_its_file(tmp_path: Path) -> None:
    m = _model(np.linspace(-1, 1, N), power=3.0)
    path = m.save(tmp_path / "ctx.npz")
    back = read_context_model(path)
    assert back.power == 3.0 and back.trained_on == ("a", "b")
    img = _two_halves(0.5)
    assert np.array_equal(context_map(img, 0.5, m), context_map(img, 0.5, back))
    assert load_context_model(path) is load_context_model(path)  # read once


def test_missing_and_bad_model_files_are_typed_errors(tmp_path: Path) -> None:
    with pytest.raises(SegmentationError, match="needs a model file"):
        load_context_model(None)
    missing = tmp_path / "nope.npz"
    with pytest.raises(SegmentationError, match=r"nope\.npz does not exist"):
        load_context_model(missing)
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(SegmentationError, match=r"junk\.npz"):
        read_context_model(junk)
    partial = tmp_path / "partial.npz"
    np.savez(partial, features=np.array(FEATURE_NAMES), mean=np.zeros(N))
    with pytest.raises(SegmentationError, match=r"partial\.npz lacks array"):
        read_context_model(partial)
    other = tmp_path / "other.npz"
    np.savez(other, features=np.array(["x"]))
    with pytest.raises(SegmentationError, match="not this version"):
        read_context_model(other)
    with pytest.raises(SegmentationError, match="finite"):
        ContextModel(np.zeros(N), np.ones(N), np.full(N, np.nan), 0.0)


def test_the_context_segmenter_needs_its_model_through_build_prior(tmp_path: Path) -> None:
    assert "context" in segmenters.names()
    image = raster(_two_halves(0.5), gsd=0.5)
    labels = LabelSet("car", (Label("road", 1.0), Label("parking lot", 0.5)), "test")
    with pytest.raises(SegmentationError, match="needs a model file"):
        build_prior(image, labels, PriorParams(segmenter="context"))
    grey = np.zeros(N)
    grey[FEATURE_NAMES.index(f"grey@{SCALES_M[0]:g}m")] = 8.0
    model = ContextModel(np.zeros(N), np.ones(N), grey, -4.0)  # p 0.98 on grey, 0.02 on grass
    path = model.save(tmp_path / "grey.npz")
    prior = build_prior(image, labels, PriorParams(segmenter="context", model=str(path)))
    heat = np.asarray(prior.heatmap.data)
    n = heat.shape[1]
    assert heat.sum() == pytest.approx(1.0, rel=1e-5)
    assert heat[:, 3 * n // 4].mean() > 5 * heat[:, n // 4].mean()  # the grey half
    assert heat.min() > 0  # a logistic map is never exactly zero: no part of the fence is lost


def test_fit_learns_the_side_the_targets_are_on_and_power_is_picked_on_training_cells() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(size=(2000, N))
    d = np.where(x[:, 0] > 1.0, 1.0, 20.0)  # targets near wherever feature 0 is high
    mean, scale, coef, b = fit([(x, (d <= 5).astype(float))])
    assert coef[0] > 5 * np.abs(coef[1:]).max()
    m = ContextModel(mean, scale, coef, b)
    assert pick_power(m, [(x, d)]) == 4.0  # the sharpest helps a clean signal most
    flat = ContextModel(mean, scale, np.zeros(N), 0.0)
    assert pick_power(flat, [(x, d)]) == 1.0  # no signal: no sharpening
