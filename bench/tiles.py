"""Tile Composer benchmark (issue 4): concurrent vs sequential fetching, and mosaic peak memory.

1. A loopback tile server adds 50 ms of latency to every tile; 1,000 tiles are fetched with one
   request at a time (the baseline) and with a bounded thread pool, in the same run.
2. A 100 x 100 = 10,000-tile mosaic is stitched from a pre-filled cache (offline) in a child
   process: window by window into a GeoTIFF (``write_mosaic``) and, as the baseline, into memory
   (``load_imagery``). Peak RSS is compared with the final image's size (H x W x 3 bytes).

Run from the repository root: ``.venv/bin/python bench/tiles.py`` (``--quick`` for a smoke run).
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # the loopback server lives with the tests

from tests.imagery.conftest import (  # noqa: E402
    TileServer,
    encode,
    serve_tiles,
    tile_pixels,
    tile_png,
)

from lmpath.imagery.cache import MemoryTileStore, SqliteTileCache  # noqa: E402
from lmpath.imagery.fetch_http import TileFetcher, fetch_tiles  # noqa: E402
from lmpath.imagery.mercator import Tile, lonlat_to_tile, mercator_to_lonlat, tile_bounds  # noqa: E402
from lmpath.imagery.providers import provider_for  # noqa: E402

OFFLINE_TEMPLATE = "http://127.0.0.1:9/{z}/{x}/{y}.jpg"  # never contacted: offline runs


def bench_fetch(n_tiles: int, latency_s: float, pools: list[int]) -> list[dict[str, float]]:
    """Seconds to fetch ``n_tiles`` sequentially and with each pool size."""
    side = int(n_tiles**0.5) + 1
    origin = lonlat_to_tile(13.4, 52.5, 17)
    tiles = [Tile(17, origin.x + i % side, origin.y + i // side) for i in range(n_tiles)]
    for t in tiles:  # the server encodes each tile once; do it now, outside the timings
        tile_png(*t)
    rows = []
    with serve_tiles(TileServer(latency_s=latency_s)) as server:
        provider = provider_for(server.template)
        limits = httpx.Limits(max_connections=max(pools), max_keepalive_connections=max(pools))
        with httpx.Client(limits=limits) as client:
            fetch_tiles(tiles[:4], MemoryTileStore(), provider, TileFetcher(provider, client))
            server.max_in_flight = 0
            for pool in [1, *pools]:
                fetcher = TileFetcher(provider, client, retries=0)
                t0 = time.perf_counter()
                report = fetch_tiles(tiles, MemoryTileStore(), provider, fetcher, concurrency=pool)
                dt = time.perf_counter() - t0
                assert report.fetched == n_tiles, report.missing
                rows.append({"pool": pool, "seconds": dt, "in_flight": server.max_in_flight})
                server.max_in_flight = 0
    return rows


def _mosaic_bounds(side: int) -> tuple[float, float, float, float]:
    t0 = lonlat_to_tile(13.30, 52.55, 16)
    minx, _, _, maxy = tile_bounds(t0)
    _, miny, maxx, _ = tile_bounds(Tile(16, t0.x + side - 1, t0.y + side - 1))
    lon0, lat1 = mercator_to_lonlat(minx, maxy)
    lon1, lat0 = mercator_to_lonlat(maxx, miny)
    e = 1e-7  # a centimetre inside, so no neighbouring tile is touched
    return lon0 + e, lat0 + e, lon1 - e, lat1 - e


def fill_cache(folder: Path, side: int) -> int:
    """Cache every tile of the side x side mosaic (16 distinct JPEGs, cycled); bytes stored."""
    provider = provider_for(OFFLINE_TEMPLATE)
    bodies = [encode(tile_pixels(16, k, k), "JPEG") for k in range(16)]
    t0 = lonlat_to_tile(13.30, 52.55, 16)
    cache = SqliteTileCache(folder)
    total = 0
    for j in range(side):
        for i in range(side):
            body = bodies[(i + 3 * j) % 16]
            cache.put(provider.id, Tile(16, t0.x + i, t0.y + j), body)
            total += len(body)
    cache.close()
    return total


def child(mode: str, cache: str, out: str, side: int) -> None:
    """Stitch the mosaic offline and print peak memory as JSON (runs in its own process)."""
    import tracemalloc

    from lmpath.imagery import load_imagery, write_mosaic
    from lmpath.params import ImageryParams

    params = ImageryParams(
        gsd_m=None, zoom=16, margin_m=0.0, cache_dir=cache, offline=True, max_tiles=side * side
    )
    base_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    tracemalloc.start()
    t0 = time.perf_counter()
    if mode == "geotiff":
        s = write_mosaic(OFFLINE_TEMPLATE, _mosaic_bounds(side), params, out)
        w, h, n = s.width, s.height, s.n_tiles
    else:
        img = load_imagery(OFFLINE_TEMPLATE, _mosaic_bounds(side), params)
        w, h, n = img.raster.width, img.raster.height, side * side
    dt = time.perf_counter() - t0
    _, py_peak = tracemalloc.get_traced_memory()
    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(
        json.dumps(
            {
                "mode": mode,
                "tiles": n,
                "width": w,
                "height": h,
                "seconds": dt,
                "rss_before_mib": base_kib / 1024,
                "rss_peak_mib": peak_kib / 1024,
                "tracemalloc_peak_mib": py_peak / 2**20,
                "file_mib": Path(out).stat().st_size / 2**20 if mode == "geotiff" else 0.0,
            }
        )
    )


def bench_memory(side: int) -> list[dict[str, float]]:
    """Run both mosaic modes in child processes; their JSON results."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        stored = fill_cache(Path(tmp) / "cache", side)
        print(f"cache filled: {side * side} tiles, {stored / 2**20:.1f} MiB", flush=True)
        for mode in ("geotiff", "memory"):
            cmd = [sys.executable, __file__, "--child", mode, str(Path(tmp) / "cache")]
            cmd += [str(Path(tmp) / "m.tif"), str(side)]
            done = subprocess.run(cmd, capture_output=True, text=True, check=False)
            if done.returncode != 0:
                raise SystemExit(f"child {mode} failed:\n{done.stderr}")
            rows.append(json.loads(done.stdout.strip().splitlines()[-1]))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tiles", type=int, default=1000)
    ap.add_argument("--latency", type=float, default=0.05)
    ap.add_argument("--pools", type=int, nargs="+", default=[8, 16, 32])
    ap.add_argument("--side", type=int, default=100, help="mosaic side in tiles (100: 10,000)")
    ap.add_argument("--quick", action="store_true", help="200 tiles, 20 x 20 mosaic")
    ap.add_argument(
        "--child", nargs=4, metavar=("MODE", "CACHE", "OUT", "SIDE"), help=argparse.SUPPRESS
    )
    a = ap.parse_args()
    if a.child:
        child(a.child[0], a.child[1], a.child[2], int(a.child[3]))
        return
    if a.quick:
        a.tiles, a.side = 200, 20
    print(f"# fetch: {a.tiles} tiles, {a.latency * 1000:.0f} ms latency per tile, loopback")
    rows = bench_fetch(a.tiles, a.latency, a.pools)
    seq = rows[0]["seconds"]
    print(f"{'mode':<22}{'seconds':>9}{'tiles/s':>9}{'speed-up':>10}{'max in flight':>15}")
    for r in rows:
        mode = "sequential" if r["pool"] == 1 else f"pool of {r['pool']} threads"
        print(
            f"{mode:<22}{r['seconds']:>9.2f}{a.tiles / r['seconds']:>9.0f}"
            f"{seq / r['seconds']:>9.1f}x{int(r['in_flight']):>15}"
        )
    print(
        f"\n# mosaic: {a.side} x {a.side} tiles of 256 px from the cache (offline), child processes"
    )
    mem = bench_memory(a.side)
    print(
        f"{'mode':<10}{'tiles':>7}{'image MiB':>11}{'peak RSS':>10}{'peak/image':>12}"
        f"{'RSS growth':>12}{'growth/image':>14}{'py peak':>9}{'file MiB':>10}{'seconds':>9}"
    )
    for r in mem:
        image = r["width"] * r["height"] * 3 / 2**20
        peak = r["rss_peak_mib"]
        growth = peak - r["rss_before_mib"]
        print(
            f"{r['mode']:<10}{r['tiles']:>7}{image:>11.0f}{peak:>10.0f}{peak / image:>11.2f}x"
            f"{growth:>12.0f}{growth / image:>13.2f}x{r['tracemalloc_peak_mib']:>9.0f}"
            f"{r['file_mib']:>10.1f}{r['seconds']:>9.1f}"
        )


if __name__ == "__main__":
    main()
