"""Writing a prior to disk: heatmap and per-label GeoTIFFs, and an overlay PNG (matplotlib, Agg)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from lmpath.atomic import atomic_path
from lmpath.errors import SegmentationError
from lmpath.prior.build import Prior
from lmpath.raster_io import write_geotiff
from lmpath.types import GeoRaster


def label_filename(label: str) -> str:
    """A safe file stem for a label.

    >>> label_filename("Parking lot / car park")
    'parking_lot_car_park'
    """
    stem = re.sub(r"[^a-z0-9]+", "_", label.lower()).strip("_")
    return stem or "label"


def write_overlay(path: Path, heatmap: GeoRaster, image: GeoRaster | None = None) -> Path:
    """A PNG of the heatmap, over the image when given, with a colour bar."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    h = np.ma.masked_where(heatmap.data <= 0, heatmap.data)
    aspect = heatmap.height / max(heatmap.width, 1)
    fig = Figure(figsize=(8, max(2.0, 8 * aspect)), dpi=100)
    ax = fig.add_subplot()
    if image is not None:
        if image.data.shape[:2] != heatmap.data.shape:
            raise SegmentationError("overlay image and heatmap differ in size")
        ax.imshow(image.data)
    im = ax.imshow(h, cmap="inferno", alpha=0.55 if image is not None else 1.0)
    fig.colorbar(im, ax=ax, label="probability per pixel")
    ax.set_axis_off()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", bbox_inches="tight")
    return path


def write_prior(
    prior: Prior,
    heatmap_path: Path,
    *,
    per_label_dir: Path | None = None,
    overlay_png: Path | None = None,
    image: GeoRaster | None = None,
) -> list[Path]:
    """Write the heatmap GeoTIFF (float32), optionally per-label mask GeoTIFFs and an overlay PNG.

    Every file is written atomically; returns the paths written, heatmap first.
    """
    paths = [write_geotiff(Path(heatmap_path), prior.heatmap, nodata=0.0)]
    if per_label_dir is not None:
        seen: set[str] = set()
        for label, raster in prior.per_label.items():
            stem = label_filename(label)
            while stem in seen:
                stem += "_"
            seen.add(stem)
            paths.append(write_geotiff(Path(per_label_dir) / f"{stem}.tif", raster))
    if overlay_png is not None:
        paths.append(write_overlay(Path(overlay_png), prior.heatmap, image))
    return paths
