"""The MAVLink numbers lmpath writes into a ``.plan``, and how a ``vehicleType`` is flown.

Only the few commands, frames and types the writer uses are named here; the values are those of
MAVLink's ``common.xml`` (``MAV_CMD``, ``MAV_FRAME``, ``MAV_TYPE``, ``MAV_AUTOPILOT``).

Examples
--------
>>> vehicle_kind(2).value
'multirotor'
>>> vehicle_kind(1) is VehicleKind.FIXED_WING
True
>>> int(MavCmd.NAV_WAYPOINT)
16
"""

from __future__ import annotations

from enum import IntEnum, StrEnum


class MavCmd(IntEnum):
    """``MAV_CMD`` values used by the mission writer."""

    NAV_WAYPOINT = 16
    NAV_RETURN_TO_LAUNCH = 20
    NAV_TAKEOFF = 22
    NAV_VTOL_TAKEOFF = 84
    DO_CHANGE_SPEED = 178
    DO_MOUNT_CONTROL = 205
    DO_SET_CAM_TRIGG_DIST = 206
    IMAGE_START_CAPTURE = 2000


class MavFrame(IntEnum):
    """``MAV_FRAME`` values: commands without a position use MISSION, waypoints RELATIVE_ALT."""

    MISSION = 2
    GLOBAL_RELATIVE_ALT = 3


class MavAutopilot(IntEnum):
    """``MAV_AUTOPILOT`` values QGC writes as ``firmwareType``."""

    GENERIC = 0
    ARDUPILOTMEGA = 3
    PX4 = 12


MAV_MOUNT_MODE_MAVLINK_TARGETING = 2
"""``MAV_MOUNT_MODE``: the mount follows the angles it is sent (here: the mission's)."""

QGC_ALTITUDE_MODE_RELATIVE = 1
"""QGC's ``AltitudeMode`` for heights above the home position (frame 3)."""


class VehicleKind(StrEnum):
    """How a ``MAV_TYPE`` flies, which decides the take-off item and the speed type."""

    MULTIROTOR = "multirotor"
    FIXED_WING = "fixed_wing"
    VTOL = "vtol"
    SURFACE = "surface"


_FIXED_WING = frozenset({1, 16, 17, 28})  # FIXED_WING, FLAPPING_WING, KITE, PARAFOIL
_SURFACE = frozenset({10, 11, 12})  # GROUND_ROVER, SURFACE_BOAT, SUBMARINE
_VTOL = frozenset(range(19, 26))  # VTOL_TAILSITTER_DUOROTOR .. VTOL_RESERVED5


def vehicle_kind(mav_type: int) -> VehicleKind:
    """Classify a ``MAV_TYPE``; anything not a plane, VTOL or surface vehicle hovers."""
    if mav_type in _FIXED_WING:
        return VehicleKind.FIXED_WING
    if mav_type in _VTOL:
        return VehicleKind.VTOL
    if mav_type in _SURFACE:
        return VehicleKind.SURFACE
    return VehicleKind.MULTIROTOR
