"""Geometry: the local metric frame and the searchable area."""

from lmpath.geo.area import build_search_area
from lmpath.geo.frame import LocalFrame

__all__ = ["LocalFrame", "build_search_area"]
