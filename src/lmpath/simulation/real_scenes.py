"""Real overhead scenes with annotated targets (``../shared/data/scenes``), read for scoring priors.

Each scene folder holds ``image.tif``, ``image_context.tif`` (every target erased), ``targets.geojson``,
``plan.plan`` and ``scene.json`` (see the folder's README). :func:`load_scene` reads one into a
:class:`RealScene`: both images on their own grid, the targets as pixel (row, col) and the searchable
area (the plan's fence, the image inset by ``fence.inset_m``) as a pixel mask.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lmpath.errors import SimulationError
from lmpath.raster_io import read_geotiff
from lmpath.types import GeoRaster

#: The two protocols: which image the prior is built from.
PROTOCOL_IMAGES = {"context": "image_context.tif", "visible": "image.tif"}


@dataclass(frozen=True, eq=False)
class RealScene:
    """One real scene: images, targets and the searchable area, all on the image grid.

    Attributes
    ----------
    name, word
        Folder name and target word (e.g. ``"car"``).
    folder
        The scene folder (``plan.plan`` and ``targets.geojson`` live there).
    gsd_m
        Ground metres per pixel.
    images
        ``{"context": ..., "visible": ...}`` RGB uint8 rasters.
    targets_xy
        (n, 2) float64 target centres in the images' CRS.
    targets_rc
        (n, 2) int64 (row, col) of the centre pixel of each target of the word's classes
        (other labelled objects, e.g. harbours, are left out).
    mask
        (H, W) bool, the pixels inside the fence.
    fence_area_m2
        Area of the fence.
    target_length_m
        Median long side of the targets' boxes.
    """

    name: str
    word: str
    folder: Path
    gsd_m: float
    images: dict[str, GeoRaster]
    targets_xy: np.ndarray
    targets_rc: np.ndarray
    mask: np.ndarray
    fence_area_m2: float
    target_length_m: float

    @property
    def plan(self) -> Path:
        """The scene's ``.plan`` file."""
        return self.folder / "plan.plan"

    @property
    def targets_geojson(self) -> Path:
        """The targets as WGS84 points."""
        return self.folder / "targets.geojson"


def scene_names(root: str | Path) -> list[str]:
    """Scene folders under ``root`` (those with a ``scene.json``), sorted."""
    return sorted(p.parent.name for p in Path(root).glob("*/scene.json"))


def load_scene(folder: str | Path) -> RealScene:
    """Read one scene folder.

    Raises
    ------
    SimulationError
        A file is missing or ``scene.json`` lacks a field.
    """
    root = Path(folder)
    try:
        meta = json.loads((root / "scene.json").read_text(encoding="utf-8"))
        doc = json.loads((root / "targets.geojson").read_text(encoding="utf-8"))
        word, classes = next(iter(meta["target_words"].items()))
        gsd = float(meta["gsd_m"])
        inset = float(meta["fence"]["inset_m"])
        fence_area = float(meta["fence"]["area_m2"])
        props = [f["properties"] for f in doc["features"] if f["properties"]["class"] in classes]
        rc = [[float(p["px_y"]), float(p["px_x"])] for p in props]
        sides = [max(float(p.get("width_m", 0)), float(p.get("length_m", 0))) for p in props]
    except OSError as exc:
        raise SimulationError(f"cannot read scene: {exc.strerror}", path=root) from None
    except (KeyError, TypeError, ValueError, StopIteration) as exc:
        raise SimulationError(
            f"malformed scene.json or targets.geojson: {exc!r}", path=root
        ) from None
    images = {k: read_geotiff(root / v) for k, v in PROTOCOL_IMAGES.items()}
    h, w = images["visible"].height, images["visible"].width
    rows = (np.arange(h) + 0.5) * gsd
    cols = (np.arange(w) + 0.5) * gsd
    mask = ((rows >= inset) & (rows <= h * gsd - inset))[:, None] & (
        (cols >= inset) & (cols <= w * gsd - inset)
    )[None, :]
    rc_f = np.asarray(rc, dtype=np.float64).reshape(-1, 2)
    if len(rc_f) == 0:
        raise SimulationError(f"no target of the word {word!r} in targets.geojson", path=root)
    t = images["visible"].transform
    col, row = rc_f[:, 1], rc_f[:, 0]
    xy = np.column_stack([t.c + t.a * col + t.b * row, t.f + t.d * col + t.e * row])
    targets = np.floor(rc_f).astype(np.int64)
    length = float(np.median(sides))
    return RealScene(meta["name"], word, root, gsd, images, xy, targets, mask, fence_area, length)
