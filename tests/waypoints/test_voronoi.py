from __future__ import annotations

import numpy as np
import pytest
from affine import Affine

from lmpath.errors import GeometryError
from lmpath.types import GeoRaster
from lmpath.waypoints.voronoi import cell_probabilities, effective_cells


def _raster(data: np.ndarray, px: float = 1.0) -> GeoRaster:
    return GeoRaster(
        data.astype(np.float32), Affine(px, 0, 0, 0, -px, data.shape[0] * px), "EPSG:32632"
    )


def test_paper_formula_and_mass_agree_with_brute_force() -> None:
    rng = np.random.default_rng(3)
    h = rng.random((40, 60))
    mask = np.ones_like(h, bool)
    mask[:, :7] = False  # a clipped edge: cells differ in area
    wp = rng.uniform([0, 0], [60, 40], (9, 2))
    heat = _raster(h / h[mask].sum())
    # Brute force: assign every pixel by explicit distances.
    rr, cc = np.nonzero(mask)
    centres = np.column_stack([cc + 0.5, 40 - (rr + 0.5)])
    owner = np.argmin(((centres[:, None, :] - wp[None]) ** 2).sum(-1), axis=1)
    mass = np.array([heat.data[rr, cc][owner == i].sum() for i in range(9)])
    area = np.array([(owner == i).sum() for i in range(9)], float)
    paper = cell_probabilities(wp, heat, mask, weighting="paper")
    np.testing.assert_allclose(paper.p, (mass / area) / (mass / area).sum(), rtol=1e-5)
    np.testing.assert_allclose(paper.cell_area_m2, area)
    by_mass = cell_probabilities(wp, heat, mask, weighting="mass")
    np.testing.assert_allclose(by_mass.p, mass / mass.sum(), rtol=1e-5)
    assert by_mass.p.sum() == pytest.approx(1.0)


def test_pixel_size_and_chunking_do_not_matter() -> None:
    h = np.zeros((20, 20))
    h[:, 10:] = 1.0
    wp = np.array([[5.0, 10.0], [15.0, 10.0]]) * 2
    a = cell_probabilities(wp, _raster(h, px=2.0), np.ones((20, 20), bool), chunk=7)
    np.testing.assert_allclose(a.p, [0.0, 1.0])
    np.testing.assert_allclose(a.cell_area_m2, [800.0, 800.0])


def test_errors() -> None:
    h = _raster(np.ones((5, 5)))
    with pytest.raises(GeometryError, match="no waypoints"):
        cell_probabilities(np.empty((0, 2)), h, np.ones((5, 5), bool))
    with pytest.raises(GeometryError, match="no pixel"):
        cell_probabilities(np.array([[1.0, 1.0]]), h, np.zeros((5, 5), bool))
    with pytest.raises(GeometryError, match="weighting"):
        cell_probabilities(np.array([[1.0, 1.0]]), h, np.ones((5, 5), bool), weighting="x")


def test_effective_cells_counts_equally_likely_cells() -> None:
    assert effective_cells(np.full(7, 1 / 7)) == pytest.approx(7.0)
    assert effective_cells(np.array([0.0, 3.0, 0.0])) == pytest.approx(1.0)
    # two cells holding the mass equally, whatever the scale and the empty cells
    assert effective_cells(np.array([5.0, 0.0, 5.0, 0.0])) == pytest.approx(2.0)
    # concentrating mass lowers it
    assert effective_cells(np.array([0.7, 0.1, 0.1, 0.1])) < effective_cells(np.full(4, 0.25))
    assert effective_cells(np.zeros(3)) == 0.0
