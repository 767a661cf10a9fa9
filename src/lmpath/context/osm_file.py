"""Read map features from a local OpenStreetMap file (``.osm``, ``.osm.pbf``, ``.osm.bz2``) with pyosmium.

pyosmium (BSD, bundled libosmium) assembles closed ways and multipolygon relations into areas; a
way is also kept as a line when a line rule wants its tags. Only the keys the rules look at pass the
reader's filter, and only features touching the bounding box are kept.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import osmium
import shapely

from lmpath.context.base import OSM_ATTRIBUTION, Bounds, MapFeatures, context_sources
from lmpath.context.rules import GeomKind, LabelRule, tag_keys
from lmpath.errors import ContextError


def _wanted(rules: list[LabelRule]) -> dict[str, set[str]]:
    kinds: dict[str, set[str]] = {}
    for r in rules:
        for f in r.filters:
            kinds.setdefault(f.kind, set()).add(f.key)
    return kinds


def read_osm_file(path: str | Path, bounds: Bounds | None, rules: list[LabelRule]) -> MapFeatures:
    """The features of an OSM file that ``rules`` may use, inside ``bounds`` (all when None).

    Raises
    ------
    ContextError
        The file is missing, truncated or not OSM data.
    """
    p = Path(path)
    if not p.is_file():
        raise ContextError("no such map file", path=p)
    keys = tag_keys(rules)
    by_kind = _wanted(rules)
    box = None if bounds is None else shapely.box(*bounds)
    fab = osmium.geom.WKBFactory()
    geoms, tags, kinds = [], [], []
    skipped = 0

    def keep(wkb: str, tg: dict[str, str], kind: GeomKind) -> None:
        g = shapely.from_wkb(bytes.fromhex(wkb))
        if box is None or g.intersects(box):
            geoms.append(g)
            tags.append(tg)
            kinds.append(kind)

    try:
        fp = osmium.FileProcessor(str(p)).with_locations().with_areas()
        if keys:
            fp = fp.with_filter(osmium.filter.KeyFilter(*keys))
        for obj in fp if keys else ():
            tg = {t.k: t.v for t in obj.tags}
            try:
                if isinstance(obj, osmium.osm.Area):
                    if _any_key(tg, by_kind.get("area")):
                        keep(fab.create_multipolygon(obj), tg, "area")
                elif isinstance(obj, osmium.osm.Way):
                    if _any_key(tg, by_kind.get("line")) and tg.get("area") != "yes":
                        keep(fab.create_linestring(obj), tg, "line")
                elif isinstance(obj, osmium.osm.Node) and _any_key(tg, by_kind.get("point")):
                    keep(fab.create_point(obj), tg, "point")
            except (
                RuntimeError,
                osmium.InvalidLocationError,
            ):  # a way with missing nodes (extract edge) or a broken ring
                skipped += 1
    except (RuntimeError, OSError, ValueError) as exc:
        raise ContextError(f"not a readable OSM file: {exc}", path=p) from None
    warnings = [f"{p.name}: {skipped} feature(s) with broken geometry skipped"] if skipped else []
    return MapFeatures(
        tuple(geoms), tuple(tags), tuple(kinds), str(p), OSM_ATTRIBUTION, tuple(warnings)
    )


def _any_key(tags: dict[str, str], keys: set[str] | None) -> bool:
    return bool(keys) and any(k in tags for k in keys or ())


@context_sources.register("osm-file")
@dataclass(frozen=True)
class OsmFileSource:
    """A local ``.osm``/``.osm.pbf``/``.osm.bz2`` file."""

    path: str
    name: str = "osm-file"

    def load(self, bounds: Bounds, rules: list[LabelRule]) -> MapFeatures:
        """The file's features inside ``bounds``."""
        return read_osm_file(self.path, bounds, rules)
