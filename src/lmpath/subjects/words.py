"""From the target word to a subject profile, and from find-location shares to context labels.

``"lost hiker"`` -> ``hiker``, ``"missing child"`` -> ``child``, ``"person with dementia"`` ->
``dementia``. A target that names no subject (``"car"``, ``"person"``) maps to ``None``.

Examples
--------
>>> [profile_for_target(t) for t in ("lost hiker", "missing child", "person with dementia", "car")]
['hiker', 'child', 'dementia', None]
>>> find_labels({"linear": 0.25, "water": 0.08}).names
('trail', 'water')
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from lmpath.types import Label, LabelSet

#: Words (after lower-casing) -> profile name. Longer phrases are tried first.
_WORDS: dict[str, str] = {
    "hiker": "hiker",
    "hikers": "hiker",
    "walker": "hiker",
    "hunter": "hunter",
    "child": "child",
    "children": "child",
    "kid": "child",
    "toddler": "child-1-3",
    "dementia": "dementia",
    "alzheimer": "dementia",
    "alzheimers": "dementia",
    "despondent": "despondent",
    "suicidal": "despondent",
    "autistic": "autistic",
    "autism": "autistic",
    "mountain biker": "mountain-biker",
    "biker": "mountain-biker",
    "climber": "climber",
    "atv": "atv",
    "quad": "atv",
    "camper": "camper",
    "angler": "angler",
    "fisherman": "angler",
    "runner": "runner",
    "gatherer": "gatherer",
    "mushroom picker": "gatherer",
    "skier": "skier-nordic",
    "snowboarder": "snowboarder",
    "snowmobiler": "snowmobiler",
    "horseback rider": "horseback-rider",
}

#: Find-location feature -> a label phrase of :mod:`lmpath.vocabulary` for the image prior.
FEATURE_LABELS: dict[str, str] = {
    "linear": "trail",
    "road": "road",
    "drainage": "riverbank",
    "structure": "building",
    "water": "water",
    "field": "field",
    "woodland": "woodland",
    "brush": "shrubland",
    "scrub": "shrubland",
    "rock": "rocky terrain",
}


def profile_for_target(target: str) -> str | None:
    """The profile a target word names, or ``None``."""
    text = " " + re.sub(r"[^a-z]+", " ", target.lower()).strip() + " "
    for phrase in sorted(_WORDS, key=len, reverse=True):
        if f" {phrase} " in text:
            return _WORDS[phrase]
    return None


def find_labels(shares: Mapping[str, float], *, target: str = "lost person") -> LabelSet:
    """Context labels weighted by find-location shares (the largest share weighs 1).

    Features mapping to the same label add up; labels come in decreasing weight.
    """
    by_label: dict[str, float] = {}
    for feature, share in shares.items():
        label = FEATURE_LABELS.get(feature)
        if label is not None and share > 0:
            by_label[label] = by_label.get(label, 0.0) + float(share)
    top = max(by_label.values())
    labels = tuple(
        Label(name, round(w / top, 4), f"{100 * w:.0f} % of ISRID finds")
        for name, w in sorted(by_label.items(), key=lambda kv: -kv[1])
    )
    return LabelSet(target, labels, "isrid-find-locations")
