"""Build the searchable area: union of inclusion zones minus the no-fly zones, in a local frame."""

from __future__ import annotations

import re

import numpy as np
import shapely
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.validation import explain_validity

from lmpath.errors import ConfigError, LmpathError, PlanFileError
from lmpath.geo.frame import LocalFrame
from lmpath.mission.model import PlanFile, Zone
from lmpath.types import SearchArea

_CIRCLE_SEGMENTS = 32  # per quarter circle: < 0.05 % area error
_EDGE_TOLERANCE_M = 0.5  # a launch this close to a zone edge counts as on it (GPS is coarser)


def zone_geometry(zone: Zone, frame: LocalFrame, *, source: str = "plan") -> BaseGeometry:
    """A zone as a shapely polygon in ``frame``; a self-intersecting polygon is a :class:`PlanFileError`."""
    if zone.is_circle:
        assert zone.center_lonlat is not None and zone.radius_m is not None
        c = frame.to_local(zone.center_lonlat.reshape(1, 2))[0]
        return Point(c).buffer(zone.radius_m, quad_segs=_CIRCLE_SEGMENTS)
    assert zone.polygon_lonlat is not None
    kind = "inclusion" if zone.inclusion else "exclusion"
    distinct = len(np.unique(np.round(zone.polygon_lonlat, 9), axis=0))
    if distinct < 3:
        raise PlanFileError(
            f"{kind} polygon has {distinct} distinct vertex(es); a polygon needs at least 3",
            path=source,
        )
    poly = Polygon(frame.to_local(zone.polygon_lonlat))
    if not poly.is_valid:
        raise PlanFileError(
            f"{kind} polygon is invalid ({_lonlat_reason(explain_validity(poly), frame)}); "
            "fix its vertex order so its edges do not cross",
            path=source,
        )
    return poly


def _lonlat_reason(reason: str, frame: LocalFrame) -> str:
    """GEOS's ``Self-intersection[x y]`` with the local point given as lat/lon instead."""
    m = re.search(r"\[(\S+) (\S+)\]", reason)
    if m is None:
        return reason
    try:
        xy = np.array([[float(m.group(1)), float(m.group(2))]])
    except ValueError:
        return reason
    lon, lat = frame.to_wgs84(xy)[0]
    return f"{reason[: m.start()]} at lat {lat:.7f}, lon {lon:.7f}"


def _launch_error(message: str, source: str, override: np.ndarray | None) -> LmpathError:
    """A bad plan home is the plan's fault; a bad ``--launch`` is the option's (named with it)."""
    if override is None:
        return PlanFileError(message, path=source)
    return ConfigError(f"{message} of {source}")


def _mean_lon(lon: np.ndarray) -> float:
    """The mean longitude on the circle: 180 for points at 179.9 E and 179.9 W, not 0.

    >>> round(_mean_lon(np.array([179.9, -179.9])), 6) in (180.0, -180.0)
    True
    """
    a = np.radians(lon)
    return float(np.degrees(np.arctan2(np.sin(a).mean(), np.cos(a).mean())))


def _zone_points(zone: Zone) -> np.ndarray:
    if zone.polygon_lonlat is not None:
        return zone.polygon_lonlat
    assert zone.center_lonlat is not None
    return zone.center_lonlat.reshape(1, 2)


def build_search_area(
    plan: PlanFile,
    *,
    launch_lonlat: np.ndarray | None = None,
    frame: LocalFrame | None = None,
) -> SearchArea:
    """The searchable area of ``plan`` in its local UTM frame.

    Parameters
    ----------
    plan
        A parsed plan with at least one inclusion zone.
    launch_lonlat
        Override of the plan's home position (lon, lat).
    frame
        Local frame to use; by default the UTM zone of the fence's centroid.

    Raises
    ------
    PlanFileError
        No inclusion zone, an invalid polygon, no-fly zones covering the whole fence, or a launch point
        outside the fence or inside a no-fly zone.
    """
    source = str(plan.path) if plan.path else "plan"
    incl = plan.inclusion_zones
    if not incl:
        raise PlanFileError(
            "the geofence has no inclusion polygon or circle: nothing to search "
            "(draw one in QGroundControl's GeoFence editor)",
            path=source,
        )
    if frame is None:
        pts = np.vstack([_zone_points(z) for z in incl])
        frame = LocalFrame.for_lonlat(_mean_lon(pts[:, 0]), float(pts[:, 1].mean()))
    fence = shapely.union_all([zone_geometry(z, frame, source=source) for z in incl])
    no_fly = tuple(zone_geometry(z, frame, source=source) for z in plan.exclusion_zones)
    area = fence.difference(shapely.union_all(no_fly)) if no_fly else fence
    if area.is_empty or area.area < 1.0:
        raise PlanFileError(
            "the no-fly zones cover the whole inclusion fence: nothing to search", path=source
        )
    launch_ll = (
        plan.home_lonlat if launch_lonlat is None else np.asarray(launch_lonlat, dtype=float)
    )
    launch = frame.to_local(launch_ll.reshape(1, 2))[0]
    lp = Point(launch)
    where = f"launch point (lat {launch_ll[1]:.7f}, lon {launch_ll[0]:.7f})"
    if launch_lonlat is not None:  # the user's --launch is at fault, not the plan
        where = f"--launch point (lat {launch_ll[1]:.7f}, lon {launch_ll[0]:.7f})"
    if fence.distance(lp) > _EDGE_TOLERANCE_M:
        raise _launch_error(
            f"{where} is {fence.distance(lp):.1f} m outside the inclusion fence",
            source,
            launch_lonlat,
        )
    for i, nf in enumerate(no_fly):
        # On the edge of a no-fly zone is allowed (QGC plans put home on a shared edge); which
        # side of the edge projection rounding puts it on must not decide.
        if nf.contains(lp) and nf.boundary.distance(lp) > _EDGE_TOLERANCE_M:
            depth = nf.boundary.distance(lp)
            raise _launch_error(
                f"{where} lies {depth:.1f} m inside no-fly zone {i + 1}", source, launch_lonlat
            )
    return SearchArea(frame=frame, fence=fence, no_fly=no_fly, area=area, launch_xy=launch)
