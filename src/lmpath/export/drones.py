"""DJI enterprise drone presets for WPML export: enumeration values and the limits DJI states.

Every value comes from DJI's Cloud API documentation (DJI WPML is specified there):

- ``droneEnumValue`` / ``droneSubEnumValue``: "Aircraft/RC/Dock enumeration values" (domain 0,
  type, sub_type), and ``payloadEnumValue`` / ``payloadPositionIndex``: "Camera enumeration values"
  (type-subtype-gimbalindex), both on the Product Support page,
  https://developer.dji.com/doc/cloud-api-tutorial/en/overview/product-support.html
- the speed range [1, 15] m/s (``autoFlightSpeed``, ``waypointSpeed``, ``globalTransitionalSpeed``),
  ``globalRTHHeight`` [2, 1500] m, ``takeOffSecurityHeight`` [1.2, 1500] m and the index range
  [0, 65535] (``wpml:index``, ``actionGroupId``): the waylines.wpml and common-element pages,
  https://developer.dji.com/doc/cloud-api-tutorial/en/api-reference/dji-wpml/waylines-wpml.html
  https://developer.dji.com/doc/cloud-api-tutorial/en/api-reference/dji-wpml/common-element.html

(Read from the Chinese edition of these pages, ``/doc/cloud-api-tutorial/cn/...``, which carries the
same tables.) The spec states one speed range and one height range for all the models it lists; the presets
carry them per drone so that a model with other limits is one line to add.

Examples
--------
>>> d = get_drone("m30t")
>>> d.drone_enum, d.drone_sub_enum, d.payload_enum
(67, 1, 53)
"""

from __future__ import annotations

from dataclasses import dataclass

from lmpath.errors import ExportError

SPEC_SPEED_RANGE_M_S = (1.0, 15.0)  # waylines.wpml: autoFlightSpeed / waypointSpeed [1, 15]
SPEC_RTH_HEIGHT_RANGE_M = (2.0, 1500.0)  # waylines.wpml: globalRTHHeight [2, 1500]
SPEC_TAKEOFF_HEIGHT_RANGE_M = (1.2, 1500.0)  # takeOffSecurityHeight, remote-control case
SPEC_MAX_INDEX = 65535  # wpml:index, actionGroupId: [0, 65535]
LENS_INDEX_DRONES = frozenset({67, 91, 100, 99})  # takePhoto payloadLensIndex: M30, M3D, M4D, M4


@dataclass(frozen=True)
class DronePreset:
    """One aircraft + camera combination as WPML names it.

    Attributes
    ----------
    name
        The ``--drone`` value.
    title
        Human-readable model.
    drone_enum, drone_sub_enum
        ``wpml:droneEnumValue`` and ``wpml:droneSubEnumValue``.
    payload_enum, payload_position
        ``wpml:payloadEnumValue`` and ``wpml:payloadPositionIndex`` (gimbalindex, 0: main gimbal).
    lenses
        ``wpml:imageFormat`` / ``wpml:payloadLensIndex``: which lenses store a photo.
    speed_range_m_s, height_range_m
        The limits enforced on export.
    """

    name: str
    title: str
    drone_enum: int
    drone_sub_enum: int
    payload_enum: int
    payload_position: int = 0
    lenses: str = "wide"
    speed_range_m_s: tuple[float, float] = SPEC_SPEED_RANGE_M_S
    height_range_m: tuple[float, float] = SPEC_RTH_HEIGHT_RANGE_M
    max_waypoints: int = SPEC_MAX_INDEX + 1

    @property
    def per_photo_lenses(self) -> bool:
        """Whether ``takePhoto`` names its lenses (``payloadLensIndex``).

        The common-element table lists ``payloadLensIndex`` for M30/M30T, M3D/M3TD, M4D/M4TD and
        M4E/M4T only; the other models take the template's global ``imageFormat``.
        """
        return self.drone_enum in LENS_INDEX_DRONES


# Product Support page, "Aircraft/RC/Dock enumeration values" (type, sub_type) and "Camera
# enumeration values" (type-subtype-gimbalindex):
DRONES: dict[str, DronePreset] = {
    d.name: d
    for d in (
        # Mavic 3 Enterprise series (M3E camera): 0-77-0; Mavic 3E Camera: 66-0-0.
        DronePreset("mavic-3e", "DJI Mavic 3E", 77, 0, 66),
        # Mavic 3 Enterprise series (M3T camera): 0-77-1; Mavic 3T Camera: 67-0-0.
        DronePreset("mavic-3t", "DJI Mavic 3T", 77, 1, 67, lenses="wide,ir"),
        # Matrice 30: 0-67-0; Matrice 30 Camera: 52-0-0.
        DronePreset("m30", "DJI Matrice 30", 67, 0, 52),
        # Matrice 30T: 0-67-1; Matrice 30T Camera: 53-0-0.
        DronePreset("m30t", "DJI Matrice 30T", 67, 1, 53, lenses="wide,ir"),
        # DJI Matrice 4 series (M4E camera): 0-99-0; DJI Matrice 4E Camera: 88-0-0.
        DronePreset("m4e", "DJI Matrice 4E", 99, 0, 88),
        # DJI Matrice 4 series (M4T camera): 0-99-1; DJI Matrice 4T Camera: 89-0-0.
        DronePreset("m4t", "DJI Matrice 4T", 99, 1, 89, lenses="wide,ir"),
        # Matrice 350 RTK: 0-89-0; Zenmuse H20T on the main (left) gimbal: 43-0-0.
        DronePreset("m350-h20t", "DJI Matrice 350 RTK + Zenmuse H20T", 89, 0, 43, lenses="wide,ir"),
        # Matrice 350 RTK: 0-89-0; Zenmuse H30T on the main (left) gimbal: 83-0-0.
        DronePreset("m350-h30t", "DJI Matrice 350 RTK + Zenmuse H30T", 89, 0, 83, lenses="wide,ir"),
        # Matrice 300 RTK: 0-60-0; Zenmuse H20T on the main (left) gimbal: 43-0-0.
        DronePreset("m300-h20t", "DJI Matrice 300 RTK + Zenmuse H20T", 60, 0, 43, lenses="wide,ir"),
    )
}


def get_drone(name: str) -> DronePreset:
    """The preset called ``name``; an :class:`ExportError` lists the choices."""
    try:
        return DRONES[name]
    except KeyError:
        raise ExportError(
            f"unknown drone {name!r}; choose one of: {', '.join(sorted(DRONES))}"
        ) from None
