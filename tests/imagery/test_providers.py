from __future__ import annotations

import pytest

from lmpath.errors import ConfigError
from lmpath.imagery import PROVIDERS, provider_for
from lmpath.imagery.mercator import Tile
from lmpath.imagery.providers import redact

T = Tile(3, 3, 5)


def test_registry_names() -> None:
    assert PROVIDERS.names() == ("esri", "google", "mapbox")


def test_esri_url_and_attribution() -> None:
    p = provider_for("esri")
    assert p.url(T) == (
        "https://server.arcgisonline.com/ArcGIS/rest/services/World_Imagery/MapServer/tile/3/5/3"
    )
    assert p.attribution is not None and "Esri" in p.attribution and p.tile_size == 256


def test_mapbox_needs_token_and_serves_retina() -> None:
    p = provider_for("mapbox")
    assert p.tile_size == 512 and p.needs_token and p.attribution and "Mapbox" in p.attribution
    with pytest.raises(ConfigError, match="MAPBOX_ACCESS_TOKEN"):
        p.url(T)
    url = p.url(T, token="pk.secret")
    assert url.endswith("/3/3/5@2x.jpg90?access_token=pk.secret")
    assert "secret" not in p.id and "secret" not in p.label
    small = provider_for("mapbox", 256)
    assert small.tile_size == 256 and "@2x" not in small.url(T, "t") and small.id != p.id


def test_google_explains_what_it_needs() -> None:
    with pytest.raises(ConfigError, match=r"tile\.googleapis\.com"):
        provider_for("google")
    g = provider_for("https://tile.googleapis.com/v1/2dtiles/{z}/{x}/{y}?session=S&key={token}")
    assert g.attribution == "Imagery © Google" and g.needs_token


@pytest.mark.parametrize(
    ("template", "expected"),
    [
        ("http://h/{z}/{x}/{y}.png", "http://h/3/3/5.png"),
        ("http://h/{z}/{x}/{-y}.png", "http://h/3/3/2.png"),
        ("http://h/tiles/{q}.jpeg", "http://h/tiles/213.jpeg"),
    ],
)
def test_template_schemes(template: str, expected: str) -> None:
    assert provider_for(template).url(T) == expected


def test_retina_templates_are_512() -> None:
    assert provider_for("http://h/{z}/{x}/{y}@2x.png").tile_size == 512
    assert provider_for("http://h/{z}/{x}/{y}@2x.png", 256).tile_size == 256


@pytest.mark.parametrize(
    ("template", "match"),
    [
        ("http://h/{z}/{x}.png", "needs"),
        ("http://h/{z}/{x}/{y}/{s}.png", "unknown field"),
        ("ftp://h/{z}/{x}/{y}.png", "http"),
        ("satellite", "unknown tile provider 'satellite'"),
    ],
)
def test_bad_templates(template: str, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        provider_for(template)


def test_secrets_stay_out_of_ids_and_labels() -> None:
    a = provider_for("https://h/{z}/{x}/{y}.jpg?key=AIzaSECRET1&style=s")
    b = provider_for("https://h/{z}/{x}/{y}.jpg?key=AIzaSECRET2&style=s")
    assert a.id == b.id  # same server and layer: one cache namespace, whatever the key
    assert "SECRET" not in a.id and "SECRET" not in a.label and "key=***" in a.label
    assert redact("https://h/x?Access_Token=abc") == "https://h/x?Access_Token=***"
    assert redact("https://h/{z}/{x}/{y}") == "https://h/{z}/{x}/{y}"
