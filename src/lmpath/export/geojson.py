"""GeoJSON of a mission, in the form of ``lmpath plan``'s ``route.geojson`` and ``waypoints.geojson``.

One FeatureCollection (WGS84, RFC 7946): a ``LineString`` of the flown path (launch first and
last; ``properties.kind`` ``"route"``), then one ``Point`` per mission waypoint in flight order
(``kind`` ``"waypoint"``) with ``visit`` (0-based, as in ``waypoints.geojson``), ``photo``,
``height_m`` and, when the lattice is known, ``p`` and ``index`` (the lattice index); unknown
values are ``null``.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from lmpath.export.base import EXPORTERS, ExportOptions
from lmpath.export.model import FlightMission


def _ll(lonlat: np.ndarray) -> list[list[float]]:
    return [[round(float(x), 9), round(float(y), 9)] for x, y in lonlat]


def mission_geojson(mission: FlightMission) -> dict[str, Any]:
    """The FeatureCollection of ``mission`` (see the module docstring)."""
    mission.require_points("GeoJSON")
    home = mission.home_lonlat[None, :]
    path = np.vstack([home, mission.points_lonlat, home])
    feats: list[dict[str, Any]] = [
        {
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": _ll(path)},
            "properties": {"kind": "route", "name": mission.name},
        }
    ]
    p, index = mission.point_info()
    for k, ll in enumerate(_ll(mission.points_lonlat)):
        props = {
            "kind": "waypoint",
            "visit": k,
            "photo": bool(mission.is_photo[k]),
            "height_m": round(float(mission.heights_m[k]), 3),
            "p": None if np.isnan(p[k]) else float(p[k]),
            "index": None if index[k] < 0 else int(index[k]),
        }
        feats.append(
            {
                "type": "Feature",
                "geometry": {"type": "Point", "coordinates": ll},
                "properties": props,
            }
        )
    return {"type": "FeatureCollection", "features": feats}


@EXPORTERS.register("geojson")
class GeoJsonExporter:
    """GeoJSON route and waypoints, as ``lmpath plan`` writes its layers."""

    name = "geojson"
    suffix = ".geojson"

    def render(self, mission: FlightMission, options: ExportOptions) -> bytes:
        """The UTF-8 JSON text."""
        return (json.dumps(mission_geojson(mission), indent=1, allow_nan=False) + "\n").encode()
