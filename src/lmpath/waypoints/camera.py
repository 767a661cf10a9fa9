"""Camera model with QGroundControl CameraCalc semantics: sensor, image size, focal length -> GSD, footprint.

QGC (``src/MissionManager/CameraCalc.cc``) computes, for a landscape camera (the long sensor side across
track)::

    image_density_cm = altitude * sensor_width * 100 / (image_width * focal_length)
    footprint_side   = image_width  * image_density_cm / 100     # across track, metres
    footprint_front  = image_height * image_density_cm / 100     # along track, metres
    adjusted_side    = footprint_side  * (1 - side_overlap)      # line spacing
    adjusted_front   = footprint_front * (1 - front_overlap)     # trigger distance

Portrait orientation swaps the sensor and image sides. Values here are the same, in metres.

Presets (name -> source):

- ``sony-ilce-qx1``: 23.2 x 15.4 mm, 5456 x 3632 px, 16 mm. QGC ``CameraMetaData.cc`` (Sony SEL16F28 lens).
- ``canon-s100``: 7.6 x 5.7 mm, 4000 x 3000 px, 5.2 mm. QGC ``CameraMetaData.cc``.
- ``typhoon-h-cgo3``: 6.264 x 4.698 mm, 4000 x 3000 px, 14 mm. QGC ``CameraMetaData.cc`` (Yuneec CGO3+).
- ``dji-mavic-3e``: 17.3 x 13.0 mm (4/3" CMOS), 5280 x 3956 px, 12.29 mm (24 mm equivalent). DJI Mavic 3
  Enterprise specifications page (wide camera).
- ``dji-phantom-4-pro``: 13.2 x 8.8 mm (1" CMOS), 5472 x 3648 px, 8.8 mm. DJI Phantom 4 Pro specifications;
  the same values appear in QGC's camera list.
"""

from __future__ import annotations

from dataclasses import dataclass

from lmpath.errors import ConfigError


@dataclass(frozen=True)
class CameraSpec:
    """A camera's sensor and lens (mm, px)."""

    name: str
    sensor_width_mm: float
    sensor_height_mm: float
    image_width_px: int
    image_height_px: int
    focal_length_mm: float
    landscape: bool = True

    def __post_init__(self) -> None:
        for field_name in (
            "sensor_width_mm",
            "sensor_height_mm",
            "image_width_px",
            "image_height_px",
            "focal_length_mm",
        ):
            value = getattr(self, field_name)
            if not value > 0:
                raise ConfigError(
                    f"camera {self.name!r}: {field_name} must be positive, got {value}"
                )


PRESETS: dict[str, CameraSpec] = {
    c.name: c
    for c in (
        CameraSpec("sony-ilce-qx1", 23.2, 15.4, 5456, 3632, 16.0),
        CameraSpec("canon-s100", 7.6, 5.7, 4000, 3000, 5.2),
        CameraSpec("typhoon-h-cgo3", 6.264, 4.698, 4000, 3000, 14.0),
        CameraSpec("dji-mavic-3e", 17.3, 13.0, 5280, 3956, 12.29),
        CameraSpec("dji-phantom-4-pro", 13.2, 8.8, 5472, 3648, 8.8),
    )
}


def get_camera(name: str) -> CameraSpec:
    """A preset by name; a :class:`ConfigError` lists the choices."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ConfigError(
            f"unknown camera {name!r}; choose one of: {', '.join(sorted(PRESETS))}"
        ) from None


@dataclass(frozen=True)
class Footprint:
    """What a camera sees from an altitude, in metres.

    Examples
    --------
    >>> fp = footprint(get_camera("sony-ilce-qx1"), altitude_m=50.0)
    >>> round(fp.gsd_cm, 3), round(fp.side_m, 2), round(fp.front_m, 2)
    (1.329, 72.5, 48.26)
    """

    altitude_m: float
    gsd_cm: float
    side_m: float
    front_m: float
    line_spacing_m: float
    trigger_distance_m: float


def footprint(
    camera: CameraSpec, *, altitude_m: float, front_overlap: float = 0.0, side_overlap: float = 0.0
) -> Footprint:
    """The ground footprint and spacings of ``camera`` at ``altitude_m`` (QGC CameraCalc maths)."""
    if not altitude_m > 0:
        raise ConfigError(f"altitude must be positive, got {altitude_m}")
    for name, v in (("front_overlap", front_overlap), ("side_overlap", side_overlap)):
        if not 0 <= v < 1:
            raise ConfigError(f"{name} must be in [0, 1), got {v}")
    if camera.landscape:
        sensor_w, img_w, img_h = (
            camera.sensor_width_mm,
            camera.image_width_px,
            camera.image_height_px,
        )
    else:
        sensor_w, img_w, img_h = (
            camera.sensor_height_mm,
            camera.image_height_px,
            camera.image_width_px,
        )
    gsd_cm = altitude_m * sensor_w * 100.0 / (img_w * camera.focal_length_mm)
    side = img_w * gsd_cm / 100.0
    front = img_h * gsd_cm / 100.0
    return Footprint(
        altitude_m=altitude_m,
        gsd_cm=gsd_cm,
        side_m=side,
        front_m=front,
        line_spacing_m=side * (1.0 - side_overlap),
        trigger_distance_m=front * (1.0 - front_overlap),
    )
