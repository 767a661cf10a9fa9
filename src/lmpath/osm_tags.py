"""OpenStreetMap tag conditions a label may carry (``"amenity=parking"``, ``"building"``), validated.

Shared by the label stage (an LLM may name OSM tags with each label; unknown ones are dropped with
a warning) and the context stage (which turns them into tag filters). A condition is ``key``
(any value) or ``key=value`` with ``|``-separated alternatives; the key must be one of
:data:`OSM_KEYS`, the map features that can be seen from above.

Examples
--------
>>> clean_tags(["amenity=parking", "Leisure = Marina", "colour=red", "highway=path|footway"])
(('amenity=parking', 'leisure=marina', 'highway=path|footway'), ('colour=red',))
"""

from __future__ import annotations

import re
from collections.abc import Iterable

#: OSM keys of features visible from above that the context stage can draw.
OSM_KEYS = frozenset(
    {
        "aeroway", "amenity", "barrier", "boundary", "bridge", "building", "highway", "landcover",
        "landuse", "leisure", "man_made", "mooring", "natural", "parking", "place", "power",
        "railway", "service", "shop", "sport", "surface", "tourism", "water", "waterway",
        "wetland",
    }
)  # fmt: skip
#: Keys whose features are lines (drawn buffered, never filled as areas).
LINEAR_KEYS = frozenset({"highway", "waterway", "railway", "barrier", "power"})
_TAG = re.compile(r"^([a-z_:]+)(?:=([a-z0-9_;\-]+(?:\|[a-z0-9_;\-]+)*))?$")
MAX_TAGS = 8


def parse_tag(text: str) -> tuple[str, tuple[str, ...]] | None:
    """``"highway=path|footway"`` -> ``("highway", ("path", "footway"))``; None when not valid."""
    t = re.sub(r"\s*=\s*", "=", str(text).strip().lower())
    m = _TAG.match(t)
    if m is None or m.group(1) not in OSM_KEYS:
        return None
    values = tuple(m.group(2).split("|")) if m.group(2) else ()
    return m.group(1), values


def clean_tags(tags: Iterable[object]) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(kept conditions in normal form, dropped ones); at most :data:`MAX_TAGS` are kept."""
    kept: list[str] = []
    dropped: list[str] = []
    for raw in tags:
        parsed = parse_tag(str(raw)) if isinstance(raw, str) else None
        if parsed is None or len(kept) >= MAX_TAGS:
            dropped.append(str(raw))
            continue
        key, values = parsed
        text = key + ("=" + "|".join(values) if values else "")
        if text not in kept:
            kept.append(text)
    return tuple(kept), tuple(dropped)
