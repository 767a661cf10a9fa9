"""Waypoints: camera footprint, the lattice over the searchable area, and Voronoi-cell probabilities."""

from lmpath.waypoints.camera import PRESETS, CameraSpec, Footprint, footprint, get_camera
from lmpath.waypoints.lattice import waypoint_lattice
from lmpath.waypoints.voronoi import cell_probabilities, effective_cells

__all__ = [
    "PRESETS",
    "CameraSpec",
    "Footprint",
    "cell_probabilities",
    "effective_cells",
    "footprint",
    "get_camera",
    "waypoint_lattice",
]
