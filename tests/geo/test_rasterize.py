from __future__ import annotations

import numpy as np
from affine import Affine
from shapely.geometry import box

from lmpath.geo.rasterize import area_mask
from lmpath.types import GeoRaster


def test_area_mask_counts_pixel_centres() -> None:
    r = GeoRaster(np.zeros((10, 10), np.float32), Affine(1, 0, 0, 0, -1, 10), "EPSG:32632")
    m = area_mask(r, box(2, 2, 6, 5))  # x 2..6, y 2..5 -> 4 cols x 3 rows
    assert m.sum() == 12
    rows, cols = np.nonzero(m)
    assert set(cols) == {2, 3, 4, 5} and set(rows) == {5, 6, 7}
