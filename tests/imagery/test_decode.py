from __future__ import annotations

import numpy as np
import pytest

from lmpath.imagery.decode import BadTile, check_complete, decode_any, decode_tile

from .conftest import encode, tile_pixels, tile_png


@pytest.mark.parametrize("driver", ["PNG", "JPEG", "WEBP"])
def test_decodes_common_formats(driver: str) -> None:
    rgb = tile_pixels(5, 3, 7)
    got, valid = decode_tile(encode(rgb, driver), 256)
    assert got.shape == (256, 256, 3) and got.dtype == np.uint8 and valid.all()
    if driver == "PNG":
        np.testing.assert_array_equal(got, rgb)
    else:  # lossy formats come back close, not equal
        assert np.abs(got.astype(int) - rgb.astype(int)).mean() < 10


def test_alpha_zero_is_invalid() -> None:
    rgba = np.full((256, 256, 4), 100, np.uint8)
    rgba[:, :128, 3] = 0
    _, valid = decode_tile(encode(rgba), 256)
    assert not valid[:, :128].any() and valid[:, 128:].all()


def test_grey_png_becomes_rgb() -> None:
    grey = np.full((256, 256, 1), 77, np.uint8)
    rgb, valid = decode_tile(encode(grey), 256)
    assert (rgb == 77).all() and valid.all()


@pytest.mark.parametrize(
    ("body", "match"),
    [
        (b"<html>quota exceeded</html>", "not a PNG"),
        (b"", "not a PNG"),
        (tile_png(1, 0, 0)[:500], "truncated PNG"),
        (encode(tile_pixels(1, 0, 0), "JPEG")[:300], "truncated JPEG"),
        (encode(tile_pixels(1, 0, 0), "WEBP")[:300], "truncated WebP"),
    ],
)
def test_bad_bodies(body: bytes, match: str) -> None:
    with pytest.raises(BadTile, match=match):
        check_complete(body)
    with pytest.raises(BadTile, match=match):
        decode_tile(body, 256)


def test_wrong_size_and_corrupt_body() -> None:
    with pytest.raises(BadTile, match="512x512 px, expected 256x256"):
        decode_tile(tile_png(1, 0, 0, 512), 256)
    assert decode_any(tile_png(1, 0, 0, 512))[0].shape == (512, 512, 3)
    png = bytearray(tile_png(1, 0, 0))
    png[60:400] = b"\x00" * 340  # complete file, garbage inside
    with pytest.raises(BadTile, match="does not decode"):
        decode_tile(bytes(png), 256)
