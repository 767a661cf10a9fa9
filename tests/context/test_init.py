from __future__ import annotations

import lmpath.context as context
from lmpath.context import context_sources, source_kind


def test_public_exports_exist() -> None:
    for name in context.__all__:
        assert hasattr(context, name), name


def test_every_context_value_maps_to_a_registered_source() -> None:
    assert context_sources.names() == ("osm", "osm-file", "vector-file")
    for spec in ("osm", "a.osm", "a.osm.pbf", "a.osm.bz2", "a.geojson", "a.gpkg"):
        assert source_kind(spec) in context_sources
