from __future__ import annotations

import logging

import httpx
import pytest

from lmpath.errors import TileFetchError
from lmpath.imagery.cache import MemoryTileStore
from lmpath.imagery.fetch_http import (
    TileFailed,
    TileFetcher,
    TileGone,
    TileRefused,
    fetch_tiles,
    retry_after_s,
)
from lmpath.imagery.mercator import Tile
from lmpath.imagery.providers import provider_for

from .conftest import TileServer, tile_png

T = Tile(10, 500, 300)
KEY = (10, 500, 300)


def _fetcher(
    server: TileServer, client: httpx.Client, **kw: object
) -> tuple[TileFetcher, list[float]]:
    waits: list[float] = []
    opts: dict[str, object] = {
        "retries": 3,
        "backoff_s": 0.01,
        "timeout_s": 2.0,
        "sleep": waits.append,
    }
    opts.update(kw)
    return TileFetcher(provider_for(server.template), client, **opts), waits  # type: ignore[arg-type]


def test_plain_fetch_sends_user_agent(tile_server: TileServer, http_client: httpx.Client) -> None:
    f, waits = _fetcher(tile_server, http_client)
    assert f.fetch(T) == tile_png(*KEY)
    assert waits == [] and tile_server.hits[KEY] == 1
    (ua,) = tile_server.user_agents
    assert ua.startswith("lmpath/0.")


@pytest.mark.parametrize("fault", ["500", "truncate", "short", "html", "429:0"])
def test_transient_faults_are_retried(
    fault: str, tile_server: TileServer, http_client: httpx.Client
) -> None:
    tile_server.faults[KEY] = [fault, fault]
    f, waits = _fetcher(tile_server, http_client)
    assert f.fetch(T) == tile_png(*KEY)
    assert tile_server.hits[KEY] == 3 and len(waits) == 2
    assert 0.005 <= waits[0] <= 0.01 and 0.01 <= waits[1] <= 0.02  # exponential, jittered


def test_retry_after_is_honoured(tile_server: TileServer, http_client: httpx.Client) -> None:
    tile_server.faults[KEY] = ["429:2"]
    f, waits = _fetcher(tile_server, http_client)
    f.fetch(T)
    assert waits == [2.0]


def test_a_hang_past_the_timeout_is_retried(
    tile_server: TileServer, http_client: httpx.Client
) -> None:
    tile_server.faults[KEY] = ["hang:1.5"]
    f, waits = _fetcher(tile_server, http_client, timeout_s=0.2)
    assert f.fetch(T) == tile_png(*KEY)
    assert len(waits) == 1


def test_persistent_failure_reports_reason(
    tile_server: TileServer, http_client: httpx.Client
) -> None:
    tile_server.faults[KEY] = ["always:500"]
    f, waits = _fetcher(tile_server, http_client, retries=2)
    with pytest.raises(TileFailed, match=r"HTTP 500 \(after 3 attempts\)"):
        f.fetch(T)
    assert tile_server.hits[KEY] == 3 and len(waits) == 2


def test_404_is_not_retried_and_403_stops(
    tile_server: TileServer, http_client: httpx.Client
) -> None:
    tile_server.faults[KEY] = ["404"]
    f, waits = _fetcher(tile_server, http_client)
    with pytest.raises(TileGone):
        f.fetch(T)
    tile_server.faults[KEY] = ["403"]
    with pytest.raises(TileRefused, match="token"):
        f.fetch(T)
    assert waits == [] and tile_server.hits[KEY] == 2


def test_server_asking_for_a_long_wait_fails_fast(
    tile_server: TileServer, http_client: httpx.Client
) -> None:
    tile_server.faults[KEY] = ["429:3600"]
    f, _ = _fetcher(tile_server, http_client)
    with pytest.raises(TileFailed, match="asks to wait 3600 s"):
        f.fetch(T)


def test_jitter_is_seeded(tile_server: TileServer, http_client: httpx.Client) -> None:
    a, _ = _fetcher(tile_server, http_client, seed=5)
    b, _ = _fetcher(tile_server, http_client, seed=5)
    c, _ = _fetcher(tile_server, http_client, seed=6)
    seq = [a.backoff(i) for i in range(5)]
    assert seq == [b.backoff(i) for i in range(5)] and seq != [c.backoff(i) for i in range(5)]


def test_retry_after_parsing() -> None:
    assert retry_after_s(None) is None and retry_after_s("soon") is None
    assert retry_after_s("Wed, 21 Oct 2015 07:28:00 GMT", now=1445412490.0) == 0.0


def _tiles(n: int) -> list[Tile]:
    return [Tile(12, 100 + i % 8, 200 + i // 8) for i in range(n)]


def test_pool_is_bounded_and_stores_everything(
    tile_server: TileServer, http_client: httpx.Client
) -> None:
    tile_server.latency_s = 0.03
    f, _ = _fetcher(tile_server, http_client)
    store = MemoryTileStore()
    tiles = _tiles(24)
    report = fetch_tiles(tiles, store, f.provider, f, concurrency=4)
    assert report.fetched == 24 and not report.missing and report.bytes > 0
    assert 2 <= tile_server.max_in_flight <= 4
    assert all(store.get(f.provider.id, t) == tile_png(*t) for t in tiles)


def test_wrong_size_tile_is_retried_then_reported(
    tile_server: TileServer, http_client: httpx.Client
) -> None:
    tiles = _tiles(3)
    tile_server.faults[tuple(tiles[0])] = ["big"]  # once: the retry gets a good one
    tile_server.faults[tuple(tiles[1])] = ["always:big"]
    f, _ = _fetcher(tile_server, http_client, retries=1)
    store = MemoryTileStore()
    report = fetch_tiles(tiles, store, f.provider, f, concurrency=2)
    assert report.fetched == 2 and list(report.missing) == [tiles[1]]
    assert "512x512 px" in report.missing[tiles[1]]
    assert tile_server.hits[tuple(tiles[0])] == 2 and tile_server.hits[tuple(tiles[1])] == 2


def test_refusal_stops_the_run_and_hides_the_token(
    tile_server: TileServer, http_client: httpx.Client, caplog: pytest.LogCaptureFixture
) -> None:
    tiles = _tiles(6)
    for t in tiles:
        tile_server.faults[tuple(t)] = ["always:403"]
    provider = provider_for(tile_server.template + "?access_token={token}")
    f = TileFetcher(provider, http_client, token="sk.SECRET", retries=1, backoff_s=0.0)
    caplog.set_level(logging.DEBUG)
    with pytest.raises(TileFetchError, match="HTTP 403") as exc:
        fetch_tiles(tiles, MemoryTileStore(), provider, f, concurrency=2)
    assert "SECRET" not in str(exc.value) and "SECRET" not in caplog.text
    assert "access_token=***" in caplog.text  # httpx logged the request, masked
    assert tile_server.queries and tile_server.queries[0]["access_token"] == ["sk.SECRET"]


def test_offline_reports_what_is_absent(tile_server: TileServer) -> None:
    provider = provider_for(tile_server.template)
    store = MemoryTileStore()
    tiles = _tiles(4)
    store.put(provider.id, tiles[0], tile_png(*tiles[0]))
    report = fetch_tiles(tiles, store, provider, None)
    assert report.cached == 1 and set(report.missing) == set(tiles[1:])
    assert tile_server.requests() == 0
