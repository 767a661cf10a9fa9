"""Which mapped features serve each label of the shared vocabulary, and how they are drawn.

A :class:`LabelRule` lists OSM tag filters, each for one geometry kind:

``area``
    closed ways and multipolygon relations, rasterised as polygons (``amenity=parking``);
``line``
    ways buffered by a width taken from their tags (:func:`line_width_m`);
``point``
    tagged nodes drawn as discs of ``point_radius_m``.

``edge_m`` > 0 draws the matching areas' boundaries as bands of that width instead of their
interior ("forest edge", "shoreline"); ``near_m`` > 0 spreads a label out with a distance kernel
``exp(-d / near_m)`` around what is drawn (a hiker is usually within tens of metres of a trail, a boat
at a pier or mooring). Filters are written ``"kind:key=v1|v2"``, ``"kind:key"`` for any value.

Examples
--------
>>> rule = rule_for("parking lots")
>>> rule.label, [f.text for f in rule.filters]
('parking lot', ['area:amenity=parking', 'point:amenity=parking'])
>>> rule.matches({"amenity": "parking"}, "area")
True
>>> line_width_m({"highway": "residential", "lanes": "3"})
10.5
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

from lmpath.osm_tags import LINEAR_KEYS, parse_tag
from lmpath.vocabulary import LABEL_CLASSES, normalise_label

GeomKind = Literal["area", "line", "point"]
KINDS: tuple[GeomKind, ...] = ("area", "line", "point")


@dataclass(frozen=True)
class TagFilter:
    """One OSM tag condition for one geometry kind; ``values`` empty means any value."""

    kind: GeomKind
    key: str
    values: tuple[str, ...] = ()

    @classmethod
    def parse(cls, text: str) -> TagFilter:
        """``"line:highway=path|footway"`` -> a filter."""
        kind, _, cond = text.partition(":")
        key, _, vals = cond.partition("=")
        if kind not in KINDS or not key:
            raise ValueError(f"bad tag filter {text!r}")
        return cls(kind, key, tuple(v for v in vals.split("|") if v))

    @property
    def text(self) -> str:
        """The filter in its written form."""
        return f"{self.kind}:{self.key}" + ("=" + "|".join(self.values) if self.values else "")

    def matches(self, tags: Mapping[str, str], kind: str) -> bool:
        """Whether a feature of geometry ``kind`` with ``tags`` passes."""
        if kind != self.kind or self.key not in tags:
            return False
        return not self.values or tags[self.key] in self.values


@dataclass(frozen=True)
class LabelRule:
    """How one label is drawn from map features (see the module docstring)."""

    label: str
    filters: tuple[TagFilter, ...]
    near_m: float = 0.0
    edge_m: float = 0.0
    point_radius_m: float = 4.0

    def matches(self, tags: Mapping[str, str], kind: str) -> bool:
        """Whether a feature serves this label (a ``label`` tag naming it always does)."""
        own = tags.get("label")
        if own is not None:
            key = _key(own)
            if self.label in (key, key[:-1] if key.endswith("s") else key):
                return True
        return any(f.matches(tags, kind) for f in self.filters)


def _rule(label: str, *filters: str, near_m: float = 0.0, edge_m: float = 0.0) -> LabelRule:
    return LabelRule(label, tuple(TagFilter.parse(f) for f in filters), near_m, edge_m)


_ROADS = (
    "line:highway=motorway|trunk|primary|secondary|tertiary|unclassified|residential|"
    "living_street|service|road|motorway_link|trunk_link|primary_link|secondary_link|tertiary_link"
)
_MAJOR = "line:highway=motorway|trunk|primary|secondary|motorway_link|trunk_link|primary_link"
_PARKING = ("area:amenity=parking", "point:amenity=parking")
_PAVED = (_ROADS, *_PARKING, "area:highway=pedestrian", "area:place=square")
_BUILDING = ("area:building",)
_TREES = ("area:landuse=forest", "area:natural=wood", "line:natural=tree_row", "point:natural=tree")
_WATER_AREA = ("area:natural=water", "area:waterway=riverbank", "area:landuse=reservoir|basin")
_RIVERS = "line:waterway=river|canal|stream"
_PATHS = "line:highway=path|footway|bridleway|track|cycleway|steps|pedestrian"
_GRASS = ("area:landuse=grass|meadow|village_green", "area:natural=grassland")

#: Every label of :data:`lmpath.vocabulary.LABEL_CLASSES`, by its normalised phrase.
RULES: dict[str, LabelRule] = {
    r.label: r
    for r in (
        _rule("road", _ROADS),
        _rule("street", _ROADS),
        _rule("highway", _MAJOR),
        _rule("driveway", "line:highway=service", "area:service=driveway"),
        _rule("pavement", *_PAVED),
        _rule("paved area", *_PAVED),
        _rule("impervious surface", *_PAVED, *_BUILDING),
        _rule("parking lot", *_PARKING),
        _rule("car park", *_PARKING),
        _rule("runway", "line:aeroway=runway|taxiway", "area:aeroway=runway|taxiway|apron"),
        _rule("airfield", "area:aeroway=aerodrome"),
        _rule("loading dock", "area:amenity=loading_dock", "point:amenity=loading_dock"),
        _rule("plaza", "area:place=square", "area:highway=pedestrian"),
        _rule("building", *_BUILDING),
        _rule("roof", *_BUILDING),
        _rule("rooftop", *_BUILDING),
        _rule("warehouse", "area:building=warehouse|industrial|hangar"),
        _rule("grass", *_GRASS),
        _rule("lawn", "area:landuse=grass", "area:leisure=garden"),
        _rule("park", "area:leisure=park|garden"),
        _rule("field", "area:landuse=farmland|meadow|grass", "area:leisure=pitch"),
        _rule("meadow", "area:landuse=meadow", "area:natural=grassland"),
        _rule("pasture", "area:landuse=meadow|farmland"),
        _rule("farmland", "area:landuse=farmland|orchard|vineyard"),
        _rule("garden", "area:leisure=garden"),
        _rule("trees", *_TREES),
        _rule("forest", *_TREES),
        _rule("woodland", *_TREES),
        _rule("forest edge", "area:landuse=forest", "area:natural=wood", edge_m=15.0),
        _rule("shrubland", "area:natural=scrub|heath"),
        _rule("water", *_WATER_AREA, _RIVERS),
        _rule("lake", "area:natural=water", "area:landuse=reservoir"),
        _rule("river", _RIVERS, "area:waterway=riverbank", "area:water=river|canal"),
        _rule("pond", "area:water=pond|basin", "area:landuse=basin"),
        _rule("sea", "area:natural=bay|strait", "line:natural=coastline"),
        _rule(
            "marina",
            "area:leisure=marina",
            "line:man_made=pier",
            "area:man_made=pier",
            "point:leisure=slipway",
            "point:mooring",
            near_m=30.0,
        ),
        _rule("shoreline", "line:natural=coastline", "area:natural=water|beach", edge_m=10.0),
        _rule("riverbank", _RIVERS, "area:waterway=riverbank", near_m=20.0),
        _rule("beach", "area:natural=beach|sand"),
        _rule("sand", "area:natural=sand|beach"),
        _rule(
            "bare soil", "area:landuse=brownfield|construction|landfill", "area:natural=bare_rock"
        ),
        _rule("dirt road", "line:highway=track", "line:surface=dirt|gravel|unpaved|ground"),
        _rule("trail", "line:highway=path|footway|bridleway|track", near_m=30.0),
        _rule("footpath", _PATHS),
        _rule("construction site", "area:landuse=construction"),
        _rule("quarry", "area:landuse=quarry"),
        _rule("clearing", "area:natural=grassland|heath", "area:landuse=meadow"),
        _rule("rocky terrain", "area:natural=bare_rock|scree|shingle", "point:natural=rock|stone"),
    )
}


def _key(label: str) -> str:
    return normalise_label(label)


def rule_for(label: str) -> LabelRule | None:
    """The rule serving ``label`` (a trailing plural ``s`` tolerated), or None."""
    key = _key(label)
    if key in RULES:
        return RULES[key]
    if key.endswith("s") and key[:-1] in RULES:
        return RULES[key[:-1]]
    return None


def tag_filters(osm_tags: Sequence[str]) -> tuple[TagFilter, ...]:
    """Filters from a label's OSM tag conditions (:mod:`lmpath.osm_tags`; invalid ones skipped).

    Line keys (``highway``, ``waterway``, ...) match lines only; other keys any geometry kind.

    Examples
    --------
    >>> [f.text for f in tag_filters(["highway=path", "leisure=marina", "colour=red"])]
    ['line:highway=path', 'area:leisure=marina', 'line:leisure=marina', 'point:leisure=marina']
    """
    out: list[TagFilter] = []
    for text in osm_tags:
        parsed = parse_tag(text)
        if parsed is None:
            continue
        key, values = parsed
        kinds: tuple[GeomKind, ...] = ("line",) if key in LINEAR_KEYS else KINDS
        out += [TagFilter(kind, key, values) for kind in kinds]
    return tuple(dict.fromkeys(out))


def label_rule(label: str, osm_tags: Sequence[str] = ()) -> LabelRule | None:
    """The vocabulary rule of ``label`` widened by its own OSM tags (an LLM's), or None."""
    base = rule_for(label)
    extra = tag_filters(osm_tags)
    if not extra:
        return base
    if base is None:
        return LabelRule(_key(label), extra)
    filters = base.filters + tuple(f for f in extra if f not in base.filters)
    return LabelRule(base.label, filters, base.near_m, base.edge_m, base.point_radius_m)


def vector_rule(label: str) -> LabelRule:
    """The rule for a label of a user's vector file: its vocabulary rule, else its ``label`` alone."""
    return rule_for(label) or LabelRule(_key(label), ())


def tag_keys(rules: list[LabelRule]) -> tuple[str, ...]:
    """The OSM keys the rules look at (what a map reader or an Overpass query needs)."""
    return tuple(sorted({f.key for r in rules for f in r.filters}))


#: Carriageway widths (m) by ``highway``/``waterway``/... value, used when a way has no ``width``
#: or ``lanes`` tag: typical built widths (two-lane residential ~7 m, paths ~2 m, rivers ~20 m).
DEFAULT_WIDTHS: dict[str, float] = {
    "motorway": 15.0, "trunk": 13.0, "primary": 11.0, "secondary": 9.0, "tertiary": 8.0,
    "unclassified": 6.0, "residential": 7.0, "living_street": 5.0, "service": 4.0, "road": 6.0,
    "motorway_link": 6.0, "trunk_link": 6.0, "primary_link": 6.0, "secondary_link": 6.0,
    "tertiary_link": 6.0, "pedestrian": 5.0, "track": 3.0, "path": 2.0, "footway": 2.0,
    "cycleway": 2.0, "bridleway": 2.0, "steps": 2.0, "river": 20.0, "canal": 12.0,
    "stream": 3.0, "ditch": 1.5, "drain": 1.5, "runway": 45.0, "taxiway": 23.0,
    "coastline": 10.0, "tree_row": 5.0, "pier": 4.0,
}  # fmt: skip
LANE_WIDTH_M = 3.5
FALLBACK_WIDTH_M = 3.0
_NUMBER = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*(m|meters?|metres?)?\s*$")


def line_width_m(tags: Mapping[str, str]) -> float:
    """The drawn width of a way: ``width`` (metres) wins, then ``lanes`` x 3.5 m, then its class.

    SpaceNet's ``lane_number`` counts as ``lanes``.

    Examples
    --------
    >>> line_width_m({"highway": "footway"}), line_width_m({"highway": "primary", "width": "12 m"})
    (2.0, 12.0)
    """
    width = _number(tags.get("width"))
    if width is not None and width > 0:
        return width
    lanes = _number(tags.get("lanes", tags.get("lane_number")))
    if lanes is not None and lanes >= 1:
        return LANE_WIDTH_M * lanes
    for key in ("highway", "waterway", "aeroway", "natural", "man_made"):
        value = tags.get(key)
        if value in DEFAULT_WIDTHS:
            return DEFAULT_WIDTHS[value]
    return FALLBACK_WIDTH_M


def _number(text: str | None) -> float | None:
    if text is None:
        return None
    m = _NUMBER.match(str(text))
    return float(m.group(1)) if m else None


def missing_rules() -> tuple[str, ...]:
    """Vocabulary labels without a rule (empty: every label is served)."""
    return tuple(k for k in LABEL_CLASSES if k not in RULES)
