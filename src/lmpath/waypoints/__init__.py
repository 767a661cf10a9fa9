"""Waypoints: camera footprint, the lattice over the searchable area, reachable photo points and
area-weighted cell probabilities."""

from lmpath.waypoints.camera import PRESETS, CameraSpec, Footprint, footprint, get_camera
from lmpath.waypoints.lattice import LatticeCells, lattice_cells, waypoint_lattice
from lmpath.waypoints.placement import Placement, place_photo_points
from lmpath.waypoints.sites import WaypointSet, search_waypoints
from lmpath.waypoints.voronoi import cell_masses, cell_probabilities, effective_cells

__all__ = [
    "PRESETS",
    "CameraSpec",
    "Footprint",
    "LatticeCells",
    "Placement",
    "WaypointSet",
    "cell_masses",
    "cell_probabilities",
    "effective_cells",
    "footprint",
    "get_camera",
    "lattice_cells",
    "place_photo_points",
    "search_waypoints",
    "waypoint_lattice",
]
