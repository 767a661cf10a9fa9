"""The exporter interface and its registry (one entry per format the CLI accepts).

An exporter is pure: :meth:`Exporter.render` turns a :class:`~lmpath.export.model.FlightMission`
into the bytes of one file; :func:`lmpath.export.io.write_exports` writes them atomically.
Adding a format is one module with a class and a ``@EXPORTERS.register`` line.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from lmpath.export.model import FlightMission
from lmpath.registry import Registry


@dataclass(frozen=True)
class ExportOptions:
    """Settings the formats share.

    Attributes
    ----------
    drone
        DJI preset name for ``kmz`` (see :data:`lmpath.export.drones.DRONES`).
    rc_lost_action
        DJI ``executeRCLostAction`` when the remote-control link is lost: ``goBack`` (default),
        ``hover`` or ``landing``.
    created_ms
        Creation time written into the KMZ (Unix ms); 0 (default) leaves the optional
        ``createTime`` / ``updateTime`` out, so the same mission gives the same bytes.
    """

    drone: str = "mavic-3e"
    rc_lost_action: str = "goBack"
    created_ms: int = 0


class Exporter(Protocol):
    """Renders a mission in one file format."""

    name: str
    suffix: str

    def render(self, mission: FlightMission, options: ExportOptions) -> bytes:
        """The file's content; raises :class:`~lmpath.errors.ExportError` when it cannot."""
        ...


EXPORTERS: Registry[Exporter] = Registry("export format")
