"""One exception tree for lmpath.

Every user-facing failure is an :class:`LmpathError` subclass that names the file or value at fault.
The CLI turns these into one line on stderr and exit code 2; anything else is a bug and keeps its
traceback.
"""

from __future__ import annotations

from pathlib import Path


class LmpathError(Exception):
    """Base class of every error lmpath raises on purpose.

    Parameters
    ----------
    message
        What went wrong, in words a user can act on.
    path
        The file at fault, if any; it is prefixed to the message.
    """

    stage = "lmpath"

    def __init__(self, message: str, *, path: str | Path | None = None) -> None:
        self.message = message
        self.path = None if path is None else Path(path)
        super().__init__(f"{self.path}: {message}" if self.path is not None else message)


class ConfigError(LmpathError):
    """Bad parameters: a TOML file, a CLI option or a library argument."""

    stage = "config"


class OutputError(LmpathError):
    """An output location that cannot be written (checked before any work is done)."""

    stage = "outputs"


class PlanFileError(LmpathError):
    """A QGroundControl ``.plan`` file that cannot be read or does not describe a searchable area."""

    stage = "mission"


class GeometryError(LmpathError):
    """Geometry that cannot be planned on (empty area, launch outside the fence, ...)."""

    stage = "geometry"


class ImageryError(LmpathError):
    """Imagery that cannot be fetched, read or stitched."""

    stage = "imagery"


class TileFetchError(ImageryError):
    """Tiles missing after retries, or a tile server that refuses the request."""


class LabelError(LmpathError):
    """The label stage failed (LLM backend error, invalid answer, bad override)."""

    stage = "labels"


class SegmentationError(LmpathError):
    """The segmenter or prior fusion failed."""

    stage = "prior"


class ContextError(LmpathError):
    """Map context that cannot be read or fetched (bad map file, Overpass failure, unknown label)."""

    stage = "context"


class PlanningError(LmpathError):
    """A planner could not produce a route (infeasible budget, unreachable waypoint, ...)."""

    stage = "planning"


class ResourceLimitError(PlanningError):
    """A problem whose estimated memory exceeds the limit; refused before the work starts."""


class SimulationError(LmpathError):
    """Bad simulation input (no targets, targets outside the raster, ...)."""

    stage = "simulation"


class ExportError(LmpathError):
    """A mission that cannot be written in the asked format (unknown format or drone, limits)."""

    stage = "export"


class MissingDependencyError(LmpathError):
    """An optional dependency is not installed; the message gives the exact install command."""

    stage = "dependencies"

    def __init__(self, package: str, extra: str) -> None:
        super().__init__(
            f"this feature needs the optional package {package!r}: pip install 'lmpath[{extra}]'"
        )
        self.package = package
        self.extra = extra


def require(module: str, *, package: str | None = None, extra: str) -> object:
    """Import an optional module or raise :class:`MissingDependencyError` with the install command."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(package or module, extra) from exc
