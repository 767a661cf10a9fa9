from __future__ import annotations

from pathlib import Path

import httpx
import pytest

from lmpath import __version__
from lmpath.context.overpass_http import (
    USER_AGENT,
    OverpassClient,
    OverpassSource,
    overpass_query,
    parse_overpass,
)
from lmpath.context.rules import RULES
from lmpath.errors import ContextError
from lmpath.params import ContextParams
from tests.context.conftest import lonlat
from tests.context.overpass_server import OverpassServer, Reply, answer, way

BOUNDS = (24.93, 60.16, 24.95, 60.17)
RULES_USED = [RULES["parking lot"], RULES["road"]]


def _elements() -> list[dict[str, object]]:
    lot = lonlat([(20, 20), (60, 20), (60, 50), (20, 50), (20, 20)])
    road = lonlat([(0, 80), (200, 80)])
    (node,) = lonlat([(100, 10)])
    outer = lonlat([(100, 20), (180, 20), (180, 60), (100, 60), (100, 20)])
    inner = lonlat([(120, 30), (140, 30), (140, 40), (120, 40), (120, 30)])
    return [
        way(1, lot, {"amenity": "parking"}),
        way(2, road, {"highway": "residential", "lanes": "2"}),
        {"type": "node", "id": 3, "lat": node[1], "lon": node[0], "tags": {"amenity": "parking"}},
        {
            "type": "relation", "id": 4, "tags": {"type": "multipolygon", "amenity": "parking"},
            "members": [
                {"type": "way", "ref": 5, "role": "outer", "geometry": [{"lat": b, "lon": a} for a, b in outer]},
                {"type": "way", "ref": 6, "role": "inner", "geometry": [{"lat": b, "lon": a} for a, b in inner]},
            ],
        },
    ]  # fmt: skip


def _client(
    server: OverpassServer, tmp_path: Path | None = None, **kw: object
) -> tuple[OverpassClient, list[float]]:
    waits: list[float] = []
    params = ContextParams(
        overpass_url=server.url, cache_dir=None if tmp_path is None else str(tmp_path), **kw
    )  # type: ignore[arg-type]
    return OverpassClient(server.url, params, sleep=waits.append), waits


def test_query_asks_json_with_timeout_bbox_and_the_rules_tags() -> None:
    q = overpass_query(BOUNDS, RULES_USED, 60)
    assert q.startswith("[out:json][timeout:60][bbox:60.16,24.93,60.17,24.95];")
    assert 'way["amenity"="parking"];' in q and 'relation["amenity"="parking"];' in q
    assert 'node["amenity"="parking"];' in q and 'way["highway"~"^(motorway|' in q
    assert "building" not in q and q.endswith("out tags geom;")


def test_recorded_answer_parses_into_areas_lines_points(overpass: OverpassServer) -> None:
    overpass.script.append(Reply(body=answer(_elements())))
    feats = OverpassSource(ContextParams(overpass_url=overpass.url), sleep=lambda s: None).load(
        BOUNDS, RULES_USED
    )
    assert sorted(feats.kinds) == ["area", "area", "line", "line", "point"]  # closed way: both
    rel = next(
        g for g, t in zip(feats.geoms, feats.tags, strict=True) if t.get("type") == "multipolygon"
    )
    assert rel.geom_type == "Polygon" and len(rel.interiors) == 1
    assert feats.attribution == "© OpenStreetMap contributors"
    (seen,) = overpass.seen
    assert (
        seen.headers["user-agent"]
        == USER_AGENT
        == f"lmpath/{__version__} (+https://github.com/lmpath/lmpath)"
    )
    assert seen.query == overpass_query(BOUNDS, RULES_USED, 60.0)


@pytest.mark.parametrize(("header", "expected_wait"), [("7", 30.0), ("45", 45.0), (None, 30.0)])
def test_429_waits_retry_after_or_30_s_then_retries_once(
    overpass: OverpassServer, header: str | None, expected_wait: float
) -> None:
    headers = {"Retry-After": header} if header else {}
    overpass.script += [Reply(429, "rate limited", headers), Reply(body=answer([]))]
    client, waits = _client(overpass)
    assert client.query("q")["elements"] == []
    assert waits == [expected_wait] and len(overpass.seen) == 2


def test_504_twice_is_an_error_after_one_bounded_retry(overpass: OverpassServer) -> None:
    overpass.script += [
        Reply(504, "gateway timeout"),
        Reply(504, "gateway timeout"),
        Reply(body=answer([])),
    ]
    client, waits = _client(overpass)
    with pytest.raises(ContextError, match="HTTP 504"):
        client.query("q")
    assert waits == [30.0] and len(overpass.seen) == 2


def test_min_wait_is_a_parameter(overpass: OverpassServer) -> None:
    overpass.script += [Reply(429, ""), Reply(body=answer([]))]
    client, waits = _client(overpass, min_wait_s=0.0)
    client.query("q")
    assert waits == [0.0]


def test_a_very_long_retry_after_is_an_error_not_a_hang(overpass: OverpassServer) -> None:
    overpass.script += [Reply(429, "", {"Retry-After": "3600"})]
    client, waits = _client(overpass)
    with pytest.raises(ContextError, match="asks to wait 3600 s"):
        client.query("q")
    assert waits == []


def test_200_with_runtime_error_remark_is_an_error(overpass: OverpassServer) -> None:
    body = answer([])
    body["remark"] = 'runtime error: Query timed out in "query" at line 3 after 61 seconds.'
    overpass.script.append(Reply(body=body))
    client, _ = _client(overpass)
    with pytest.raises(ContextError, match="runtime error: Query timed out"):
        client.query("q")


def test_slow_body_past_the_deadline_is_a_timeout_error(overpass: OverpassServer) -> None:
    overpass.script.append(Reply(body=answer(_elements()), chunk_delay_s=0.15))
    client, _ = _client(overpass, timeout_s=0.1)
    client.transfer_s = 0.3
    with pytest.raises(ContextError, match="did not answer within"):
        client.query("q")


@pytest.mark.parametrize(
    ("reply", "message"),
    [
        (Reply(400, "Error: line 1: parse error"), "HTTP 400"),
        (Reply(200, "<html>"), "sent no JSON"),
    ],
)
def test_bad_answers_are_errors(overpass: OverpassServer, reply: Reply, message: str) -> None:
    overpass.script.append(reply)
    client, _ = _client(overpass)
    with pytest.raises(ContextError, match=message):
        client.query("q")


def test_unreachable_server_is_an_error() -> None:
    params = ContextParams(overpass_url="http://127.0.0.1:9/api/interpreter")
    with pytest.raises(ContextError, match="cannot reach Overpass"):
        OverpassClient(params.overpass_url, params).query("q")


def test_answers_are_cached_and_offline_uses_the_cache_alone(
    overpass: OverpassServer, tmp_path: Path
) -> None:
    overpass.script.append(Reply(body=answer(_elements())))
    client, _ = _client(overpass, tmp_path)
    first = client.query("q1")
    again = client.query("q1")
    assert again == first and len(overpass.seen) == 1
    offline, _ = _client(overpass, tmp_path, offline=True)
    assert offline.query("q1") == first
    with pytest.raises(ContextError, match="not in the cache"):
        offline.query("q2")
    assert len(overpass.seen) == 1


def test_injected_http_client_is_used(overpass: OverpassServer) -> None:
    overpass.script.append(Reply(body=answer([])))
    with httpx.Client() as http:
        params = ContextParams(overpass_url=overpass.url)
        assert OverpassClient(overpass.url, params, client=http).query("q")["elements"] == []


def test_parse_skips_degenerate_elements() -> None:
    feats = parse_overpass(answer([{"type": "way", "id": 1, "geometry": [{"lat": 60.0, "lon": 24.0}]},
                                   {"type": "relation", "id": 2, "tags": {"type": "route"}}]), "t")  # fmt: skip
    assert len(feats) == 0


@pytest.mark.network
def test_public_overpass_answers_a_tiny_query(tmp_path: Path) -> None:
    """The real public endpoint (needs the internet; skipped by default): Helsinki's station area."""
    params = ContextParams(cache_dir=str(tmp_path), timeout_s=25)
    feats = OverpassSource(params).load((24.940, 60.170, 24.943, 60.172), [RULES["building"]])
    assert len(feats) > 0 and set(feats.kinds) <= {"area", "line"}


def test_retry_after_as_an_http_date(overpass: OverpassServer) -> None:
    import email.utils
    import time

    when = email.utils.formatdate(time.time() + 45, usegmt=True)
    overpass.script += [Reply(429, "", {"Retry-After": when}), Reply(body=answer([]))]
    client, waits = _client(overpass)
    client.query("q")
    assert len(waits) == 1 and 40 <= waits[0] <= 46
