from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import box

from lmpath.context import load
from lmpath.context.load import fence_grid, grid_bounds_lonlat, map_prior
from lmpath.errors import ContextError
from lmpath.params import ContextParams
from lmpath.types import GeoRaster, Label, LabelSet, SearchArea
from tests.context.conftest import FRAME


def _area(w: float, h: float) -> SearchArea:
    fence = box(385_000, 6_672_000, 385_000 + w, 6_672_000 + h)
    return SearchArea(FRAME, fence, (), fence, np.array([385_001.0, 6_672_001.0]))


def test_fence_grid_covers_the_fence_and_coarsens_huge_ones(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    g = fence_grid(_area(200, 100), 1.0)
    assert (g.height, g.width) == (100, 200) and g.bounds == (
        385_000,
        6_672_000,
        385_200,
        6_672_100,
    )
    monkeypatch.setattr(load, "MAX_GRID_PIXELS", 5_000)
    big = fence_grid(_area(200, 100), 1.0)
    assert big.height * big.width <= 5_200 and big.pixel_size[0] == pytest.approx(2.0)


def test_grid_bounds_lonlat_contain_the_grid(grid: GeoRaster) -> None:
    lon0, lat0, lon1, lat1 = grid_bounds_lonlat(grid, margin_m=0.0)
    pts = FRAME.to_wgs84(np.array([[385_000.0, 6_672_000.0], [385_200.0, 6_672_100.0]]))
    assert lon0 <= pts[:, 0].min() and lon1 >= pts[:, 0].max()
    assert lat0 <= pts[:, 1].min() and lat1 >= pts[:, 1].max()


def test_map_prior_needs_an_area_or_a_grid() -> None:
    with pytest.raises(ContextError, match="needs a search area or a grid"):
        map_prior("x.osm", LabelSet("car", (Label("road"),), "t"), ContextParams())
