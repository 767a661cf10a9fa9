"""Lost-person subjects: ISRID profiles, the distance-ring prior around the IPP, context labels.

Examples
--------
>>> ring = get_profile("hiker").ring("flat", "temperate")
>>> [round(v, 1) for v in ring.quartiles_km]
[0.6, 1.8, 3.2, 9.8]
"""

from lmpath.subjects.base import (
    ECO_REGIONS,
    TERRAINS,
    IsridProfile,
    SubjectProfile,
    get_profile,
    subject_profiles,
)
from lmpath.subjects.ring import (
    RING_MODELS,
    DistanceRing,
    fence_mass,
    fuse_ring,
    ring_density,
    ring_grid,
)
from lmpath.subjects.words import find_labels, profile_for_target

__all__ = [
    "ECO_REGIONS",
    "RING_MODELS",
    "TERRAINS",
    "DistanceRing",
    "IsridProfile",
    "SubjectProfile",
    "fence_mass",
    "find_labels",
    "fuse_ring",
    "get_profile",
    "profile_for_target",
    "ring_density",
    "ring_grid",
    "subject_profiles",
]
