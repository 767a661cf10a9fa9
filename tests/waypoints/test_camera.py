from __future__ import annotations

import pytest

from lmpath.errors import ConfigError
from lmpath.waypoints.camera import PRESETS, CameraSpec, footprint, get_camera


def test_qgc_cameracalc_values() -> None:
    # QGC CameraCalc for the Sony ILCE-QX1 at 50 m: 1.33 cm/px, 72.5 m x 48.3 m.
    fp = footprint(get_camera("sony-ilce-qx1"), altitude_m=50, front_overlap=0.7, side_overlap=0.6)
    assert fp.gsd_cm == pytest.approx(50 * 23.2 * 100 / (5456 * 16))
    assert fp.side_m == pytest.approx(72.5, abs=0.01)
    assert fp.front_m == pytest.approx(48.26, abs=0.01)
    assert fp.line_spacing_m == pytest.approx(fp.side_m * 0.4)
    assert fp.trigger_distance_m == pytest.approx(fp.front_m * 0.3)


def test_footprint_scales_with_altitude() -> None:
    cam = get_camera("dji-mavic-3e")
    a, b = footprint(cam, altitude_m=40), footprint(cam, altitude_m=80)
    assert b.side_m == pytest.approx(2 * a.side_m) and b.gsd_cm == pytest.approx(2 * a.gsd_cm)


def test_portrait_swaps_sides() -> None:
    land = CameraSpec("x", 20, 10, 4000, 2000, 10)
    port = CameraSpec("x", 20, 10, 4000, 2000, 10, landscape=False)
    a, b = footprint(land, altitude_m=50), footprint(port, altitude_m=50)
    assert a.side_m == pytest.approx(100) and a.front_m == pytest.approx(50)
    assert b.side_m == pytest.approx(50) and b.front_m == pytest.approx(100)


def test_errors() -> None:
    with pytest.raises(ConfigError, match="choose one of"):
        get_camera("potato")
    with pytest.raises(ConfigError, match="focal_length_mm"):
        CameraSpec("bad", 1, 1, 10, 10, 0)
    with pytest.raises(ConfigError, match="overlap"):
        footprint(PRESETS["canon-s100"], altitude_m=10, side_overlap=1.0)
    with pytest.raises(ConfigError, match="altitude"):
        footprint(PRESETS["canon-s100"], altitude_m=0)
