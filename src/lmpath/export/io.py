"""The disk edge of the export stage: read a ``.plan`` (and its ``waypoints.geojson``), write files.

Everything is rendered in memory first and only then written, each file atomically, so a format
that refuses the mission leaves no partial set behind.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from lmpath.atomic import write_bytes
from lmpath.errors import ExportError
from lmpath.export.base import EXPORTERS, ExportOptions
from lmpath.export.model import FlightMission, WaypointInfo, flight_mission
from lmpath.mission.items import parse_mission_items, read_mission_items
from lmpath.mission.reader import parse_plan, read_plan

log = logging.getLogger("lmpath")

WAYPOINTS_FILE = "waypoints.geojson"


def read_waypoint_info(path: str | Path) -> WaypointInfo:
    """A ``waypoints.geojson`` (as ``lmpath plan`` writes it) as :class:`WaypointInfo`."""
    p = Path(path)
    try:
        obj = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ExportError("no such file", path=p) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ExportError(f"cannot read the waypoints: {exc}", path=p) from None
    return WaypointInfo.from_geojson(obj, source=str(p))


def load_mission(
    plan_path: str | Path, *, waypoints_path: str | Path | None = None
) -> FlightMission:
    """The mission of a ``.plan``, with ``p`` and visit order from its ``waypoints.geojson``.

    Parameters
    ----------
    plan_path
        A QGC ``.plan`` with mission items (e.g. ``mission.plan`` from ``lmpath plan``).
    waypoints_path
        The lattice waypoints; by default the ``waypoints.geojson`` beside the plan, if any
        (without it the KML and GeoJSON carry the visit order but no ``p``; a log line says so).

    Raises
    ------
    PlanFileError
        Not a readable ``.plan``.
    ExportError
        No mission items, or an unreadable waypoints file.
    """
    plan_path = Path(plan_path)
    plan = read_plan(plan_path)
    items = read_mission_items(plan_path)
    info = None
    if waypoints_path is not None:
        info = read_waypoint_info(waypoints_path)
    elif (plan_path.parent / WAYPOINTS_FILE).is_file():
        info = read_waypoint_info(plan_path.parent / WAYPOINTS_FILE)
    else:
        log.info("no %s beside %s: exports carry no probabilities", WAYPOINTS_FILE, plan_path.name)
    return flight_mission(plan, items, name=plan_path.stem, waypoints=info)


def format_for(path: str | Path, fmt: str | None = None) -> str:
    """The export format named ``fmt``, else the one whose suffix ``path`` has."""
    if fmt is not None:
        EXPORTERS.get(fmt)  # a ConfigError listing the formats when unknown
        return fmt
    suffix = Path(path).suffix.lower()
    for name in EXPORTERS:
        if EXPORTERS.create(name).suffix == suffix:
            return name
    known = ", ".join(EXPORTERS.create(n).suffix for n in EXPORTERS)
    raise ExportError(
        f"cannot tell the format from the suffix {suffix!r} (known: {known}); use --format",
        path=path,
    )


def render(mission: FlightMission, fmt: str, options: ExportOptions | None = None) -> bytes:
    """The bytes of ``mission`` in format ``fmt``."""
    return EXPORTERS.create(fmt).render(mission, options or ExportOptions())


def export_file(
    mission: FlightMission,
    path: str | Path,
    fmt: str | None = None,
    options: ExportOptions | None = None,
) -> Path:
    """Write ``mission`` to ``path`` (format from ``fmt`` or the suffix), atomically."""
    data = render(mission, format_for(path, fmt), options)
    return _write(Path(path), data)


def render_exports(
    missions: Sequence[FlightMission],
    out_dir: str | Path,
    formats: Sequence[str],
    options: ExportOptions | None = None,
    *,
    stem: str = "mission",
) -> list[tuple[Path, bytes]]:
    """(path, bytes) of every mission in every format, rendered but not written.

    One mission gives ``STEM.kmz``, ``STEM.waypoints``...; several (drones, sorties) give
    ``STEM-1.kmz``, ``STEM-2.kmz``... in the order given.
    """
    if not missions:
        raise ExportError("no mission to export")
    out = Path(out_dir)
    pending: list[tuple[Path, bytes]] = []
    for k, mission in enumerate(missions, start=1):
        name = stem if len(missions) == 1 else f"{stem}-{k}"
        for fmt in formats:
            exporter = EXPORTERS.create(fmt)
            data = exporter.render(mission, options or ExportOptions())
            pending.append((out / f"{name}{exporter.suffix}", data))
    return pending


def write_rendered(pending: Sequence[tuple[Path, bytes]]) -> list[Path]:
    """Write what :func:`render_exports` returned, each file atomically."""
    return [_write(path, data) for path, data in pending]


def write_exports(
    missions: Sequence[FlightMission],
    out_dir: str | Path,
    formats: Sequence[str],
    options: ExportOptions | None = None,
    *,
    stem: str = "mission",
) -> list[Path]:
    """Render every mission in every format, then write them all (none when one fails)."""
    return write_rendered(render_exports(missions, out_dir, formats, options, stem=stem))


def mission_from_objects(
    plan_obj: dict[str, Any], waypoints_obj: dict[str, Any] | None, *, name: str = "mission"
) -> FlightMission:
    """The mission of an in-memory ``.plan`` object and ``waypoints.geojson`` object (a run's)."""
    plan = parse_plan(plan_obj, source=name)
    items = parse_mission_items(plan_obj, source=name)
    info = None if waypoints_obj is None else WaypointInfo.from_geojson(waypoints_obj)
    return flight_mission(plan, items, name=name, waypoints=info)


def _write(path: Path, data: bytes) -> Path:
    try:
        return write_bytes(path, data)
    except OSError as exc:
        raise ExportError(f"cannot write: {exc.strerror or exc}", path=path) from exc
