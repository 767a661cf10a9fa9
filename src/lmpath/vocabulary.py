"""The overhead-visible classes lmpath's offline stages share, and the label phrases each covers.

The offline label table only emits phrases listed here, and the offline segmenter serves a label by
mapping it to these classes; a label outside the vocabulary is reported as unsupported, never dropped
in silence. Learned segmenters (SAM 3, CLIPSeg) take any phrase.
"""

from __future__ import annotations

import re
from enum import IntEnum


class SurfaceClass(IntEnum):
    """Overhead surface classes (also the class ids of the demo town's ground-truth raster)."""

    BACKGROUND = 0
    ROAD = 1
    PARKING = 2
    BUILDING = 3
    GRASS = 4
    TREES = 5
    WATER = 6
    BARE = 7


#: Label phrase -> the classes it covers. Keys are normalised (lower case, single spaces).
LABEL_CLASSES: dict[str, tuple[SurfaceClass, ...]] = {
    "road": (SurfaceClass.ROAD,),
    "street": (SurfaceClass.ROAD,),
    "highway": (SurfaceClass.ROAD,),
    "driveway": (SurfaceClass.ROAD, SurfaceClass.PARKING),
    "pavement": (SurfaceClass.ROAD, SurfaceClass.PARKING),
    "paved area": (SurfaceClass.ROAD, SurfaceClass.PARKING),
    "impervious surface": (SurfaceClass.ROAD, SurfaceClass.PARKING),
    "parking lot": (SurfaceClass.PARKING,),
    "car park": (SurfaceClass.PARKING,),
    "runway": (SurfaceClass.ROAD, SurfaceClass.PARKING),
    "airfield": (SurfaceClass.ROAD, SurfaceClass.PARKING, SurfaceClass.GRASS),
    "loading dock": (SurfaceClass.PARKING,),
    "plaza": (SurfaceClass.PARKING,),
    "building": (SurfaceClass.BUILDING,),
    "roof": (SurfaceClass.BUILDING,),
    "rooftop": (SurfaceClass.BUILDING,),
    "warehouse": (SurfaceClass.BUILDING,),
    "grass": (SurfaceClass.GRASS,),
    "lawn": (SurfaceClass.GRASS,),
    "park": (SurfaceClass.GRASS, SurfaceClass.TREES),
    "field": (SurfaceClass.GRASS, SurfaceClass.BARE),
    "meadow": (SurfaceClass.GRASS,),
    "pasture": (SurfaceClass.GRASS,),
    "farmland": (SurfaceClass.GRASS, SurfaceClass.BARE),
    "garden": (SurfaceClass.GRASS, SurfaceClass.TREES),
    "trees": (SurfaceClass.TREES,),
    "forest": (SurfaceClass.TREES,),
    "woodland": (SurfaceClass.TREES,),
    "forest edge": (SurfaceClass.TREES, SurfaceClass.GRASS),
    "shrubland": (SurfaceClass.TREES, SurfaceClass.GRASS),
    "water": (SurfaceClass.WATER,),
    "lake": (SurfaceClass.WATER,),
    "river": (SurfaceClass.WATER,),
    "pond": (SurfaceClass.WATER,),
    "sea": (SurfaceClass.WATER,),
    "marina": (SurfaceClass.WATER,),
    "shoreline": (SurfaceClass.WATER, SurfaceClass.BARE),
    "riverbank": (SurfaceClass.WATER, SurfaceClass.BARE, SurfaceClass.GRASS),
    "beach": (SurfaceClass.BARE,),
    "sand": (SurfaceClass.BARE,),
    "bare soil": (SurfaceClass.BARE,),
    "dirt road": (SurfaceClass.BARE, SurfaceClass.ROAD),
    "trail": (SurfaceClass.BARE, SurfaceClass.ROAD),
    "footpath": (SurfaceClass.BARE, SurfaceClass.ROAD),
    "construction site": (SurfaceClass.BARE,),
    "quarry": (SurfaceClass.BARE,),
    "clearing": (SurfaceClass.GRASS, SurfaceClass.BARE),
    "rocky terrain": (SurfaceClass.BARE,),
}


def normalise_label(text: str) -> str:
    """Lower case, single spaces, no surrounding punctuation: ``" Parking-Lot. "`` -> ``"parking lot"``."""
    t = re.sub(r"[\s_\-]+", " ", text.strip().lower())
    return t.strip(" .,;:!?\"'")


def classes_for(label: str) -> tuple[SurfaceClass, ...] | None:
    """The classes a label covers, or None when the offline vocabulary cannot serve it.

    A trailing plural ``s`` is tolerated: ``"parking lots"`` -> PARKING.

    Examples
    --------
    >>> classes_for("Parking lots")
    (<SurfaceClass.PARKING: 2>,)
    >>> classes_for("volcano") is None
    True
    """
    key = normalise_label(label)
    if key in LABEL_CLASSES:
        return LABEL_CLASSES[key]
    if key.endswith("s") and key[:-1] in LABEL_CLASSES:
        return LABEL_CLASSES[key[:-1]]
    return None


#: Typical overhead size (length, width) in metres of a target word, for target evidence.
#: Generic values (a passenger car, a small moored boat, a person seen from above).
TARGET_SIZES_M: dict[str, tuple[float, float]] = {
    "car": (4.5, 1.8),
    "vehicle": (4.5, 1.8),
    "van": (5.0, 2.0),
    "truck": (8.0, 2.5),
    "bus": (12.0, 2.5),
    "boat": (8.0, 3.0),
    "ship": (8.0, 3.0),
    "kayak": (3.5, 0.8),
    "person": (0.6, 0.6),
    "pedestrian": (0.6, 0.6),
    "hiker": (0.6, 0.6),
    "people": (0.6, 0.6),
}


def target_size(word: str) -> tuple[float, float] | None:
    """(length, width) in metres of a target word, or None when unknown.

    >>> target_size("Car"), target_size("cars"), target_size("volcano")
    ((4.5, 1.8), (4.5, 1.8), None)
    """
    w = normalise_label(word)
    return TARGET_SIZES_M.get(w) or TARGET_SIZES_M.get(w.removesuffix("s"))
