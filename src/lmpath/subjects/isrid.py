"""ISRID lost-person statistics: distance from the IPP by subject category, and find locations.

Sources (Koester, *Lost Person Behavior*, dbS Productions 2008, from the International Search &
Rescue Incident Database, ISRID), as two public code bases carry them:

- **Distances** (straight line, IPP to find, statute miles, at 25 / 50 / 75 / 95 % of cases):
  MapScore (Sava, Twardy, Koester, Sonwalkar, Transactions in GIS 2016), repository
  ``ctwardy/mapscore``, ``arc-models/distance_by_category.py`` (its ``Distances`` table, drawn in
  miles by ``MultipleRingBuffer(..., "Miles")``). That table runs one row behind its list of
  category names from ``Camper_else`` on, and its name list lacks ``Substance_abuse``; this module
  reads it the one way that makes the hiker rows equal the kilometre values SAREnv carries
  (``bullox/SAREnv``, ``sarenv/utils/lost_person_behavior.py``: hiker 0.6/1.8/3.2/9.9 km temperate
  flat, 1.6/3.2/6.5/19.3 km dry mountainous) and the child rows equal those of MapScore's
  ``arc-models/EucDistLognormals.py``. Under that reading the ``Camper`` "else" row is not
  published there: it falls back to the ``other`` row, as MapScore's own lookup does for any
  category it lacks.
- **Find locations** (share of finds by feature): SAREnv's ``FEATURE_PROBABILITIES`` (same file),
  one table for all subjects. Per-category find-location shares are not in these sources, so every
  profile uses that one table (a documented fallback, not a published per-category value).

Keys of :data:`DISTANCE_MILES` are ``(category, eco, terrain)`` with ``"*"`` for "any"; the lookup
order (exact, then eco with any terrain, then any eco with the terrain, then "else") is MapScore's
``gettif`` rule: "else" rows cover what the specific rows do not (mostly temperate flat).

Examples
--------
>>> DISTANCE_MILES[("hiker", "dry", "mountainous")]
(1.0, 2.0, 4.0, 11.9)
>>> round(sum(FIND_SHARES.values()), 2)
1.01
"""

from __future__ import annotations

#: Kilometres per statute mile.
KM_PER_MILE = 1.609344

_ANY = "*"

#: (category, eco, terrain) -> distance from the IPP in miles at 25 / 50 / 75 / 95 % of cases.
#: ``"*"`` means any value; ``("X", "*", "*")`` is category X's "else" row. Source: MapScore
#: ``arc-models/distance_by_category.py`` (Koester 2008), read as the module docstring says.
DISTANCE_MILES: dict[tuple[str, str, str], tuple[float, float, float, float]] = {
    ("aircraft", _ANY, _ANY): (0.4, 0.9, 3.7, 10.4),
    ("angler", "temperate", "mountainous"): (0.2, 0.9, 3.4, 6.1),
    ("angler", "temperate", _ANY): (0.5, 1.0, 3.4, 6.1),
    ("angler", "dry", _ANY): (2.0, 6.0, 6.5, 8.0),
    ("angler", _ANY, _ANY): (0.5, 1.0, 3.4, 6.1),
    ("atv", _ANY, _ANY): (1.0, 2.0, 3.5, 5.0),
    ("autistic", "urban", _ANY): (0.2, 0.6, 2.4, 5.0),
    ("autistic", _ANY, _ANY): (0.4, 1.0, 2.3, 9.5),
    ("camper", "dry", "mountainous"): (0.1, 1.4, 1.9, 24.7),
    ("camper", _ANY, "mountainous"): (0.1, 0.7, 2.0, 8.0),
    ("child-1-3", "dry", _ANY): (0.4, 0.8, 2.4, 5.6),
    ("child-1-3", "urban", _ANY): (0.1, 0.3, 0.5, 0.7),
    ("child-1-3", "temperate", "mountainous"): (0.1, 0.2, 0.6, 2.0),
    ("child-1-3", _ANY, _ANY): (0.1, 0.2, 0.6, 2.0),
    ("child-4-6", "dry", _ANY): (0.4, 1.2, 2.0, 5.1),
    ("child-4-6", "urban", _ANY): (0.06, 0.3, 0.6, 2.1),
    ("child-4-6", "temperate", "mountainous"): (0.1, 0.5, 0.9, 2.3),
    ("child-4-6", _ANY, _ANY): (0.1, 0.4, 0.9, 4.1),
    ("child-7-9", "dry", _ANY): (0.3, 0.8, 2.0, 4.5),
    ("child-7-9", "urban", _ANY): (0.1, 0.3, 0.9, 3.2),
    ("child-7-9", "temperate", "mountainous"): (0.5, 1.0, 2.0, 7.0),
    ("child-7-9", _ANY, _ANY): (0.1, 0.5, 1.3, 5.0),
    ("child-10-12", "dry", _ANY): (0.5, 1.3, 4.5, 10.0),
    ("child-10-12", "urban", _ANY): (0.2, 0.9, 1.8, 3.6),
    ("child-10-12", "temperate", "mountainous"): (0.5, 1.0, 2.0, 5.6),
    ("child-10-12", _ANY, _ANY): (0.3, 1.0, 3.0, 6.2),
    ("child-13-15", "dry", _ANY): (1.5, 2.0, 3.0, 7.4),
    ("child-13-15", "temperate", "mountainous"): (0.5, 1.3, 3.0, 13.3),
    ("child-13-15", _ANY, _ANY): (0.4, 0.8, 2.0, 6.2),
    ("climber", _ANY, _ANY): (0.1, 1.0, 2.0, 9.2),
    ("dementia", "dry", "mountainous"): (0.6, 1.2, 1.9, 3.8),
    ("dementia", "dry", "flat"): (0.3, 1.0, 2.2, 7.3),
    ("dementia", "urban", _ANY): (0.2, 0.7, 2.0, 7.8),
    ("dementia", "temperate", "mountainous"): (0.2, 0.5, 1.2, 5.1),
    ("dementia", _ANY, _ANY): (0.2, 0.6, 1.5, 7.9),
    ("despondent", "dry", "mountainous"): (0.5, 1.0, 2.1, 11.1),
    ("despondent", "dry", "flat"): (0.3, 1.2, 2.3, 12.8),
    ("despondent", "urban", _ANY): (0.06, 0.3, 0.9, 8.1),
    ("despondent", "temperate", "mountainous"): (0.2, 0.7, 2.0, 13.3),
    ("despondent", _ANY, _ANY): (0.2, 0.5, 1.4, 10.7),
    ("gatherer", "dry", _ANY): (1.0, 1.6, 3.6, 6.9),
    ("gatherer", _ANY, _ANY): (0.9, 2.0, 4.0, 8.0),
    ("hiker", "dry", "mountainous"): (1.0, 2.0, 4.0, 11.9),
    ("hiker", "dry", "flat"): (0.8, 1.3, 4.1, 8.1),
    ("hiker", "temperate", "mountainous"): (0.7, 1.9, 3.6, 11.3),
    ("hiker", _ANY, _ANY): (0.4, 1.1, 2.0, 6.1),
    ("horseback-rider", _ANY, _ANY): (0.2, 2.0, 5.0, 12.2),
    ("hunter", "dry", "mountainous"): (1.3, 3.0, 5.0, 13.8),
    ("hunter", "dry", "flat"): (1.0, 1.9, 4.0, 7.0),
    ("hunter", "temperate", "mountainous"): (0.6, 1.3, 3.0, 10.7),
    ("hunter", _ANY, _ANY): (0.4, 1.0, 1.9, 8.5),
    ("mental-illness", "urban", _ANY): (0.2, 0.4, 0.9, 7.7),
    ("mental-illness", "temperate", "mountainous"): (0.4, 1.4, 5.1, 9.0),
    ("mental-illness", _ANY, _ANY): (0.5, 0.6, 1.4, 5.0),
    ("intellectual-disability", "dry", _ANY): (0.7, 2.5, 5.4, 38.9),
    ("intellectual-disability", "urban", _ANY): (0.2, 0.5, 2.3, 6.14),
    ("intellectual-disability", "temperate", "mountainous"): (0.4, 1.0, 2.0, 7.0),
    ("intellectual-disability", _ANY, _ANY): (0.2, 0.6, 1.3, 7.3),
    ("mountain-biker", "dry", _ANY): (1.7, 4.0, 8.2, 18.1),
    ("mountain-biker", _ANY, _ANY): (1.9, 2.5, 7.0, 15.5),
    ("extreme-sport", _ANY, _ANY): (0.3, 1.6, 3.5, 8.3),
    ("runner", _ANY, _ANY): (0.9, 1.6, 2.1, 3.6),
    ("skier-alpine", _ANY, _ANY): (0.7, 1.7, 3.0, 9.4),
    ("skier-nordic", "dry", _ANY): (1.2, 2.7, 4.0, 12.1),
    ("skier-nordic", _ANY, _ANY): (1.0, 2.2, 4.0, 12.2),
    ("snowboarder", _ANY, _ANY): (1.0, 2.0, 3.8, 9.5),
    ("snowmobiler", "dry", _ANY): (1.0, 3.0, 8.7, 18.9),
    ("snowmobiler", "temperate", "flat"): (0.8, 2.9, 25.5, 59.7),
    ("snowmobiler", _ANY, _ANY): (2.0, 4.0, 6.9, 10.0),
    ("substance-abuse", _ANY, _ANY): (0.3, 0.7, 2.6, 6.0),
    ("other", _ANY, _ANY): (0.4, 1.1, 2.0, 6.1),
}

#: Share of finds by feature (SAREnv ``FEATURE_PROBABILITIES``, after Koester; they sum to 1.01 as
#: published). One table for every category: per-category shares are not in the sources at hand.
FIND_SHARES: dict[str, float] = {
    "linear": 0.25,
    "field": 0.14,
    "structure": 0.13,
    "road": 0.13,
    "drainage": 0.12,
    "water": 0.08,
    "brush": 0.02,
    "scrub": 0.03,
    "woodland": 0.07,
    "rock": 0.04,
}

#: ISRID category names as ISRID / MapScore spell them -> this module's category keys.
ISRID_NAMES: dict[str, str] = {
    "aircraft": "aircraft",
    "angler": "angler",
    "all terrain vehicle": "atv",
    "atv": "atv",
    "autistic": "autistic",
    "camper": "camper",
    "child (1-3)": "child-1-3",
    "child (4-6)": "child-4-6",
    "child (7-9)": "child-7-9",
    "child (10-12)": "child-10-12",
    "child (13-15)": "child-13-15",
    "climber": "climber",
    "dementia": "dementia",
    "despondent": "despondent",
    "gatherer": "gatherer",
    "hiker": "hiker",
    "horseback rider": "horseback-rider",
    "hunter": "hunter",
    "mental illness": "mental-illness",
    "mental retardation": "intellectual-disability",
    "mountain biker": "mountain-biker",
    "other (extreme sport)": "extreme-sport",
    "runner": "runner",
    "skier-alpine": "skier-alpine",
    "skier-nordic": "skier-nordic",
    "snowboarder": "snowboarder",
    "snowmobiler": "snowmobiler",
    "substance abuse": "substance-abuse",
}

#: The categories with a distance table (every key's first part).
CATEGORIES: tuple[str, ...] = tuple(sorted({k[0] for k in DISTANCE_MILES}))


def distance_row(category: str, eco: str, terrain: str) -> tuple[tuple[float, ...], str]:
    """The 25/50/75/95 % distances (miles) for a category, and which table row gave them.

    The lookup falls back as MapScore's ``gettif`` does: the exact (eco, terrain) row, then the
    eco's row for any terrain, then the terrain's row for any eco, then the category's "else" row,
    then ``other`` for a category without a table.

    Examples
    --------
    >>> distance_row("hiker", "dry", "flat")
    ((0.8, 1.3, 4.1, 8.1), 'hiker/dry/flat')
    >>> distance_row("camper", "temperate", "flat")
    ((0.4, 1.1, 2.0, 6.1), 'other/*/*')
    """
    for key in (
        (category, eco, terrain),
        (category, eco, _ANY),
        (category, _ANY, terrain),
        (category, _ANY, _ANY),
        ("other", _ANY, _ANY),
    ):
        if key in DISTANCE_MILES:
            return DISTANCE_MILES[key], "/".join(key)
    raise AssertionError("the 'other' row is always present")  # pragma: no cover
