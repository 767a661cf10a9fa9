"""Tile providers: named services (``esri``, ``mapbox``, ``google``) and user URL templates.

A template holds ``{z}``, ``{x}`` and ``{y}`` (XYZ), or ``{-y}`` (TMS rows), or ``{q}`` (quadkey),
and optionally ``{token}`` for the access token. ``@2x`` in a template means 512 px tiles.

Examples
--------
>>> p = provider_for("https://tiles.example.org/{z}/{x}/{-y}.png")
>>> p.url(Tile(2, 1, 0))
'https://tiles.example.org/2/1/3.png'
>>> p.tile_size
256
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from urllib.parse import parse_qsl, urlencode, urlsplit, urlunsplit

from lmpath.errors import ConfigError
from lmpath.imagery.mercator import MAX_ZOOM, Tile, quadkey, tms_y
from lmpath.registry import Registry

_FIELDS = {"z", "x", "y", "-y", "q", "token"}
#: Query parameters whose values are secrets; they are masked wherever a URL is shown or hashed.
SECRET_PARAMS = frozenset(
    {"access_token", "token", "key", "apikey", "api_key", "session", "signature", "sig", "auth"}
)


@dataclass(frozen=True)
class TileProvider:
    """A tile service.

    Attributes
    ----------
    id
        Cache namespace: the registry name, or ``url-<hash>`` of a template with secrets removed.
    template
        URL template (see the module docstring).
    attribution
        Credit line the provider asks for; recorded in every output.
    tile_size
        Tile edge in pixels (256, or 512 for ``@2x``/retina tiles).
    max_zoom
        Deepest zoom served; a ground resolution finer than this is capped with a warning.
    bytes_per_tile
        Rough size of one tile, for the download estimate.
    """

    id: str
    template: str
    attribution: str | None
    tile_size: int = 256
    max_zoom: int = 20
    bytes_per_tile: int = 25_000

    def __post_init__(self) -> None:
        check_template(self.template)
        if self.tile_size not in (256, 512):
            raise ConfigError(f"tile_size must be 256 or 512, got {self.tile_size}")

    @property
    def needs_token(self) -> bool:
        """True when the template has ``{token}`` to fill."""
        return "{token}" in self.template

    def check_token(self, token: str | None) -> None:
        """Raise a :class:`ConfigError` saying where the token comes from if one is needed."""
        if self.needs_token and not token:
            raise ConfigError(
                f"tile provider {self.id!r} needs an access token "
                "(the CLI reads it from MAPBOX_ACCESS_TOKEN for mapbox, LMPATH_TILE_TOKEN otherwise)"
            )

    def url(self, tile: Tile, token: str | None = None) -> str:
        """The URL of ``tile``; ``token`` fills ``{token}``."""
        self.check_token(token)
        values = {
            "z": tile.z,
            "x": tile.x,
            "y": tile.y,
            "-y": tms_y(tile),
            "q": quadkey(tile),
            "token": token or "",
        }
        return re.sub(r"\{(-?\w+)\}", lambda m: str(values[m.group(1)]), self.template)

    @property
    def label(self) -> str:
        """How the provider is named in outputs: registry name or the template with secrets masked."""
        return self.id if not self.id.startswith("url-") else redact(self.template)


def check_template(template: str) -> str:
    """Validate a URL template; raise :class:`ConfigError` naming what is wrong."""
    fields = set(re.findall(r"\{(-?\w+)\}", template))
    unknown = fields - _FIELDS
    if unknown:
        raise ConfigError(
            f"URL template {redact(template)!r} has unknown field(s) {sorted(unknown)}; "
            "use {z} {x} {y}, {-y} (TMS) or {q} (quadkey), and {token}"
        )
    if not ("q" in fields or ({"z", "x"} <= fields and fields & {"y", "-y"})):
        raise ConfigError(
            f"URL template {redact(template)!r} needs {{z}}, {{x}} and {{y}} (or {{-y}}), or {{q}}"
        )
    if urlsplit(template).scheme not in ("http", "https"):
        raise ConfigError(f"URL template {redact(template)!r} must start with http:// or https://")
    return template


def redact(url: str) -> str:
    """``url`` with secret query values replaced by ``***`` (safe to log, hash or store).

    >>> redact("https://a.b/{z}/{x}/{y}.jpg?access_token=pk.123&style=x")
    'https://a.b/{z}/{x}/{y}.jpg?access_token=***&style=x'
    """
    parts = urlsplit(url)
    if not parts.query:
        return url
    query = [
        (k, "***" if k.lower() in SECRET_PARAMS else v)
        for k, v in parse_qsl(parts.query, keep_blank_values=True)
    ]
    return urlunsplit(parts._replace(query=urlencode(query, safe="{}*-")))


PROVIDERS: Registry[TileProvider] = Registry("tile provider")


@PROVIDERS.register("esri")
def _esri(tile_size: int | None = None) -> TileProvider:
    return TileProvider(
        "esri",
        "https://server.arcgisonline.com/ArcGIS/rest/services/World_Imagery/MapServer/tile/{z}/{y}/{x}",
        "Source: Esri, Maxar, Earthstar Geographics, and the GIS User Community",
        tile_size=256,
        max_zoom=20,
    )


@PROVIDERS.register("mapbox")
def _mapbox(tile_size: int | None = None) -> TileProvider:
    retina = tile_size != 256  # Mapbox serves 512 px @2x tiles unless 256 is asked for
    suffix = "@2x" if retina else ""
    return TileProvider(
        "mapbox" if retina else "mapbox-256",
        f"https://api.mapbox.com/v4/mapbox.satellite/{{z}}/{{x}}/{{y}}{suffix}.jpg90?access_token={{token}}",
        "© Mapbox © Maxar",
        tile_size=512 if retina else 256,
        max_zoom=22,
        bytes_per_tile=90_000 if retina else 25_000,
    )


@PROVIDERS.register("google")
def _google(tile_size: int | None = None) -> TileProvider:
    raise ConfigError(
        "Google satellite tiles need your own URL template with your key and session, e.g. "
        "'https://tile.googleapis.com/v1/2dtiles/{z}/{x}/{y}?session=SESSION&key={token}' "
        "(Map Tiles API); pass that template as the source (--url) and the key in LMPATH_TILE_TOKEN"
    )


def provider_for(source: str, tile_size: int | None = None) -> TileProvider:
    """The provider named ``source``, or one built from a URL template.

    A template's tiles are 512 px when it contains ``@2x`` unless ``tile_size`` says otherwise.
    Templates on Google hosts get Google's attribution.
    """
    if source in PROVIDERS:
        return PROVIDERS.create(source, tile_size)
    if "{" not in source:
        raise ConfigError(
            f"unknown tile provider {source!r}; choose one of {', '.join(PROVIDERS.names())}, "
            "or give a URL template with {z}/{x}/{y}"
        )
    check_template(source)
    size = tile_size or (512 if "@2x" in source else 256)
    digest = hashlib.sha256(f"{redact(source)}|{size}".encode()).hexdigest()[:16]
    host = urlsplit(source).hostname or ""
    google = host == "google.com" or host.endswith((".google.com", ".googleapis.com"))
    return TileProvider(
        f"url-{digest}",
        source,
        "Imagery © Google" if google else None,
        tile_size=size,
        max_zoom=MAX_ZOOM,
        bytes_per_tile=25_000 * (size // 256) ** 2,
    )
