"""Export stage: a mission as DJI WPML (``.kmz``), Mission Planner ``.waypoints``, KML or GeoJSON.

The formats sit behind the :class:`Exporter` protocol in the :data:`EXPORTERS` registry, keyed by
the name the CLI accepts (``kmz``, ``waypoints``, ``kml``, ``geojson``). The core is pure
(:class:`FlightMission` in, bytes out); :mod:`lmpath.export.io` reads plans and writes files.
"""

from lmpath.export import geojson as _geojson  # noqa: F401  (registers "geojson")
from lmpath.export import kml as _kml  # noqa: F401  (registers "kml")
from lmpath.export import wpl as _wpl  # noqa: F401  (registers "waypoints")
from lmpath.export import wpml as _wpml  # noqa: F401  (registers "kmz")
from lmpath.export.base import EXPORTERS, Exporter, ExportOptions
from lmpath.export.drones import DRONES, DronePreset, get_drone
from lmpath.export.io import (
    export_file,
    format_for,
    load_mission,
    mission_from_objects,
    read_waypoint_info,
    render,
    render_exports,
    write_exports,
    write_rendered,
)
from lmpath.export.model import FlightMission, WaypointInfo, flight_mission

__all__ = [
    "DRONES",
    "EXPORTERS",
    "DronePreset",
    "ExportOptions",
    "Exporter",
    "FlightMission",
    "WaypointInfo",
    "export_file",
    "flight_mission",
    "format_for",
    "get_drone",
    "load_mission",
    "mission_from_objects",
    "read_waypoint_info",
    "render",
    "render_exports",
    "write_exports",
    "write_rendered",
]
