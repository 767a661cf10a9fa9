from __future__ import annotations

import json
from pathlib import Path

import pytest

from lmpath.errors import ConfigError
from lmpath.replan.flown import photos_lonlat


def _plan(tmp: Path) -> Path:
    def wp(lat: float, lon: float) -> dict[str, object]:
        return {"command": 16, "params": [1, 0, 0, None, lat, lon, 40]}

    items = [
        {"command": 22, "params": [0, 0, 0, None, 0, 0, 40]},
        wp(47.0, 8.0),  # routing corner: no photo
        wp(47.1, 8.1),
        {"command": 2000, "params": [0, 0, 1, 0, 0, 0, 0]},
        wp(47.2, 8.2),
        {"command": 2000, "params": [0, 0, 1, 0, 0, 0, 0]},
        {"command": 20, "params": [0, 0, 0, 0, 0, 0, 0]},
    ]
    p = tmp / "flown.plan"
    p.write_text(json.dumps({"fileType": "Plan", "mission": {"items": items}}))
    return p


def test_plan_photos_up_to_the_reached_item(tmp_path: Path) -> None:
    p = _plan(tmp_path)
    assert photos_lonlat(p, reached=2).shape == (0, 2)  # at waypoint 2, before its photo
    assert photos_lonlat(p, reached=3).tolist() == [[8.1, 47.1]]
    assert photos_lonlat(p, reached=6).tolist() == [[8.1, 47.1], [8.2, 47.2]]
    with pytest.raises(ConfigError, match="--reached"):
        photos_lonlat(p)
    with pytest.raises(ConfigError, match="outside"):
        photos_lonlat(p, reached=7)


def test_geojson_points(tmp_path: Path) -> None:
    doc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": [8.5, 47.3]}},
        {"type": "Feature", "geometry": {"type": "MultiPoint", "coordinates": [[8.6, 47.4], [8.7, 47.5]]}},
        {"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}},
    ]}  # fmt: skip
    p = tmp_path / "photos.geojson"
    p.write_text(json.dumps(doc))
    assert photos_lonlat(p).tolist() == [[8.5, 47.3], [8.6, 47.4], [8.7, 47.5]]
    bad = tmp_path / "bad.geojson"
    bad.write_text(
        json.dumps({"features": [{"geometry": {"type": "Point", "coordinates": [470, 8]}}]})
    )
    with pytest.raises(ConfigError, match="WGS84"):
        photos_lonlat(bad)


def test_unknown_kinds_are_errors(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no such file"):
        photos_lonlat(tmp_path / "nope.plan")
    (tmp_path / "x.txt").write_text("")
    with pytest.raises(ConfigError, match="--flown must be"):
        photos_lonlat(tmp_path / "x.txt")
    (tmp_path / "x.ulg").write_bytes(b"not a ulog")
    pytest.importorskip("pyulog", reason="pyulog is not installed")
    with pytest.raises(ConfigError, match="ULog"):
        photos_lonlat(tmp_path / "x.ulg")


def _ulog(path: Path, lonlat: list[tuple[float, float]]) -> Path:
    """A minimal PX4 ULog (file format spec: header, F, A, D messages) with camera_capture."""
    import struct

    def msg(kind: bytes, body: bytes) -> bytes:
        return struct.pack("<HB", len(body), kind[0]) + body

    out = bytearray(b"ULog\x01\x12\x35" + bytes([1]) + struct.pack("<Q", 0))
    out += msg(b"B", bytes(8) + bytes(8) + struct.pack("<3Q", 0, 0, 0))  # flag bits: none
    fmt = "camera_capture:uint64_t timestamp;double lat;double lon;float alt;uint32_t seq;"
    out += msg(b"F", fmt.encode())
    out += msg(b"A", struct.pack("<BH", 0, 1) + b"camera_capture")
    for k, (lon, lat) in enumerate(lonlat):
        out += msg(b"D", struct.pack("<HQddfI", 1, 1_000_000 * (k + 1), lat, lon, 40.0, k))
    path.write_bytes(bytes(out))
    return path


def test_ulog_camera_captures(tmp_path: Path) -> None:
    pyulog = pytest.importorskip("pyulog", reason="pyulog is not installed")
    pts = [(8.5461, 47.3971), (8.5472, 47.3975), (8.5480, 47.3979)]
    raw = _ulog(tmp_path / "raw.ulg", pts)
    # round trip through pyulog's own writer, so the file is one pyulog writes as well as reads
    with raw.open("rb") as fh:
        log = pyulog.ULog(fh)
    written = tmp_path / "flight.ulg"
    with written.open("wb") as fh:
        log.write_ulog(fh)
    got = photos_lonlat(written)
    assert got.tolist() == [list(p) for p in pts]
    empty = _ulog(tmp_path / "none.ulg", [])
    with pytest.raises(ConfigError, match="camera_capture"):
        photos_lonlat(empty)


def _position_ulog(path: Path, track: list[tuple[float, float, float, float]]) -> Path:
    """A ULog with only ``vehicle_global_position`` (t_s, lon, lat, alt) samples."""
    import struct

    def msg(kind: bytes, body: bytes) -> bytes:
        return struct.pack("<HB", len(body), kind[0]) + body

    out = bytearray(b"ULog\x01\x12\x35" + bytes([1]) + struct.pack("<Q", 0))
    out += msg(b"B", bytes(8) + bytes(8) + struct.pack("<3Q", 0, 0, 0))
    fmt = "vehicle_global_position:uint64_t timestamp;double lat;double lon;float alt;"
    out += msg(b"F", fmt.encode())
    out += msg(b"A", struct.pack("<BH", 0, 1) + b"vehicle_global_position")
    for t, lon, lat, alt in track:
        out += msg(b"D", struct.pack("<HQddf", 1, int(t * 1e6), lat, lon, alt))
    path.write_bytes(bytes(out))
    return path


def test_ulog_without_captures_falls_back_to_the_hovers_of_the_position_log(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    pytest.importorskip("pyulog", reason="pyulog is not installed")
    import numpy as np

    home, a, b = (8.5450, 47.3970), (8.5461, 47.3971), (8.5472, 47.3975)
    legs = [  # (duration s, from, to, alt from, alt to): ground, climb, fly, hold, fly, hold, back
        (2.0, home, home, 400.0, 400.0), (4.0, home, home, 400.0, 440.0),
        (10.0, home, a, 440.0, 440.0), (1.5, a, a, 440.0, 440.0),
        (10.0, a, b, 440.0, 440.0), (1.5, b, b, 440.0, 440.0),
        (15.0, b, home, 440.0, 440.0), (4.0, home, home, 440.0, 400.0),
    ]  # fmt: skip
    track, t0 = [], 0.0
    for dur, p, q, z0, z1 in legs:
        for s in np.arange(0.0, dur, 0.1):
            f = s / dur
            track.append((t0 + s, p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1]),
                          z0 + f * (z1 - z0)))  # fmt: skip
        t0 += dur
    f = _position_ulog(tmp_path / "pos.ulg", track)
    with caplog.at_level("WARNING", logger="lmpath"):
        got = photos_lonlat(f)
    np.testing.assert_allclose(got, [a, b], atol=2e-6)  # the two holds, not the ground or climb
    assert "vehicle_global_position" in caplog.text
    # neither captures nor positions: an error names both
    with pytest.raises(ConfigError, match=r"camera_capture.*vehicle_global_position"):
        photos_lonlat(_ulog(tmp_path / "none.ulg", []))
