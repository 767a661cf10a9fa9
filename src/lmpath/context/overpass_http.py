"""Fetch map features from an Overpass API server, politely, with an on-disk cache.

Etiquette is part of correctness (https://wiki.openstreetmap.org/wiki/Overpass_API): one request at
a time with an identifying User-Agent; the server's ``[timeout:N]`` and a client deadline for the
whole body; on 429 or 504 one retry (``retries``) after ``Retry-After`` or at least ``min_wait_s``
(30 s by default); an HTTP 200 whose ``remark`` reports a runtime error is an error, not an empty
map. Answers are cached on disk keyed by the URL and query, and ``offline`` answers from the cache
alone. The wait function is injected, so tests do not sleep.
"""

from __future__ import annotations

import email.utils
import hashlib
import json
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import shapely
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.base import BaseGeometry

from lmpath import __version__
from lmpath.atomic import write_text
from lmpath.context.base import OSM_ATTRIBUTION, Bounds, MapFeatures, context_sources
from lmpath.context.rules import GeomKind, LabelRule
from lmpath.errors import ContextError
from lmpath.params import ContextParams

log = logging.getLogger("lmpath")

USER_AGENT = f"lmpath/{__version__} (+https://github.com/lmpath/lmpath)"
MAX_RETRY_AFTER_S = 300.0  # a server asking for a longer pause gets an error, not a hung run
_ONE_AT_A_TIME = threading.Lock()  # the public servers allow a client one request in flight


def overpass_query(bounds: Bounds, rules: list[LabelRule], timeout_s: float) -> str:
    """The Overpass QL selecting what ``rules`` need inside ``bounds``.

    Examples
    --------
    >>> from lmpath.context.rules import rule_for
    >>> print(overpass_query((13.0, 52.0, 13.1, 52.1), [rule_for("footpath")], 60))
    [out:json][timeout:60][bbox:52.0,13.0,52.1,13.1];
    (
      way["highway"~"^(path|footway|bridleway|track|cycleway|steps|pedestrian)$"];
    );
    out tags geom;
    """
    w, s, e, n = bounds
    selectors: list[str] = []
    for r in rules:
        for f in r.filters:
            cond = f'["{f.key}"]'
            if len(f.values) == 1:
                cond = f'["{f.key}"="{f.values[0]}"]'
            elif f.values:
                cond = f'["{f.key}"~"^({"|".join(f.values)})$"]'
            types = {"area": ("way", "relation"), "line": ("way",), "point": ("node",)}[f.kind]
            for t in types:
                sel = f"  {t}{cond};"
                if sel not in selectors:
                    selectors.append(sel)
    head = f"[out:json][timeout:{max(1, round(timeout_s))}][bbox:{s},{w},{n},{e}];"
    return "\n".join([head, "(", *selectors, ");", "out tags geom;"])


def _coords(points: list[dict[str, float]]) -> list[tuple[float, float]]:
    return [(float(p["lon"]), float(p["lat"])) for p in points if p]


def _relation_area(el: dict[str, Any]) -> BaseGeometry | None:
    outer: list[LineString] = []
    inner: list[LineString] = []
    for m in el.get("members", []):
        if m.get("type") == "way" and len(m.get("geometry") or []) >= 2:
            (inner if m.get("role") == "inner" else outer).append(
                LineString(_coords(m["geometry"]))
            )
    if not outer:
        return None
    shell = shapely.union_all(list(shapely.polygonize(outer).geoms))
    if inner:
        shell = shell.difference(shapely.union_all(list(shapely.polygonize(inner).geoms)))
    return None if shell.is_empty else shell


def parse_overpass(doc: dict[str, Any], source: str) -> MapFeatures:
    """Map features from an Overpass JSON answer (``out tags geom``)."""
    geoms: list[BaseGeometry] = []
    tags: list[dict[str, str]] = []
    kinds: list[GeomKind] = []

    def add(g: BaseGeometry | None, tg: dict[str, str], kind: GeomKind) -> None:
        if g is not None and not g.is_empty:
            geoms.append(g)
            tags.append(tg)
            kinds.append(kind)

    for el in doc.get("elements", []):
        tg = {str(k): str(v) for k, v in (el.get("tags") or {}).items()}
        kind = el.get("type")
        if kind == "node" and "lon" in el:
            add(Point(float(el["lon"]), float(el["lat"])), tg, "point")
        elif kind == "way" and len(el.get("geometry") or []) >= 2:
            xy = _coords(el["geometry"])
            closed = len(xy) >= 4 and xy[0] == xy[-1]
            if tg.get("area") != "yes" or not closed:  # an area=yes way is no line
                add(LineString(xy), tg, "line")
            if closed and tg.get("area") != "no":
                add(Polygon(xy).buffer(0), tg, "area")
        elif kind == "relation" and tg.get("type") in ("multipolygon", "boundary"):
            add(_relation_area(el), tg, "area")
    return MapFeatures(tuple(geoms), tuple(tags), tuple(kinds), source, OSM_ATTRIBUTION)


def _retry_after(value: str | None) -> float | None:
    if not value:
        return None
    try:
        return max(0.0, float(value))
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    return max(0.0, when.timestamp() - time.time())


@dataclass
class OverpassClient:
    """POSTs Overpass QL to ``url``; see the module docstring for its manners."""

    url: str
    params: ContextParams = field(default_factory=ContextParams)
    client: httpx.Client | None = None
    sleep: Callable[[float], None] = time.sleep
    transfer_s: float = 15.0  # client deadline = the server's timeout + this, for the whole body

    def _cache_file(self, query: str) -> Path | None:
        if self.params.cache_dir is None:
            return None
        key = hashlib.sha256(f"{self.url}\n{query}".encode()).hexdigest()[:32]
        return Path(self.params.cache_dir) / f"overpass-{key}.json"

    def query(self, query: str) -> dict[str, Any]:
        """The JSON answer to ``query`` (from the cache when there)."""
        cached = self._cache_file(query)
        if cached is not None and cached.is_file():
            log.info("overpass: answer from the cache %s", cached)
            return dict(json.loads(cached.read_text(encoding="utf-8")))
        if self.params.offline:
            raise ContextError(
                "--offline: this Overpass query is not in the cache "
                f"({self.params.cache_dir or 'no cache folder set'}); run once online first"
            )
        doc = self._fetch(query)
        if cached is not None:
            write_text(cached, json.dumps(doc))
        return doc

    def _fetch(self, query: str) -> dict[str, Any]:
        with _ONE_AT_A_TIME:
            if self.client is not None:
                return self._fetch_with(self.client, query)
            with httpx.Client() as client:
                return self._fetch_with(client, query)

    def _fetch_with(self, client: httpx.Client, query: str) -> dict[str, Any]:
        for attempt in range(self.params.retries + 1):
            status, headers, body = self._post(client, query)
            if status in (429, 504) and attempt < self.params.retries:
                asked = _retry_after(headers.get("retry-after"))
                if asked is not None and asked > MAX_RETRY_AFTER_S:
                    raise ContextError(
                        f"Overpass at {self.url} answered {status} and asks to wait {asked:.0f} s; "
                        "try again later or use another --overpass-url"
                    )
                wait = max(self.params.min_wait_s, asked or 0.0)
                log.warning("overpass: HTTP %d, waiting %.0f s before one retry", status, wait)
                self.sleep(wait)
                continue
            return self._decode(status, body)
        raise AssertionError("unreachable")  # pragma: no cover

    def _post(self, client: httpx.Client, query: str) -> tuple[int, httpx.Headers, bytes]:
        limit = self.params.timeout_s + self.transfer_s
        deadline = time.monotonic() + limit
        try:
            with client.stream(
                "POST",
                self.url,
                data={"data": query},
                headers={"User-Agent": USER_AGENT, "Accept": "application/json"},
                timeout=httpx.Timeout(limit, connect=min(limit, 15.0)),
            ) as r:
                chunks = []
                for chunk in r.iter_bytes():
                    chunks.append(chunk)
                    if time.monotonic() > deadline:
                        raise httpx.ReadTimeout("body past the deadline")
                return r.status_code, r.headers, b"".join(chunks)
        except httpx.TimeoutException:
            raise ContextError(
                f"Overpass at {self.url} did not answer within {limit:.0f} s"
            ) from None
        except httpx.HTTPError as exc:
            raise ContextError(f"cannot reach Overpass at {self.url}: {exc}") from None

    def _decode(self, status: int, body: bytes) -> dict[str, Any]:
        text = body.decode("utf-8", errors="replace")
        if status != 200:
            raise ContextError(f"Overpass at {self.url} answered HTTP {status}: {text[:200]!r}")
        try:
            doc = json.loads(text)
        except json.JSONDecodeError:
            raise ContextError(
                f"Overpass at {self.url} sent no JSON (is it an interpreter URL?): {text[:200]!r}"
            ) from None
        if not isinstance(doc, dict):
            raise ContextError(f"Overpass at {self.url} sent JSON that is not an object")
        remark = str(doc.get("remark") or "")
        if "runtime error" in remark.lower():
            raise ContextError(f"Overpass at {self.url} failed: {remark.strip()}")
        return doc


@context_sources.register("osm")
@dataclass
class OverpassSource:
    """The OSM features of a bounding box, from an Overpass API server."""

    params: ContextParams = field(default_factory=ContextParams)
    client: httpx.Client | None = None
    sleep: Callable[[float], None] = time.sleep
    name: str = "osm"

    def load(self, bounds: Bounds, rules: list[LabelRule]) -> MapFeatures:
        """Query the server (or the cache) and parse the answer."""
        api = OverpassClient(self.params.overpass_url, self.params, self.client, self.sleep)
        doc = api.query(overpass_query(bounds, rules, self.params.timeout_s))
        return parse_overpass(doc, f"overpass:{self.params.overpass_url}")
