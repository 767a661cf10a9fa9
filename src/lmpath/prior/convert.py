"""Bring any raster to the RGB uint8 the segmenters take (panchromatic, 16-bit, 4-band)."""

from __future__ import annotations

import numpy as np

from lmpath.errors import ImageryError
from lmpath.types import GeoRaster


def as_rgb8(image: GeoRaster, *, percentiles: tuple[float, float] = (1.0, 99.0)) -> GeoRaster:
    """RGB uint8 (H, W, 3) from a 1-, 3- or 4-band raster of any numeric dtype.

    uint8 data is kept as it is; other dtypes are stretched linearly between the given percentiles of
    the valid pixels. A single band (panchromatic) is repeated into three equal bands: the offline
    segmenter recognises it as colourless. A fourth band (alpha or NIR) is dropped.

    Examples
    --------
    >>> from affine import Affine
    >>> pan = GeoRaster(np.arange(16, dtype=np.uint16).reshape(4, 4), Affine.identity(), "EPSG:32616")
    >>> rgb = as_rgb8(pan, percentiles=(0, 100))
    >>> rgb.data.shape, rgb.data.dtype.name, int(rgb.data[3, 3, 0])
    ((4, 4, 3), 'uint8', 255)
    """
    d = image.data
    if d.ndim == 3 and d.shape[2] not in (1, 3, 4):
        raise ImageryError(f"cannot make RGB from {d.shape[2]} bands (want 1, 3 or 4)")
    bands = d[..., None] if d.ndim == 2 else d
    bands = bands[..., :3] if bands.shape[2] >= 3 else np.repeat(bands[..., :1], 3, axis=2)
    if bands.dtype == np.uint8:
        return image.with_data(np.ascontiguousarray(bands))
    if not np.issubdtype(bands.dtype, np.number):
        raise ImageryError(f"cannot make RGB from dtype {bands.dtype}")
    valid = np.ones(d.shape[:2], bool) if image.valid is None else image.valid
    sample = bands[valid]
    if not sample.size:
        raise ImageryError("the raster holds no valid pixel")
    lo, hi = np.percentile(sample, percentiles)
    scale = 255.0 / max(float(hi - lo), 1e-12)
    out = np.empty(bands.shape, dtype=np.uint8)
    for c in range(3):  # band by band: no full-image float64 copy of all bands
        out[..., c] = np.clip((bands[..., c].astype(np.float32) - lo) * scale, 0, 255).astype(
            np.uint8
        )
    return image.with_data(out)
