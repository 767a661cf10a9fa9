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


def test_mapbox_without_token_fails_before_any_request() -> None:
    import httpx

    def refuse(request: httpx.Request) -> httpx.Response:
        raise AssertionError("no request may be sent without the token")

    with (
        httpx.Client(transport=httpx.MockTransport(refuse)) as client,
        pytest.raises(ConfigError, match="MAPBOX_ACCESS_TOKEN"),
    ):
        load_imagery("mapbox", (15.0, 52.0, 15.01, 52.01), ImageryParams(), client=client)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("tile_size", 300),
        ("concurrency", 0),
        ("timeout_s", 0.0),
        ("retries", -1),
        ("backoff_s", -1.0),
    ],
)
def test_fetch_settings_are_checked(field: str, value: object) -> None:
    with pytest.raises(ConfigError, match=rf"\[imagery\] {field}"):
        ImageryParams(**{field: value})  # type: ignore[arg-type]
