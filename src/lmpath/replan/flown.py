"""Where the photos of a flown search were taken, in WGS84 (lon, lat), from three kinds of record.

- Our mission ``.plan`` plus ``reached``: the index (0-based, in the file's ``mission.items``) of
  the last item the vehicle reached; every photo (an image-capture item, MAV_CMD 2000, or the
  waypoint holding it) up to that item counts, taken at the waypoint before it. PX4's
  MISSION_ITEM_REACHED ``seq`` is this index; ArduPilot's counts its home as item 0, so subtract 1.
- A GeoJSON of photo positions: every Point (and MultiPoint) feature.
- A PX4 ULog (``.ulg``, needs ``pyulog``): its ``camera_capture`` messages (lat, lon in degrees);
  without any, its position log ``vehicle_global_position``: our photo missions hold still at
  every photo point (``photo_dwell_s``), so each airborne hover (ground speed under 0.5 m/s and
  climb rate under 0.3 m/s for at least 0.5 s, more than 3 m above the log's lowest altitude)
  counts as one photo at the hover's mean position, and a warning says so. A log with neither
  is an error.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np

from lmpath.errors import ConfigError, MissingDependencyError, PlanFileError

IMAGE_CAPTURE = 2000
NAV_WAYPOINT = 16
HOVER_SPEED_M_S = 0.5  # ground speed below which the vehicle holds still (a photo point)
HOVER_CLIMB_M_S = 0.3
HOVER_MIN_S = 0.5
AIRBORNE_M = 3.0  # above the log's lowest altitude: not on the ground
log = logging.getLogger("lmpath")


def _from_plan(path: Path, reached: int | None) -> np.ndarray:
    if reached is None:
        raise ConfigError("--flown with a .plan needs --reached N (the last item reached)")
    try:
        items = json.loads(path.read_text(encoding="utf-8"))["mission"]["items"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise PlanFileError(f"cannot read the mission items: {exc}", path=path) from None
    if not 0 <= reached < len(items):
        raise ConfigError(
            f"--reached {reached} is outside the mission's items 0..{len(items) - 1}", path=path
        )
    pts: list[tuple[float, float]] = []
    last: tuple[float, float] | None = None
    for it in items[: reached + 1]:
        cmd, p = it.get("command"), it.get("params") or []
        if cmd == NAV_WAYPOINT and len(p) >= 6:
            last = (float(p[5]), float(p[4]))
        elif cmd == IMAGE_CAPTURE and last is not None:
            pts.append(last)
    return np.array(pts, dtype=float).reshape(-1, 2)


def _from_geojson(path: Path) -> np.ndarray:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ConfigError(f"not a readable GeoJSON file: {exc}", path=path) from None
    feats = doc.get("features", []) if isinstance(doc, dict) else []
    pts: list[list[float]] = []
    for f in feats:
        g = (f or {}).get("geometry") or {}
        if g.get("type") == "Point":
            pts.append(list(g["coordinates"][:2]))
        elif g.get("type") == "MultiPoint":
            pts += [list(c[:2]) for c in g["coordinates"]]
    arr = np.array(pts, dtype=float).reshape(-1, 2)
    if len(arr) and (np.abs(arr[:, 0]).max() > 180 or np.abs(arr[:, 1]).max() > 90):
        raise ConfigError("photo positions must be WGS84 lon, lat in degrees", path=path)
    return arr


def _from_ulog(path: Path) -> np.ndarray:
    try:
        from pyulog import ULog
    except ImportError:
        raise MissingDependencyError("pyulog", "replan") from None
    try:
        with path.open("rb") as fh:  # pyulog leaves a file it opened itself open on errors
            ulog = ULog(fh, ["camera_capture", "vehicle_global_position"])
    except Exception as exc:  # pyulog raises plain exceptions on corrupt files
        raise ConfigError(f"not a readable ULog: {exc}", path=path) from None
    caps = [d for d in ulog.data_list if d.name == "camera_capture"]
    if not caps:
        pos = [d for d in ulog.data_list if d.name == "vehicle_global_position"]
        if not pos:
            raise ConfigError(
                "the ULog holds no camera_capture messages and no vehicle_global_position "
                "log (no photo positions)",
                path=path,
            )
        d = min(pos, key=lambda x: x.multi_id)
        stops = hover_stops(
            d.data["timestamp"].astype(float) * 1e-6,
            d.data["lon"].astype(float),
            d.data["lat"].astype(float),
            d.data["alt"].astype(float),
        )
        log.warning(
            "%s: no camera_capture messages; took the %d hover(s) of vehicle_global_position "
            "as the photo points",
            path,
            len(stops),
        )
        return stops
    lat = np.concatenate([d.data["lat"] for d in caps]).astype(float)
    lon = np.concatenate([d.data["lon"] for d in caps]).astype(float)
    return np.column_stack([lon, lat])


def hover_stops(t_s: np.ndarray, lon: np.ndarray, lat: np.ndarray, alt: np.ndarray) -> np.ndarray:
    """(k, 2) lon, lat of each airborne hover of a position track (see the module notes).

    >>> t = np.arange(0, 6, 0.1)
    >>> lon = np.where(t < 2, 8.0 + t * 1e-4, 8.0002)  # flies 2 s, then holds still
    >>> hover_stops(t, lon, np.full(len(t), 47.0), np.where(t > 0.5, 40.0, 0.0)).round(4).tolist()
    [[8.0002, 47.0]]
    """
    t, x0, y0, z = (np.asarray(a, dtype=float) for a in (t_s, lon, lat, alt))
    if len(t) < 2:
        return np.empty((0, 2))
    order = np.argsort(t, kind="stable")
    t, x0, y0, z = t[order], x0[order], y0[order], z[order]
    r = 6_371_000.0
    x = np.radians(x0) * r * np.cos(np.radians(float(np.mean(y0))))
    y = np.radians(y0) * r
    dt = np.maximum(np.diff(t), 1e-6)
    still = (np.hypot(np.diff(x), np.diff(y)) / dt < HOVER_SPEED_M_S) & (
        np.abs(np.diff(z)) / dt < HOVER_CLIMB_M_S
    )
    still &= np.minimum(z[:-1], z[1:]) > float(z.min()) + AIRBORNE_M
    out = []
    k = 0
    while k < len(still):
        if not still[k]:
            k += 1
            continue
        e = k
        while e < len(still) and still[e]:
            e += 1
        if t[e] - t[k] >= HOVER_MIN_S:  # segments k..e-1: samples k..e
            out.append((float(x0[k : e + 1].mean()), float(y0[k : e + 1].mean())))
        k = e
    return np.array(out, dtype=float).reshape(-1, 2)


def photos_lonlat(path: str | Path, *, reached: int | None = None) -> np.ndarray:
    """(n, 2) WGS84 lon, lat of the flown photos in ``path`` (.plan, .geojson/.json or .ulg)."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError("no such file", path=p)
    suffix = p.suffix.lower()
    if suffix == ".plan":
        return _from_plan(p, reached)
    if suffix in (".geojson", ".json"):
        return _from_geojson(p)
    if suffix == ".ulg":
        return _from_ulog(p)
    raise ConfigError("--flown must be a .plan, a .geojson of photo points or a PX4 .ulg", path=p)
