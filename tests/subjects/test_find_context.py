"""The ``shares`` context: each find feature holds its share of each distance ring."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lmpath.errors import ConfigError
from lmpath.params import Params
from lmpath.subjects import fuse_ring, ring_density
from lmpath.subjects.find_context import find_share_context, ring_bands
from lmpath.subjects.ring import RING_SHARES, DistanceRing

RING = DistanceRing((0.01, 0.02, 0.03, 0.04))  # 10 / 20 / 30 / 40 m, 80 m


def _grid() -> tuple[np.ndarray, np.ndarray]:
    """Distances of a 1 m grid 0-60 m east of the IPP (one row) and its mask."""
    dist = np.arange(60, dtype=np.float64)[None, :] + 0.5
    return dist, np.ones(dist.shape, bool)


def test_each_feature_holds_its_share_of_each_ring() -> None:
    dist, mask = _grid()
    trail = np.zeros(dist.shape)
    trail[0, ::10] = 1.0  # one pixel in ten: a narrow feature
    field = 1.0 - trail
    shares = {"trail": 0.25, "field": 0.14}
    ctx = find_share_context({"trail": trail, "field": field}, shares, dist, RING, mask)
    ring = ring_density(dist, RING)
    heat = fuse_ring(ring, ctx, mask).astype(np.float64)
    bands = ring_bands(dist, RING)
    # each ring keeps the ring model's mass inside the fence (a row of pixels here)
    in_fence = np.array([ring[bands == b].sum() for b in range(5)]) / ring.sum()
    assert in_fence[0] / in_fence[1] == pytest.approx(RING_SHARES[0] / RING_SHARES[1] * 3)
    for b in range(5):
        sel = bands == b
        assert heat[sel].sum() == pytest.approx(in_fence[b], rel=1e-5)
        on_trail = heat[sel & (trail > 0)].sum() / heat[sel].sum()
        assert on_trail == pytest.approx(0.25 / 0.39, rel=1e-5)
    # the narrow trail is far denser per pixel than the field (a per-pixel weight would not be)
    assert heat[0, 0] / heat[0, 1] == pytest.approx((0.25 / 1) / (0.14 / 9), rel=1e-5)


def test_shares_over_the_area_then_times_the_ring() -> None:
    """``per_ring=False`` (the default ``shares`` rule): the shares hold over the whole area."""
    dist, mask = _grid()
    hut = np.zeros(dist.shape)
    hut[0, 35] = 1.0  # only in the 30-40 m ring
    field = 1.0 - hut
    masks = {"hut": hut, "field": field}
    ctx = find_share_context(masks, {"hut": 0.13, "field": 0.14}, dist, RING, mask, per_ring=False)
    assert ctx.mean() == pytest.approx(1.0, rel=1e-6)
    assert ctx[0, 35] == pytest.approx(60 * 0.13 / 0.27, rel=1e-6)
    assert ctx[0, 0] == pytest.approx(60 / 59 * 0.14 / 0.27, rel=1e-6)
    # per ring, the hut's share is all of its ring's: it holds more than over the area
    ring_ctx = find_share_context(masks, {"hut": 0.13, "field": 0.14}, dist, RING, mask)
    assert ring_ctx[0, 35] == pytest.approx(10 * 0.13 / 0.27, rel=1e-6)
    assert ring_ctx[0, 0] == pytest.approx(1.0) != ctx[0, 0]


def test_absent_feature_share_goes_to_the_features_present() -> None:
    dist, mask = _grid()
    hut = np.zeros(dist.shape)
    hut[0, 35] = 1.0  # only in the 30-40 m ring
    field = np.ones(dist.shape)
    field[0, 35] = 0.0
    ctx = find_share_context({"hut": hut, "field": field}, {"hut": 0.13, "field": 0.14}, dist,
                             RING, mask)  # fmt: skip
    bands = ring_bands(dist, RING)
    for b in range(5):
        sel = bands == b
        assert ctx[sel].mean() == pytest.approx(1.0, rel=1e-6)
    assert ctx[bands == 0] == pytest.approx(1.0)  # field alone: uniform in its ring
    assert ctx[0, 35] == pytest.approx(10 * 0.13 / 0.27, rel=1e-6)


def test_no_feature_in_a_ring_leaves_the_ring_alone_and_outside_is_zero() -> None:
    dist, mask = _grid()
    mask[0, 50:] = False
    pond = np.zeros(dist.shape)
    pond[0, 12] = 1.0
    ctx = find_share_context({"pond": pond, "rock": np.zeros(dist.shape)},
                             {"pond": 0.08, "rock": 0.04, "unmapped": 0.5}, dist, RING, mask)  # fmt: skip
    bands = ring_bands(dist, RING)
    assert ctx[0, 12] == pytest.approx(10.0) and not ctx[(bands == 1) & (pond == 0)].any()
    assert np.all(ctx[(bands != 1) & mask] == 1.0) and not ctx[~mask].any()


def test_bad_input_is_a_config_error() -> None:
    dist, mask = _grid()
    with pytest.raises(ConfigError, match="differ"):
        find_share_context({"a": np.ones(dist.shape)}, {"a": 1.0}, dist, RING, mask[:, :10])
    with pytest.raises(ConfigError, match="finite"):
        find_share_context({"a": np.ones(dist.shape)}, {"a": float("inf")}, dist, RING, mask)
    with pytest.raises(ConfigError, match="context_rule"):
        Params().replace("subject", context_rule="area")


def _hiker_log_p(rule: str, tmp_path: Path) -> tuple[float, str]:
    """Mean log cell probability of the hikers of a small wilderness (map context, ring x map)."""
    from scipy.spatial import cKDTree

    from lmpath.demo.wilderness import make_wilderness, write_wilderness
    from lmpath.pipeline import run_plan
    from lmpath.simulation.targets import inside_area

    wild = make_wilderness(0, size_m=(800.0, 600.0), gsd_m=2.0)
    files = write_wilderness(wild, tmp_path / rule)
    params = (
        Params()
        .replace("survey", altitude_m=80.0)
        .replace("planner", name="greedy")
        .replace("subject", ipp=wild.ipp_latlon, context_rule=rule)
    )
    outcome = run_plan(files["plan"], "lost hiker", params, context=str(files["map"]))
    xy = outcome.area.frame.to_local(wild.frame.to_wgs84(wild.hikers_xy))
    xy = xy[inside_area(outcome.area, xy)]
    cell = cKDTree(outcome.waypoints.xy).query(xy)[1]
    p = np.asarray(outcome.waypoints.p, np.float64)[cell]
    return float(np.mean(np.log(p))), outcome.prior_info["subject"]["context"]


def test_shares_rule_gives_the_wilderness_hikers_more_probability(tmp_path: Path) -> None:
    """The floor: on the wilderness demo's map the shares rule gives its hikers' cells a higher
    geometric-mean probability than the per-pixel weights (measured 1.39x on this 800 x 600 m
    scene of seed 0; 1.36-1.54x on seeds 0-2); the floor is 1.2x."""
    shares, how = _hiker_log_p("shares", tmp_path)
    weights, old = _hiker_log_p("weights", tmp_path)
    assert how == "map find shares" and old == "prior"
    assert np.exp(shares - weights) > 1.2


def test_subject_prior_uses_the_map_shares_unless_the_map_is_empty_or_weights() -> None:
    from affine import Affine
    from shapely.geometry import box

    from lmpath.geo.frame import LocalFrame
    from lmpath.params import SubjectParams
    from lmpath.subjects.prior import Subject, subject_prior
    from lmpath.types import GeoRaster, SearchArea

    area = SearchArea(LocalFrame("EPSG:32633"), box(0, 0, 100, 50), (), box(0, 0, 100, 50), [1, 1])
    image = GeoRaster(np.ones((5, 10), np.float32), Affine(10, 0, 0, 0, -10, 50), "EPSG:32633")
    mask = np.ones((5, 10), bool)
    trail = np.zeros((5, 10))
    trail[2, :] = 1.0
    hiker = Subject("hiker", "--subject")
    args = (hiker, image, mask, area)

    def run(params: SubjectParams, masks: dict[str, np.ndarray]) -> tuple[np.ndarray, str]:
        heat, info, _ = subject_prior(*args, params, map_masks=masks, map_weights={"trail": 1.0})
        return np.asarray(heat.data), info["context"]

    heat, how = run(SubjectParams(), {"trail": trail})
    assert how == "map find shares" and heat[2].sum() == pytest.approx(1.0, abs=1e-6)
    heat, how = run(SubjectParams(), {"trail": np.zeros((5, 10))})  # nothing mapped: the image
    assert how == "prior" and heat[2].sum() == pytest.approx(heat[1].sum(), rel=1e-4)
    heat, how = run(SubjectParams(context_rule="weights"), {"trail": trail})
    assert how == "prior" and heat[2].sum() < 0.5
