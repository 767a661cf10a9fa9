from __future__ import annotations

import pytest

import lmpath.mission
from lmpath.mission.commands import MavCmd, VehicleKind, vehicle_kind


@pytest.mark.parametrize(
    ("mav_type", "kind"),
    [
        (0, VehicleKind.MULTIROTOR),  # generic: treated as hovering
        (1, VehicleKind.FIXED_WING),
        (2, VehicleKind.MULTIROTOR),
        (4, VehicleKind.MULTIROTOR),  # helicopter
        (10, VehicleKind.SURFACE),  # rover
        (11, VehicleKind.SURFACE),  # boat
        (13, VehicleKind.MULTIROTOR),  # hexarotor
        (19, VehicleKind.VTOL),
        (22, VehicleKind.VTOL),
        (25, VehicleKind.VTOL),
        (26, VehicleKind.MULTIROTOR),
    ],
)
def test_vehicle_kind(mav_type: int, kind: VehicleKind) -> None:
    assert vehicle_kind(mav_type) is kind


def test_command_numbers_match_mavlink() -> None:
    assert {c.name: int(c) for c in MavCmd} == {
        "NAV_WAYPOINT": 16,
        "NAV_RETURN_TO_LAUNCH": 20,
        "NAV_TAKEOFF": 22,
        "NAV_VTOL_TAKEOFF": 84,
        "DO_CHANGE_SPEED": 178,
        "DO_MOUNT_CONTROL": 205,
        "DO_SET_CAM_TRIGG_DIST": 206,
        "IMAGE_START_CAPTURE": 2000,
    }


def test_public_exports() -> None:
    assert sorted(lmpath.mission.__all__) == [
        "PlanFile",
        "Trigger",
        "Zone",
        "build_mission",
        "parse_plan",
        "read_plan",
        "write_plan",
    ]
    for name in lmpath.mission.__all__:
        assert getattr(lmpath.mission, name) is not None
