from __future__ import annotations

import dataclasses
import logging
from pathlib import Path

import httpx
import mercantile
import numpy as np
import pytest
import rasterio

from lmpath.errors import ConfigError, TileFetchError
from lmpath.geo.frame import LocalFrame
from lmpath.imagery import Imagery, load_imagery, reproject_raster, write_mosaic
from lmpath.imagery.cache import CACHE_FILE
from lmpath.imagery.mercator import ORIGIN_M, PixelGrid, lonlat_to_mercator
from lmpath.params import ImageryParams
from lmpath.raster_io import read_geotiff

from .conftest import PATTERN_MOD, TileServer

BOX = (13.4000, 52.5000, 13.4030, 52.5020)  # about 200 m x 220 m in Berlin
FAST = ImageryParams(gsd_m=2.0, margin_m=10.0, retries=1, backoff_s=0.0, timeout_s=2.0)


def _global_offsets(img: Imagery) -> tuple[int, int]:
    """(col0, row0) of the image's top-left pixel in the global pixel grid of its zoom."""
    t = img.raster.transform
    return round((t.c + ORIGIN_M) / t.a), round((ORIGIN_M - t.f) / -t.e)


def _assert_pattern(img: Imagery) -> None:
    col0, row0 = _global_offsets(img)
    h, w = img.raster.data.shape[:2]
    d = img.raster.data
    np.testing.assert_array_equal(d[0, :, 0], (col0 + np.arange(w)) % PATTERN_MOD)
    np.testing.assert_array_equal(d[:, 0, 1], (row0 + np.arange(h)) % PATTERN_MOD)
    assert (d[..., 2] == 200 + (img.zoom or 0)).all()


def test_mosaic_is_cropped_and_exactly_georeferenced(
    tile_server: TileServer, http_client: httpx.Client
) -> None:
    img = load_imagery(tile_server.template, BOX, FAST, client=http_client)
    assert img.zoom == 16 and img.raster.crs == "EPSG:3857" and img.missing_fraction == 0.0
    assert img.raster.valid is None and img.source == tile_server.template
    _assert_pattern(img)
    grid = PixelGrid.for_bounds(BOX, 16)
    # The crop holds the box plus the margin and not much more.
    assert img.raster.width > grid.width and img.raster.width < grid.width + 2 * 10 / 1.4 + 4
    assert sum(tile_server.hits.values()) == len(tile_server.hits) <= 4


def test_known_point_lands_on_its_pixel(tile_server: TileServer, http_client: httpx.Client) -> None:
    lon, lat = 13.40123, 52.50077
    params = dataclasses.replace(FAST, gsd_m=0.3)
    img = load_imagery(tile_server.template, BOX, params, client=http_client)
    z = img.zoom
    assert z == 19
    # Independent answer from mercantile: the global pixel holding (lon, lat).
    tile = mercantile.tile(lon, lat, z)
    b = mercantile.xy_bounds(tile)
    x, y = mercantile.xy(lon, lat)
    gcol = tile.x * 256 + int((x - b.left) / (b.right - b.left) * 256)
    grow = tile.y * 256 + int((b.top - y) / (b.top - b.bottom) * 256)
    rows, cols = img.raster.xy_to_rowcol(np.array([lonlat_to_mercator(lon, lat)]))
    px = img.raster.data[rows[0], cols[0]]
    assert abs(int(px[0]) - gcol % PATTERN_MOD) <= 1 and abs(int(px[1]) - grow % PATTERN_MOD) <= 1
    # ... and after warping into the local UTM frame.
    frame = LocalFrame.for_lonlat(lon, lat)
    utm = reproject_raster(img.raster, frame.crs)
    r, c = utm.xy_to_rowcol(frame.to_local([[lon, lat]]))
    q = utm.data[r[0], c[0]]
    assert abs(int(q[0]) - gcol % PATTERN_MOD) <= 1 and abs(int(q[1]) - grow % PATTERN_MOD) <= 1


def test_retina_tiles(tile_server: TileServer, http_client: httpx.Client) -> None:
    tile_server.size = 512
    img = load_imagery(
        tile_server.template.replace(".png", "@2x.png"), BOX, FAST, client=http_client
    )
    assert img.zoom == 15  # 512 px tiles at zoom 15 have zoom 16's pixel size
    t = img.raster.transform
    assert t.a == pytest.approx(2 * ORIGIN_M / (512 << 15))
    col0, row0 = round((t.c + ORIGIN_M) / t.a), round((ORIGIN_M - t.f) / -t.e)
    # The 512 px pattern restarts its count at each tile's 512 px origin, as 256 px tiles do.
    assert (
        img.raster.data[0, 0, 0] == col0 % PATTERN_MOD
        and img.raster.data[0, 0, 1] == row0 % PATTERN_MOD
    )


def test_missing_tile_stops_then_resumes_from_cache(
    tile_server: TileServer, http_client: httpx.Client, tmp_path: Path
) -> None:
    params = dataclasses.replace(FAST, cache_dir=str(tmp_path / "cache"))
    n = PixelGrid.for_bounds(BOX, 16).n_tiles
    img0 = load_imagery(tile_server.template, BOX, params, client=http_client)
    n = len(tile_server.hits)
    first = next(iter(tile_server.hits))
    # A fresh cache, and one tile that keeps failing.
    params = dataclasses.replace(params, cache_dir=str(tmp_path / "cache2"))
    tile_server.hits.clear()
    tile_server.faults[first] = ["always:500"]
    with pytest.raises(TileFetchError, match=rf"1 of {n} tiles .* HTTP 500.*--allow-missing"):
        load_imagery(tile_server.template, BOX, params, client=http_client)
    assert tile_server.hits[first] == 2  # first try and one retry
    # The next run asks only for the tile it lacks.
    tile_server.faults.clear()
    tile_server.hits.clear()
    img = load_imagery(tile_server.template, BOX, params, client=http_client)
    assert dict(tile_server.hits) == {first: 1}
    np.testing.assert_array_equal(img.raster.data, img0.raster.data)


def test_allow_missing_fills_nodata(tile_server: TileServer, http_client: httpx.Client) -> None:
    params = dataclasses.replace(FAST, allow_missing=True, gsd_m=0.6)
    complete = load_imagery(tile_server.template, BOX, params, client=http_client)
    assert complete.missing_fraction == 0 and len(tile_server.hits) > 1
    first = next(iter(tile_server.hits))
    tile_server.faults[first] = ["always:404"]
    img = load_imagery(tile_server.template, BOX, params, client=http_client)
    assert img.raster.valid is not None and 0 < img.missing_fraction < 1
    assert img.missing_fraction == pytest.approx(1 - img.raster.valid.mean())
    assert (img.raster.data[~img.raster.valid] == 0).all()
    np.testing.assert_array_equal(
        img.raster.data[img.raster.valid], complete.raster.data[img.raster.valid]
    )


def test_offline_uses_the_cache_alone(
    tile_server: TileServer, http_client: httpx.Client, tmp_path: Path
) -> None:
    params = dataclasses.replace(FAST, cache_dir=str(tmp_path))
    online = load_imagery(tile_server.template, BOX, params, client=http_client)
    before = tile_server.requests()

    def refuse(request: httpx.Request) -> httpx.Response:
        raise AssertionError("offline runs must not touch the network")

    offline_params = dataclasses.replace(params, offline=True)
    with httpx.Client(transport=httpx.MockTransport(refuse)) as no_net:
        img = load_imagery(tile_server.template, BOX, offline_params, client=no_net)
    np.testing.assert_array_equal(img.raster.data, online.raster.data)
    assert tile_server.requests() == before
    empty = dataclasses.replace(offline_params, cache_dir=str(tmp_path / "empty"))
    with pytest.raises(TileFetchError, match=r"offline: (\d+) of \1 tiles .* not in the cache"):
        load_imagery(tile_server.template, BOX, empty)


def test_tile_budget_error_says_how_many(tile_server: TileServer) -> None:
    params = dataclasses.replace(FAST, gsd_m=0.3, max_tiles=5)
    with pytest.raises(ConfigError, match=r"needs (\d+) tiles at zoom 19 .* --max-tiles \1"):
        load_imagery(tile_server.template, BOX, params)
    assert tile_server.requests() == 0  # refused before any download


def _fake_esri(request: httpx.Request) -> httpx.Response:
    from .conftest import tile_png

    z, y, x = (int(v) for v in request.url.path.rsplit("/", 3)[-3:])
    return httpx.Response(200, content=tile_png(z, x, y), headers={"content-type": "image/jpeg"})


def test_zoom_given_and_capped(tile_server: TileServer, caplog: pytest.LogCaptureFixture) -> None:
    img = load_imagery(tile_server.template, BOX, dataclasses.replace(FAST, zoom=14, gsd_m=None))
    assert img.zoom == 14
    with httpx.Client(transport=httpx.MockTransport(_fake_esri)) as client:
        fine = load_imagery("esri", BOX, dataclasses.replace(FAST, gsd_m=0.01), client=client)
        assert fine.zoom == 20 and "no deeper than zoom 20" in caplog.text
        deep = load_imagery("esri", BOX, dataclasses.replace(FAST, zoom=21), client=client)
        assert deep.zoom == 21 and "deeper than esri usually serves" in caplog.text


def test_token_reaches_no_cache_log_output_or_result(
    tile_server: TileServer,
    http_client: httpx.Client,
    tmp_path: Path,
    caplog: pytest.LogCaptureFixture,
) -> None:
    secret = "pk.eyTOPSECRET"
    template = tile_server.template + "?access_token={token}"
    params = dataclasses.replace(FAST, cache_dir=str(tmp_path / "c"), allow_missing=True)
    caplog.set_level(logging.DEBUG)
    img = load_imagery(template, BOX, params, client=http_client, token=secret)
    tile_server.faults[next(iter(tile_server.hits))] = ["always:500"]
    out = tmp_path / "out.tif"
    summary = write_mosaic(
        template,
        BOX,
        dataclasses.replace(params, cache_dir=str(tmp_path / "d")),
        out,
        client=http_client,
        token=secret,
    )
    assert tile_server.queries[0]["access_token"] == [secret]
    assert secret not in img.source and secret not in summary.source
    assert secret not in caplog.text and "access_token=***" in caplog.text
    for f in [*(tmp_path / "c").iterdir(), *(tmp_path / "d").iterdir(), out]:
        assert secret.encode() not in f.read_bytes(), f


def test_write_mosaic_equals_load_imagery(
    tile_server: TileServer, http_client: httpx.Client, tmp_path: Path
) -> None:
    params = dataclasses.replace(FAST, gsd_m=0.6, allow_missing=True)
    grid = PixelGrid.for_bounds(BOX, 18)
    tile_server.faults[(18, grid.tile_cols[1], grid.tile_rows[1])] = ["always:500"]
    img = load_imagery(tile_server.template, BOX, params, client=http_client)
    summary = write_mosaic(
        tile_server.template, BOX, params, tmp_path / "m.tif", client=http_client
    )
    back = read_geotiff(summary.path)
    assert back.crs == "EPSG:3857" and back.transform == img.raster.transform
    np.testing.assert_array_equal(back.data, img.raster.data)
    assert back.valid is not None and img.raster.valid is not None
    np.testing.assert_array_equal(back.valid, img.raster.valid)
    assert summary.missing_tiles == 1 and summary.zoom == 18
    assert summary.missing_fraction == pytest.approx(img.missing_fraction)
    assert (summary.width, summary.height) == (img.raster.width, img.raster.height)
    with rasterio.open(summary.path) as ds:
        assert ds.profile["tiled"] and ds.dtypes == ("uint8",) * 3


def test_attribution_is_recorded(tmp_path: Path) -> None:
    with httpx.Client(transport=httpx.MockTransport(_fake_esri)) as client:
        img = load_imagery("esri", BOX, FAST, client=client)
        s = write_mosaic("esri", BOX, FAST, tmp_path / "e.tif", client=client)
    assert img.attribution is not None and "Esri" in img.attribution and img.source == "esri"
    with rasterio.open(s.path) as ds:
        assert ds.tags()["ATTRIBUTION"] == img.attribution
    _assert_pattern(img)


def test_progress_reports_tiles_and_cache_hits(
    tile_server: TileServer, http_client: httpx.Client, tmp_path: Path
) -> None:
    events: list[tuple[str, object]] = []

    class Bar:
        def __init__(self, total: int | None, desc: str) -> None:
            events.append(("open", (desc, total)))

        def update(self, n: int = 1) -> None:
            events.append(("update", n))

        def set_postfix_str(self, s: str) -> None:
            events.append(("postfix", s))

        def close(self) -> None:
            events.append(("close", None))

    params = dataclasses.replace(FAST, cache_dir=str(tmp_path))
    load_imagery(tile_server.template, BOX, params, client=http_client)
    load_imagery(tile_server.template, BOX, params, client=http_client, progress=Bar)
    n = len(tile_server.hits)
    assert ("open", ("tiles", n)) in events
    postfixes = [e[1] for e in events if e[0] == "postfix"]
    assert postfixes and f"{n} cached" in str(postfixes[-1])
    assert sum(int(e[1]) for e in events if e[0] == "update") == 2 * n  # tiles, then mosaic
    assert (tmp_path / CACHE_FILE).is_file()


def test_interrupted_run_resumes_with_what_it_lacks(
    tile_server: TileServer, http_client: httpx.Client, tmp_path: Path
) -> None:
    class Interrupt:
        """A progress bar whose user presses Ctrl-C after three tiles."""

        def __init__(self, total: int | None, desc: str) -> None:
            self.done = 0

        def update(self, n: int = 1) -> None:
            self.done += n
            if self.done >= 3:
                raise KeyboardInterrupt

        def set_postfix_str(self, s: str) -> None:
            pass

        def close(self) -> None:
            pass

    params = dataclasses.replace(FAST, gsd_m=0.6, cache_dir=str(tmp_path), concurrency=1)
    with pytest.raises(KeyboardInterrupt):
        load_imagery(tile_server.template, BOX, params, client=http_client, progress=Interrupt)
    kept = set(tile_server.hits)
    assert 3 <= len(kept) <= 3 + 2  # three stored, at most two more in flight
    tile_server.hits.clear()
    img = load_imagery(tile_server.template, BOX, params, client=http_client)
    assert img.missing_fraction == 0
    assert len(set(tile_server.hits) & kept) <= 2  # at most the requests in flight at Ctrl-C
    assert sum(tile_server.hits.values()) == len(tile_server.hits)
