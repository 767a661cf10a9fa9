"""What the imagery stage hands the pipeline: an RGB image of the fence and where it came from."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lmpath.types import GeoRaster


@dataclass(frozen=True, eq=False)
class Imagery:
    """An RGB uint8 image covering the fence plus a margin.

    Attributes
    ----------
    raster
        (H, W, 3) uint8 in the source's CRS (EPSG:3857 for tiles); ``valid`` marks nodata.
    attribution
        The provider's or file's attribution line, to be printed in outputs and the report.
    source
        What was read: a provider name, a URL template or a path. Never holds a token.
    zoom
        The tile zoom level, or None for a GeoTIFF.
    missing_fraction
        Fraction of the image's pixels that hold no data (missing tiles, outside the file).
    """

    raster: GeoRaster
    attribution: str | None
    source: str
    zoom: int | None
    missing_fraction: float

    def __post_init__(self) -> None:
        d = self.raster.data
        if d.ndim != 3 or d.shape[2] != 3 or d.dtype != np.uint8:
            raise ValueError(f"imagery must be (H, W, 3) uint8, got {d.shape} {d.dtype}")
        if not 0.0 <= self.missing_fraction <= 1.0:
            raise ValueError(f"missing_fraction must be in [0, 1], got {self.missing_fraction}")


def missing_fraction(valid: np.ndarray | None) -> float:
    """Fraction of False pixels in a validity mask (0 for None).

    >>> missing_fraction(np.array([[True, False], [True, True]]))
    0.25
    """
    return (
        0.0
        if valid is None or valid.size == 0
        else float(1.0 - np.count_nonzero(valid) / valid.size)
    )
