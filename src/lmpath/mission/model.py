"""The in-memory form of a QGroundControl ``.plan``: what lmpath reads from it and must copy through."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np


@dataclass(frozen=True, eq=False)
class Zone:
    """One geofence zone: a polygon or a circle, inclusion (searchable) or exclusion (no-fly).

    Coordinates are WGS84 in (lon, lat) order; QGC files store (lat, lon) and the reader swaps them.

    Attributes
    ----------
    inclusion
        True for a searchable area, False for a no-fly zone.
    polygon_lonlat
        (n, 2) vertices, n >= 3, not closed (first != last), or None for a circle.
    center_lonlat
        (2,) centre of a circle, or None for a polygon.
    radius_m
        Circle radius in metres, or None for a polygon.
    """

    inclusion: bool
    polygon_lonlat: np.ndarray | None = None
    center_lonlat: np.ndarray | None = None
    radius_m: float | None = None

    def __post_init__(self) -> None:
        is_poly = self.polygon_lonlat is not None
        is_circle = self.center_lonlat is not None and self.radius_m is not None
        if is_poly == is_circle:
            raise ValueError("a zone is either a polygon or a circle")

    @property
    def is_circle(self) -> bool:
        """True for a circle zone."""
        return self.polygon_lonlat is None


@dataclass(frozen=True, eq=False)
class PlanFile:
    """What lmpath needs of a ``.plan`` file, plus the parts it copies through unchanged.

    Attributes
    ----------
    zones
        Geofence polygons and circles, inclusion and exclusion.
    home_lonlat
        (2,) launch point (``plannedHomePosition``), WGS84 (lon, lat).
    home_alt_m
        Home altitude (AMSL) as stored in the file.
    firmware_type, vehicle_type
        MAV_AUTOPILOT and MAV_TYPE from the file's mission, written back unchanged.
    cruise_speed, hover_speed
        m/s, from the file's mission.
    geofence_raw, rally_raw
        The file's ``geoFence`` and ``rallyPoints`` objects, copied to the output verbatim.
    breach_return_lonlat
        The geofence breach return point if the file has one.
    path
        The file it came from (None when built in memory).
    """

    zones: tuple[Zone, ...]
    home_lonlat: np.ndarray
    home_alt_m: float = 0.0
    firmware_type: int = 12
    vehicle_type: int = 2
    cruise_speed: float = 15.0
    hover_speed: float = 5.0
    geofence_raw: dict[str, Any] = field(default_factory=dict)
    rally_raw: dict[str, Any] = field(default_factory=lambda: {"points": [], "version": 2})
    breach_return_lonlat: np.ndarray | None = None
    path: Path | None = None

    @property
    def inclusion_zones(self) -> tuple[Zone, ...]:
        """Searchable zones."""
        return tuple(z for z in self.zones if z.inclusion)

    @property
    def exclusion_zones(self) -> tuple[Zone, ...]:
        """No-fly zones."""
        return tuple(z for z in self.zones if not z.inclusion)
