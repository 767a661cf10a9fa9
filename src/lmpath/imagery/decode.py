"""Tile bytes to pixels (PNG, JPEG, WebP via GDAL in rasterio; no Pillow), with the checks that
catch truncated bodies, error pages served as images and tiles of the wrong size.
"""

from __future__ import annotations

import warnings

import numpy as np
import rasterio
from rasterio.enums import ColorInterp
from rasterio.errors import NotGeoreferencedWarning, RasterioError
from rasterio.io import DatasetReader, MemoryFile

from lmpath.imagery.local import expand_palette, to_rgb8

#: GDAL's ``vrt://`` connection strings take ``a_ullr`` from 3.7 on.
_VRT_GEOREF = tuple(int(p) for p in rasterio.__gdal_version__.split(".")[:2]) >= (3, 7)
_PNG = b"\x89PNG\r\n\x1a\n"
_PNG_END = b"IEND\xaeB`\x82"


class BadTile(Exception):
    """A tile body that is not a usable image; the message says why (and never holds a URL)."""


def image_kind(data: bytes) -> str | None:
    """``png``, ``jpeg`` or ``webp`` by magic bytes, else None.

    >>> image_kind(b"\\xff\\xd8\\xff\\xe0...")
    'jpeg'
    """
    if data.startswith(_PNG):
        return "png"
    if data.startswith(b"\xff\xd8\xff"):
        return "jpeg"
    if data[:4] == b"RIFF" and data[8:12] == b"WEBP":
        return "webp"
    return None


def check_complete(data: bytes) -> str:
    """Cheap structural check (any thread): the image kind, or :class:`BadTile` if truncated/not one.

    >>> check_complete(b"<html>rate limited</html>")
    Traceback (most recent call last):
    ...
    lmpath.imagery.decode.BadTile: not a PNG, JPEG or WebP image (starts with b'<html>rate l')
    """
    kind = image_kind(data)
    if kind is None:
        raise BadTile(f"not a PNG, JPEG or WebP image (starts with {data[:12]!r})")
    if kind == "png" and not data.rstrip(b"\0").endswith(_PNG_END):
        raise BadTile(f"truncated PNG ({len(data)} bytes, no IEND chunk)")
    if kind == "jpeg" and b"\xff\xd9" not in data[-64:]:
        raise BadTile(f"truncated JPEG ({len(data)} bytes, no end-of-image marker)")
    if kind == "webp" and int.from_bytes(data[4:8], "little") + 8 > len(data):
        raise BadTile(f"truncated WebP ({len(data)} bytes)")
    return kind


def decode_tile(data: bytes, tile_size: int) -> tuple[np.ndarray, np.ndarray]:
    """Decode one tile to ``(rgb (S, S, 3) uint8, valid (S, S) bool)``; alpha 0 is invalid.

    Thread-safe with GDAL >= 3.7 (the tile is opened through a ``vrt://`` view that gives it a
    dummy georeference, so rasterio has no warning to raise).

    Raises
    ------
    BadTile
        Not an image, truncated, undecodable, or not ``tile_size`` pixels square.
    """
    return decode_any(data, tile_size)


def decode_any(data: bytes, tile_size: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """:func:`decode_tile` of any size when ``tile_size`` is None."""
    check_complete(data)
    try:
        with MemoryFile(data) as mem, _open(mem) as ds:
            if tile_size is not None and (ds.width, ds.height) != (tile_size, tile_size):
                raise BadTile(
                    f"tile is {ds.width}x{ds.height} px, expected {tile_size}x{tile_size} "
                    "(set the tile size to match the server)"
                )
            bands = ds.read()
            interp = tuple(ds.colorinterp)
            cmap = ds.colormap(1) if interp and interp[0] == ColorInterp.palette else None
    except RasterioError as exc:
        raise BadTile(f"does not decode: {exc}") from None
    if cmap is not None:
        bands = expand_palette(bands[0], cmap)
        interp = (ColorInterp.red, ColorInterp.green, ColorInterp.blue, ColorInterp.alpha)
    return to_rgb8(bands, interp)


def _open(mem: MemoryFile) -> DatasetReader:
    if _VRT_GEOREF:
        return rasterio.open(f"vrt://{mem.name}?a_ullr=0,1,1,0")
    with warnings.catch_warnings():  # old GDAL: not thread-safe; decode in one thread only
        warnings.simplefilter("ignore", NotGeoreferencedWarning)
        return mem.open()
