"""Map features, the :class:`ContextSource` protocol and the registry of sources.

A source turns a bounding box (WGS84) and the rules of the labels asked for into
:class:`MapFeatures`: geometries in lon/lat, each with its tags and geometry kind. Sources are
registered by the name ``--context`` accepts: ``osm`` (the Overpass API), ``osm-file``
(``.osm``/``.osm.pbf``/``.osm.bz2`` through pyosmium) and ``vector-file`` (``.geojson``/``.gpkg``
with a ``label`` property); :func:`source_kind` picks one from the ``--context`` value.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol, runtime_checkable

from shapely.geometry.base import BaseGeometry

from lmpath.context.rules import GeomKind, LabelRule
from lmpath.errors import ContextError
from lmpath.registry import Registry

#: Attribution every OpenStreetMap-derived output must carry (ODbL).
OSM_ATTRIBUTION = "© OpenStreetMap contributors"

Bounds = tuple[float, float, float, float]  # min lon, min lat, max lon, max lat


@dataclass(frozen=True, eq=False)
class MapFeatures:
    """Mapped features in WGS84 (lon, lat).

    Attributes
    ----------
    geoms
        shapely geometries in lon/lat.
    tags
        One tag mapping per geometry (a vector file's properties, with its ``label``).
    kinds
        ``area``, ``line`` or ``point`` per geometry (how the rules see it).
    source
        What they came from (``overpass:URL``, a file path).
    attribution
        The credit the data requires, or None.
    warnings
        Recoverable oddities met while reading.
    """

    geoms: tuple[BaseGeometry, ...]
    tags: tuple[Mapping[str, str], ...]
    kinds: tuple[GeomKind, ...]
    source: str
    attribution: str | None = None
    warnings: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        if not len(self.geoms) == len(self.tags) == len(self.kinds):
            raise ValueError("map features need one tag mapping and one kind per geometry")

    def __len__(self) -> int:
        return len(self.geoms)


@runtime_checkable
class ContextSource(Protocol):
    """Where map features come from."""

    @property
    def name(self) -> str:
        """The registry name."""
        ...

    def load(self, bounds: Bounds, rules: list[LabelRule]) -> MapFeatures:
        """The features inside ``bounds`` that the ``rules`` may use."""
        ...


context_sources: Registry[ContextSource] = Registry("context source")

OSM_SUFFIXES = (".osm", ".osm.pbf", ".pbf", ".osm.bz2", ".osm.gz")
VECTOR_SUFFIXES = (".geojson", ".json", ".gpkg")


def source_kind(spec: str) -> str:
    """The registry name serving a ``--context`` value: ``osm``, ``osm-file`` or ``vector-file``.

    Examples
    --------
    >>> source_kind("osm"), source_kind("town.osm.pbf"), source_kind("roads.geojson")
    ('osm', 'osm-file', 'vector-file')
    """
    if spec == "osm":
        return "osm"
    name = Path(spec).name.lower()
    if name.endswith(OSM_SUFFIXES):
        return "osm-file"
    if name.endswith(VECTOR_SUFFIXES):
        return "vector-file"
    raise ContextError(
        "--context must be 'osm' or a map file ending in "
        + ", ".join(OSM_SUFFIXES + VECTOR_SUFFIXES),
        path=spec,
    )
