from __future__ import annotations

import numpy as np
import pytest
import shapely
from affine import Affine
from shapely.geometry import box

from lmpath.errors import GeometryError
from lmpath.geo.rasterize import area_mask
from lmpath.planning import TravelGraph
from lmpath.types import GeoRaster
from lmpath.waypoints import footprint, get_camera, search_waypoints
from lmpath.waypoints.voronoi import cell_probabilities
from tests.sites import site_area

CRS = "EPSG:32632"


def _uniform(x0: float, y1: float, px: float, shape: tuple[int, int]) -> GeoRaster:
    return GeoRaster(np.ones(shape, np.float32), Affine(px, 0, x0, 0, -px, y1), CRS)


def _normalised(h: GeoRaster, mask: np.ndarray) -> GeoRaster:
    d = np.where(mask, h.data, 0).astype(np.float32)
    return h.with_data(d / d.sum())


def test_site_accounting_is_exact() -> None:
    area = site_area()
    fp = footprint(get_camera("sony-ilce-qx1"), altitude_m=20.0)
    h = _uniform(-20, 240, 1.0, (260, 340))
    mask = area_mask(h, area.area)
    site = search_waypoints(
        area.area, TravelGraph(area, 5.0).reachable_region(), fp, _normalised(h, mask), mask
    )
    assert site.waypoints.p.sum() == pytest.approx(1.0)
    assert site.mass.sum() == pytest.approx(1.0)
    assert site.unreachable_cells > 0 and site.moved_cells > 0
    # uniform prior: the mass lost is the searchable area no waypoint's ground holds (the cells
    # left out and the parts of the others no photo sees), to the prior's 1 m pixels
    seen_area = sum(g.area for g in site.waypoints.ground)
    assert site.unreachable_mass == pytest.approx(1 - seen_area / area.area.area, abs=0.002)
    lost = np.setdiff1d(np.arange(len(site.cells)), site.cell_index)
    lost_area = sum(p.area for p in site.cells.pieces[lost])
    assert site.unreachable_mass >= lost_area / area.area.area - 0.002
    # each waypoint's p is the mass of its ground: grounds are disjoint, inside their cell
    ground = site.waypoints.ground
    assert shapely.union_all(ground).area == pytest.approx(seen_area, rel=1e-6)
    for g, c in zip(ground, site.cell_index, strict=True):
        assert g.difference(site.cells.pieces[c]).area < 1e-4  # snapped to 1e-6 m
    warn = site.unreachable_warning()
    assert warn is not None and f"{site.unreachable_cells} of {len(site.cells)}" in warn
    fewer = site.without(np.array([0, 1]))
    assert len(fewer.waypoints) == len(site.waypoints) - 2
    assert fewer.unreachable_cells == site.unreachable_cells + 2
    assert fewer.unreachable_mass > site.unreachable_mass
    assert fewer.waypoints.p.sum() == pytest.approx(1.0)


def test_one_coarse_pixel_gives_near_uniform_p() -> None:
    # issue 17 item 2: one 800 m pixel over the fence: every cell of equal area gets equal p
    area = box(0, 0, 280, 180).difference(box(110, 70, 160, 120))
    fp = footprint(get_camera("sony-ilce-qx1"), altitude_m=30.0)
    h = _uniform(-300, 490, 800.0, (1, 1))  # its centre (100, 90) is in the area
    mask = area_mask(h, area)
    reach = area.buffer(-1)
    site = search_waypoints(area, reach, fp, _normalised(h, mask), mask, weighting="mass")
    share = site.sampled_m2 / site.sampled_m2.sum()
    assert np.allclose(site.mass, share, atol=1e-9)
    assert site.waypoints.p.max() < 3.0 / len(site.waypoints)
    assert site.warnings and "coarser than the photo cells" in site.warnings[0]
    paper = search_waypoints(area, reach, fp, _normalised(h, mask), mask)
    full = paper.sampled_m2 > 0.99 * fp.trigger_distance_m * fp.line_spacing_m
    assert np.ptp(paper.waypoints.p[full[paper.cell_index]]) < 1e-9  # paper form: equal density


def test_coarse_pixels_spread_like_the_fine_prior_they_average() -> None:
    # a 60 x 30 m prior (as a coarse EPSG:4326 raster warps) against the same field at 1 m
    area = box(0, 0, 240, 120)
    fp = footprint(get_camera("sony-ilce-qx1"), altitude_m=20.0)
    coarse = GeoRaster(
        np.array([[1, 2, 3, 4], [4, 3, 2, 1], [1, 1, 5, 1], [2, 2, 2, 2]], np.float32),
        Affine(60, 0, 0, 0, -30, 120),
        CRS,
    )
    fine = GeoRaster(
        np.kron(coarse.data, np.ones((30, 60), np.float32)), Affine(1, 0, 0, 0, -1, 120), CRS
    )
    out = []
    for h in (coarse, fine):
        mask = area_mask(h, area)
        out.append(search_waypoints(area, area, fp, _normalised(h, mask), mask, weighting="mass"))
    assert np.allclose(out[0].mass, out[1].mass, atol=2e-3)
    assert (out[0].waypoints.p > 0).all()


def test_voronoi_form_spreads_a_coarse_pixel_too() -> None:
    # today's code gave the waypoint owning the pixel centre p = 1
    h = _uniform(-300, 500, 800.0, (1, 1))
    xs, ys = np.meshgrid(np.arange(10, 200, 20.0), np.arange(10, 200, 20.0))
    wp = np.column_stack([xs.ravel(), ys.ravel()])
    p = cell_probabilities(wp, h, np.ones((1, 1), bool)).p
    assert p.max() < 2.0 / len(wp)


def test_nothing_reachable_is_an_error() -> None:
    area = box(0, 0, 100, 100)
    fp = footprint(get_camera("sony-ilce-qx1"), altitude_m=20.0)
    h = _uniform(0, 100, 1.0, (100, 100))
    mask = area_mask(h, area)
    with pytest.raises(GeometryError, match="reachable"):
        search_waypoints(area, box(500, 500, 600, 600), fp, _normalised(h, mask), mask)
