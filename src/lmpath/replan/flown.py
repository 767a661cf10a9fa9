"""Where the photos of a flown search were taken, in WGS84 (lon, lat), from three kinds of record.

- Our mission ``.plan`` plus ``reached``: the index (0-based, in the file's ``mission.items``) of
  the last item the vehicle reached; every photo (an image-capture item, MAV_CMD 2000, or the
  waypoint holding it) up to that item counts, taken at the waypoint before it. PX4's
  MISSION_ITEM_REACHED ``seq`` is this index; ArduPilot's counts its home as item 0, so subtract 1.
- A GeoJSON of photo positions: every Point (and MultiPoint) feature.
- A PX4 ULog (``.ulg``, needs ``pyulog``): its ``camera_capture`` messages (lat, lon in degrees),
  else, without any, nothing is guessed: an error says so.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lmpath.errors import ConfigError, MissingDependencyError, PlanFileError

IMAGE_CAPTURE = 2000
NAV_WAYPOINT = 16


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
            log = ULog(fh, ["camera_capture"])
    except Exception as exc:  # pyulog raises plain exceptions on corrupt files
        raise ConfigError(f"not a readable ULog: {exc}", path=path) from None
    caps = [d for d in log.data_list if d.name == "camera_capture"]
    if not caps:
        raise ConfigError(
            "the ULog holds no camera_capture messages (no photo positions)", path=path
        )
    lat = np.concatenate([d.data["lat"] for d in caps]).astype(float)
    lon = np.concatenate([d.data["lon"] for d in caps]).astype(float)
    return np.column_stack([lon, lat])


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
