from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon

from lmpath.context.base import MapFeatures
from lmpath.context.raster import build_map_prior, fuse_priors, label_masks
from lmpath.context.rules import rule_for
from lmpath.errors import ContextError
from lmpath.types import GeoRaster, Label, LabelSet
from tests.context.conftest import lonlat


def _feats(*items: tuple[object, dict[str, str], str]) -> MapFeatures:
    return MapFeatures(
        tuple(g for g, _, _ in items),  # type: ignore[misc]
        tuple(t for _, t, _ in items),
        tuple(k for _, _, k in items),  # type: ignore[misc]
        "test",
    )


def _lot() -> Polygon:
    return Polygon(lonlat([(20, 20), (60, 20), (60, 50), (20, 50)]))


def test_area_fills_its_polygon(grid: GeoRaster) -> None:
    masks, counts = label_masks(
        _feats((_lot(), {"amenity": "parking"}, "area")), [rule_for("parking lot")], grid
    )
    m = masks["parking lot"]
    assert counts["parking lot"] == 1
    assert m.sum() == pytest.approx(40 * 30, rel=0.02)  # 1 m pixels
    assert m[100 - 35, 40] == 1 and m[100 - 80, 150] == 0


def test_line_is_buffered_by_its_tagged_width(grid: GeoRaster) -> None:
    road = LineString(lonlat([(0, 50), (200, 50)]))
    for tags, width in (
        ({"highway": "residential"}, 7.0),
        ({"highway": "primary", "lanes": "4"}, 14.0),
    ):
        masks, _ = label_masks(_feats((road, tags, "line")), [rule_for("road")], grid)
        assert masks["road"].sum() / 200 == pytest.approx(width, abs=1.01)


def test_point_becomes_a_disc(grid: GeoRaster) -> None:
    (xy,) = lonlat([(100, 50)])
    masks, _ = label_masks(
        _feats((Point(xy), {"amenity": "parking"}, "point")), [rule_for("parking lot")], grid
    )
    r = rule_for("parking lot").point_radius_m  # type: ignore[union-attr]
    assert masks["parking lot"].sum() == pytest.approx(np.pi * r * r, rel=0.15)


def test_near_kernel_decays_with_distance(grid: GeoRaster) -> None:
    path = LineString(lonlat([(0, 50), (200, 50)]))
    masks, _ = label_masks(_feats((path, {"highway": "path"}, "line")), [rule_for("trail")], grid)
    m = masks["trail"]
    col = m[:, 100]
    assert col[50] == 1.0
    # 30 m from the path's edge (1 m half-width): exp(-1) of the kernel
    assert col[50 - 31] == pytest.approx(np.exp(-1.0), abs=0.05)
    assert np.all(np.diff(col[:50]) >= 0)  # rises towards the path


def test_edge_rule_draws_the_boundary_band(grid: GeoRaster) -> None:
    wood = Polygon(lonlat([(20, 10), (180, 10), (180, 90), (20, 90)]))
    f = _feats((wood, {"natural": "wood"}, "area"))
    masks, _ = label_masks(f, [rule_for("forest edge"), rule_for("forest")], grid)
    assert masks["forest edge"][50, 100] == 0 and masks["forest edge"][50, 20] == 1
    assert masks["forest"][50, 100] == 1


def test_far_features_are_not_counted(grid: GeoRaster) -> None:
    far = Polygon(lonlat([(5000, 5000), (5050, 5000), (5050, 5050)]))
    _, counts = label_masks(
        _feats((far, {"amenity": "parking"}, "area")), [rule_for("parking lot")], grid
    )
    assert counts["parking lot"] == 0


def test_map_prior_weights_labels_and_normalises(grid: GeoRaster) -> None:
    road = LineString(lonlat([(0, 80), (200, 80)]))
    f = _feats((_lot(), {"amenity": "parking"}, "area"), (road, {"highway": "service"}, "line"))
    labels = LabelSet("car", (Label("parking lot", 1.0), Label("road", 0.5), Label("volcano")), "t")
    mask = np.ones((100, 200), bool)
    mask[:, 150:] = False
    prior = build_map_prior(f, labels, grid, mask)
    h = prior.heatmap.data
    assert h.dtype == np.float32 and float(h.sum(dtype=np.float64)) == pytest.approx(1.0, abs=1e-5)
    assert h[:, 150:].sum() == 0
    assert h[100 - 35, 40] == pytest.approx(2 * h[100 - 80, 100], rel=1e-5)  # weight 1 vs 0.5
    for rule in ("sum", "max"):
        even = build_map_prior(f, labels, grid, mask, fusion=rule).heatmap.data
        assert even[100 - 35, 40] == pytest.approx(even[100 - 80, 100], rel=1e-5)
    with pytest.raises(ContextError, match="unknown fusion rule"):
        build_map_prior(f, labels, grid, mask, fusion="mean")
    assert prior.unsupported == ("volcano",)
    assert prior.feature_counts == {"parking lot": 1, "road": 1}
    assert any("volcano" in w for w in prior.warnings)


def test_map_prior_without_features_is_uniform_with_a_warning(grid: GeoRaster) -> None:
    prior = build_map_prior(_feats(), LabelSet("car", (Label("parking lot"),), "t"), grid)
    assert np.allclose(prior.heatmap.data, 1 / (100 * 200))
    assert any("no mapped feature" in w for w in prior.warnings)


def test_non_square_pixels_and_bad_mask_are_errors(grid: GeoRaster) -> None:
    from affine import Affine

    lonlat_grid = GeoRaster(grid.data, Affine(1e-5, 0, 24, 0, -1e-5, 60), "EPSG:4326")
    with pytest.raises(ContextError, match="metric CRS"):
        label_masks(_feats(), [rule_for("road")], lonlat_grid)  # type: ignore[list-item]
    odd = GeoRaster(grid.data, Affine(1, 0, 0, 0, -2, 0), grid.crs)
    with pytest.raises(ContextError, match="square pixels"):
        label_masks(_feats(), [rule_for("road")], odd)  # type: ignore[list-item]
    with pytest.raises(ContextError, match="search mask"):
        build_map_prior(_feats(), LabelSet("x", (Label("road"),), "t"), grid, np.ones((3, 3), bool))


def test_fuse_priors_is_a_normalised_mixture() -> None:
    rng = np.random.default_rng(0)
    a, b = rng.random((2, 20, 30))
    mask = rng.random((20, 30)) > 0.3
    a, b = (np.where(mask, x, 0) / np.where(mask, x, 0).sum() for x in (a, b))
    for w in (0.0, 0.3, 1.0):
        f = fuse_priors(a, b, w, mask)
        assert f.sum() == pytest.approx(1.0) and f[~mask].sum() == 0
    assert np.allclose(fuse_priors(a, b, 0.0, mask), a)
    with pytest.raises(ContextError):
        fuse_priors(a, b, 1.5, mask)
