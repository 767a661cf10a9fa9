"""Mission Planner ``.waypoints`` files (the QGC WPL 110 text format), for ArduPilot users.

The format, as Mission Planner and pymavlink's ``mavwp`` read and write it: a first line
``QGC WPL 110``, then one tab-separated row per item, ``seq current frame command param1..param4
lat lon alt autocontinue``. Row 0 is the home position (frame 0, AMSL altitude from the plan's
``plannedHomePosition``), which ArduPilot overwrites with its own home on upload; the mission's
items follow from row 1 unchanged, so the commands, frames and coordinates are those of the
``.plan``. QGC's ``null`` (NaN: "unchanged", e.g. a waypoint's yaw) is written 0, as Mission
Planner writes it: its parser and many tools do not read ``nan``.

Examples
--------
>>> from lmpath.mission.items import MissionItem
>>> item = MissionItem(16, 3, (0.0, 0.0, 0.0, float("nan"), 47.0, 8.0, 50.0))
>>> row = wpl_text([item], home_lonlat=(8.0, 47.0), home_alt_m=400.0).splitlines()[2]
>>> row.split(chr(9))  # tab-separated
['1', '0', '3', '16', '0.000000', '0.000000', '0.000000', '0.000000', '47.00000000', '8.00000000', '50.000000', '1']
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from lmpath.export.base import EXPORTERS, ExportOptions
from lmpath.export.model import FlightMission
from lmpath.mission.commands import MavCmd
from lmpath.mission.items import MissionItem

HEADER = "QGC WPL 110"
_HOME_FRAME = 0  # MAV_FRAME_GLOBAL: the home row's altitude is AMSL


def _num(v: float) -> str:
    return f"{0.0 if math.isnan(v) else v:.6f}"


def _deg(v: float) -> str:
    return f"{0.0 if math.isnan(v) else v:.8f}"  # 1e-8 degrees is about 1 mm


def wpl_text(
    items: Iterable[MissionItem], *, home_lonlat: Sequence[float] | np.ndarray, home_alt_m: float
) -> str:
    """The ``.waypoints`` text: home row 0, then ``items`` as rows 1, 2, ..."""
    lon, lat = float(home_lonlat[0]), float(home_lonlat[1])
    rows = [
        _row(
            0, 1, _HOME_FRAME, int(MavCmd.NAV_WAYPOINT), 0.0, 0.0, 0.0, 0.0, lat, lon, home_alt_m, 1
        )
    ]
    for seq, it in enumerate(items, start=1):
        p = it.params
        rows.append(_row(seq, 0, it.frame, it.command, *p, int(it.autocontinue)))
    return "\n".join([HEADER, *rows]) + "\n"


def _row(seq: int, current: int, frame: int, cmd: int, *rest: float) -> str:
    p1, p2, p3, p4, lat, lon, alt, auto = rest
    cells = [str(seq), str(current), str(frame), str(cmd)]
    cells += [_num(p1), _num(p2), _num(p3), _num(p4), _deg(lat), _deg(lon), _num(alt)]
    cells.append(str(int(auto)))
    return "\t".join(cells)


@EXPORTERS.register("waypoints")
class WaypointsExporter:
    """QGC WPL 110 for Mission Planner / ArduPilot: every item of the ``.plan``, unchanged."""

    name = "waypoints"
    suffix = ".waypoints"

    def render(self, mission: FlightMission, options: ExportOptions) -> bytes:
        """The file's UTF-8 text."""
        text = wpl_text(
            mission.items, home_lonlat=mission.home_lonlat, home_alt_m=mission.home_alt_m
        )
        return text.encode("utf-8")
