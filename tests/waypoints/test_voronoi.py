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


def test_coarse_part_masses_equal_the_exact_overlay_of_each_part() -> None:
    """Coarse pixels: a whole cell's part takes the cell's figures, a split cell's parts are
    overlaid one by one; both agree with intersecting every part with every pixel."""
    import shapely
    from shapely.geometry import box

    from lmpath.waypoints.lattice import lattice_cells
    from lmpath.waypoints.voronoi import part_masses

    area = box(0, 0, 100, 50)
    rng = np.random.default_rng(5)
    heat = GeoRaster(
        rng.random((3, 4)).astype(np.float32), Affine(30, 0, -10, 0, -30, 70), "EPSG:32632"
    )
    mask = np.ones((3, 4), bool)
    cells = lattice_cells(area, along_m=25, across_m=25, angle=0.0)
    n = len(cells)
    part_cell, parts = [], []
    for i, piece in enumerate(cells.pieces):
        if i % 3 == 0:  # split in two halves
            x0, y0, x1, y1 = piece.bounds
            xm = (x0 + x1) / 2
            parts += [
                piece.intersection(box(x0, y0, xm, y1)),
                piece.intersection(box(xm, y0, x1, y1)),
            ]
            part_cell += [i, i]
        else:
            parts.append(piece)
            part_cell.append(i)
    pc, pg = np.array(part_cell), np.array(parts, dtype=object)
    whole = np.array([i % 3 != 0 for i in range(n)])
    mass, sampled, pmass, psampled = part_masses(cells, pc, pg, whole, heat, mask, area=area)
    # reference: every part against every pixel box
    t = heat.transform
    ref_m, ref_a = np.zeros(len(pg)), np.zeros(len(pg))
    for r in range(3):
        for c in range(4):
            px = box(t.c + c * t.a, t.f + (r + 1) * t.e, t.c + (c + 1) * t.a, t.f + r * t.e)
            inter = shapely.area(shapely.intersection(pg, px))
            ref_m += heat.data[r, c] * inter / heat.pixel_area
            ref_a += inter
    np.testing.assert_allclose(pmass, ref_m, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(psampled, ref_a, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(np.bincount(pc, weights=pmass, minlength=n), mass, rtol=1e-9)
    assert sampled.sum() == pytest.approx(area.area)
