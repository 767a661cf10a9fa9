from __future__ import annotations

import dataclasses
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from lmpath.errors import ConfigError, ImageryError, TileFetchError
from lmpath.imagery import load_imagery, write_mosaic
from lmpath.imagery.local_tiles import FolderTiles, MBTilesReader
from lmpath.imagery.mercator import PixelGrid, Tile, pad_bounds_lonlat, tms_y
from lmpath.params import ImageryParams
from lmpath.raster_io import read_geotiff

from .conftest import PATTERN_MOD, tile_png

BOX = (13.4000, 52.5000, 13.4030, 52.5020)
PARAMS = ImageryParams(gsd_m=0.6, margin_m=10.0)  # zoom 18: 2 x 2 tiles or so


PADDED = pad_bounds_lonlat(BOX, PARAMS.margin_m)


def _tiles(zooms: tuple[int, ...] = (17, 18)) -> list[Tile]:
    return [t for z in zooms for t in PixelGrid.for_bounds(PADDED, z, 256).tiles()]


def _mbtiles(path: Path, tiles: list[Tile], size: int = 256) -> Path:
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE metadata (name TEXT, value TEXT)")
    db.execute("CREATE TABLE tiles (zoom_level INT, tile_column INT, tile_row INT, tile_data BLOB)")
    db.executemany(
        "INSERT INTO metadata VALUES (?, ?)",
        [("name", "test"), ("format", "png"), ("attribution", "© Test Survey")],
    )
    db.executemany(
        "INSERT INTO tiles VALUES (?, ?, ?, ?)",
        [(t.z, t.x, tms_y(t), tile_png(t.z, t.x, t.y, size)) for t in tiles],
    )
    db.commit()
    db.close()
    return path


def _folder(root: Path, tiles: list[Tile], *, tms: bool = False) -> Path:
    for t in tiles:
        y = tms_y(t) if tms else t.y
        f = root / str(t.z) / str(t.x) / f"{y}.png"
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_bytes(tile_png(*t))
    if tms:
        (root / "tilemapresource.xml").write_text("<TileMap/>")
    return root


def _check_pattern(data: np.ndarray, transform: object, z: int) -> None:
    from lmpath.imagery.mercator import ORIGIN_M

    col0 = round((transform.c + ORIGIN_M) / transform.a)  # type: ignore[attr-defined]
    row0 = round((ORIGIN_M - transform.f) / transform.a)  # type: ignore[attr-defined]
    np.testing.assert_array_equal(data[0, :, 0], (col0 + np.arange(data.shape[1])) % PATTERN_MOD)
    np.testing.assert_array_equal(data[:, 0, 1], (row0 + np.arange(data.shape[0])) % PATTERN_MOD)
    assert (data[..., 2] == 200 + z).all()


def test_mbtiles_source(tmp_path: Path) -> None:
    path = _mbtiles(tmp_path / "my tiles #1.mbtiles", _tiles())  # URI-unsafe name
    img = load_imagery(str(path), BOX, PARAMS)
    assert img.zoom == 18 and img.attribution == "© Test Survey" and img.source == str(path)
    assert img.missing_fraction == 0
    _check_pattern(img.raster.data, img.raster.transform, 18)
    # A finer ground resolution than the file holds falls back to its deepest level.
    assert load_imagery(str(path), BOX, dataclasses.replace(PARAMS, gsd_m=0.1)).zoom == 18


@pytest.mark.parametrize("tms", [False, True])
def test_folder_source(tmp_path: Path, tms: bool) -> None:
    root = _folder(tmp_path / "tiles", _tiles(), tms=tms)
    assert FolderTiles(root).tms == tms
    img = load_imagery(str(root), BOX, PARAMS)
    _check_pattern(img.raster.data, img.raster.transform, 18)
    out = write_mosaic(str(root), BOX, PARAMS, tmp_path / "o.tif")
    np.testing.assert_array_equal(read_geotiff(out.path).data, img.raster.data)


def test_512_px_tiles_are_detected(tmp_path: Path) -> None:
    tiles = PixelGrid.for_bounds(PADDED, 17, 512).tiles()
    path = _mbtiles(tmp_path / "r.mbtiles", tiles, size=512)
    img = load_imagery(str(path), BOX, PARAMS)
    assert img.zoom == 17 and img.raster.transform.a == pytest.approx(
        PixelGrid.for_bounds(BOX, 18).resolution
    )


def test_absent_tiles_and_levels(tmp_path: Path) -> None:
    tiles = _tiles((18,))
    path = _mbtiles(tmp_path / "part.mbtiles", tiles[1:])
    with pytest.raises(TileFetchError, match=rf"1 of {len(tiles)} tiles at zoom 18 are not in"):
        load_imagery(str(path), BOX, PARAMS)
    img = load_imagery(str(path), BOX, dataclasses.replace(PARAMS, allow_missing=True))
    assert 0 < img.missing_fraction < 1
    with pytest.raises(ConfigError, match=r"zoom 12 is not available .* \(it has 18\.\.18\)"):
        load_imagery(str(path), BOX, dataclasses.replace(PARAMS, zoom=12))


def test_bad_local_sets(tmp_path: Path) -> None:
    junk = tmp_path / "junk.mbtiles"
    junk.write_bytes(b"not sqlite at all" * 100)
    with pytest.raises(ImageryError, match="not a readable MBTiles"):
        MBTilesReader(junk)
    empty = tmp_path / "empty"
    (empty / "3").mkdir(parents=True)
    with pytest.raises(ImageryError, match="not a tile folder"):
        load_imagery(str(empty), BOX, PARAMS)
