"""Subject profiles: who is lost decides how far they go and where they are found.

A profile answers two questions: the distance ring (:class:`~lmpath.subjects.ring.DistanceRing`)
for a terrain and eco-region, and the share of finds by feature. Profiles sit behind the
:class:`SubjectProfile` protocol in :data:`subject_profiles`, keyed by the name ``--subject``
accepts; the ISRID categories of :mod:`lmpath.subjects.isrid` are registered here, and a new
profile is one class and one registry line.

Examples
--------
>>> p = get_profile("hiker")
>>> p.ring("mountainous", "dry").quartiles_km
(1.609, 3.219, 6.437, 19.151)
>>> "dementia" in subject_profiles and "child-4-6" in subject_profiles
True
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import partial
from typing import Protocol, runtime_checkable

from lmpath.errors import ConfigError
from lmpath.registry import Registry
from lmpath.subjects.isrid import CATEGORIES, FIND_SHARES, KM_PER_MILE, distance_row
from lmpath.subjects.ring import DistanceRing

#: The terrain and eco-region values ISRID tables use.
TERRAINS = ("flat", "mountainous")
ECO_REGIONS = ("temperate", "dry", "urban")


@runtime_checkable
class SubjectProfile(Protocol):
    """A lost-person profile: distance from the IPP and where such subjects are found."""

    @property
    def name(self) -> str:
        """The name ``--subject`` accepts."""
        ...

    def ring(self, terrain: str, eco: str) -> DistanceRing:
        """The 25/50/75/95 % distances for ``terrain`` and ``eco``."""
        ...

    def find_shares(self) -> Mapping[str, float]:
        """Share of finds by feature (``linear``, ``road``, ``drainage``, ...)."""
        ...


subject_profiles: Registry[SubjectProfile] = Registry("subject profile")


def _check_setting(terrain: str, eco: str) -> None:
    if terrain not in TERRAINS:
        raise ConfigError(f"terrain must be one of {', '.join(TERRAINS)}, got {terrain!r}")
    if eco not in ECO_REGIONS:
        raise ConfigError(f"eco-region must be one of {', '.join(ECO_REGIONS)}, got {eco!r}")


@dataclass(frozen=True)
class IsridProfile:
    """A profile read from the ISRID tables (Koester 2008 via MapScore and SAREnv)."""

    name: str
    category: str

    def ring(self, terrain: str, eco: str) -> DistanceRing:
        """The category's distances (km) for ``terrain`` and ``eco``, with MapScore's fallbacks."""
        _check_setting(terrain, eco)
        miles, source = distance_row(self.category, eco, terrain)
        km = tuple(round(m * KM_PER_MILE, 3) for m in miles)
        return DistanceRing((km[0], km[1], km[2], km[3]), source=source)

    def find_shares(self) -> Mapping[str, float]:
        """SAREnv's find-location shares (the same for every category; see :mod:`.isrid`)."""
        return dict(FIND_SHARES)


for _category in CATEGORIES:
    subject_profiles.register(_category)(partial(IsridProfile, _category, _category))
#: "child" without an age band: the 4-6 band (a choice, not a published value; give the band).
subject_profiles.register("child")(partial(IsridProfile, "child", "child-4-6"))
subject_profiles.register("vehicle")(partial(IsridProfile, "vehicle", "atv"))


def get_profile(name: str) -> SubjectProfile:
    """The profile registered as ``name``; a :class:`ConfigError` lists the choices."""
    return subject_profiles.create(name.strip().lower())
