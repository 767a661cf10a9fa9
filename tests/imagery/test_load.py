from __future__ import annotations

from pathlib import Path

import pytest

from lmpath.errors import ConfigError, GeometryError
from lmpath.imagery import Imagery, load_imagery
from lmpath.params import ImageryParams


def test_public_exports() -> None:
    import lmpath.imagery as mod

    assert set(mod.__all__) >= {"Imagery", "load_imagery", "reproject_raster"}
    assert all(hasattr(mod, name) for name in mod.__all__)


def test_unknown_source_is_a_config_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"nowhere\.tif"):
        load_imagery(str(tmp_path / "nowhere.tif"), (15.0, 52.0, 15.01, 52.01), ImageryParams())


def test_bad_bounds_name_the_value() -> None:
    with pytest.raises(GeometryError, match="out of order"):
        load_imagery("esri", (15.0, 52.0, 14.0, 52.01), ImageryParams())


def test_margin_must_not_be_negative() -> None:
    with pytest.raises(ConfigError, match="margin_m"):
        ImageryParams(margin_m=-1.0)


def test_imagery_refuses_non_rgb8() -> None:
    import numpy as np
    from affine import Affine

    from lmpath.types import GeoRaster

    r = GeoRaster(np.zeros((2, 2), np.uint8), Affine.identity(), "EPSG:3857")
    with pytest.raises(ValueError, match="uint8"):
        Imagery(r, None, "x", None, 0.0)
