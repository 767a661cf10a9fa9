"""Tile fetching over HTTP with httpx: bounded concurrency (threads sharing one client), timeouts,
retries with exponential backoff and jitter on timeouts, 5xx and 429 (honouring ``Retry-After``).

Every fetched tile is decoded (in the fetching thread) before it is stored; one that does not
decode, or has the wrong size, is fetched again.
Tokens are masked in every message this module writes (and in httpx's own request log lines).
"""

from __future__ import annotations

import email.utils
import itertools
import logging
import random
import threading
import time
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass, field

import httpx

from lmpath import __version__
from lmpath.errors import TileFetchError
from lmpath.imagery.cache import TileStore
from lmpath.imagery.decode import BadTile, decode_tile
from lmpath.imagery.mercator import Tile
from lmpath.imagery.providers import TileProvider, redact
from lmpath.progress import ProgressBar, ProgressFactory, get_progress

log = logging.getLogger("lmpath")

USER_AGENT = f"lmpath/{__version__} (+https://github.com/lmpath/lmpath)"
MAX_BACKOFF_S = 30.0
MAX_RETRY_AFTER_S = 120.0


class TileGone(Exception):
    """The server has no tile here (HTTP 404 or 204); not retried."""


class TileRefused(Exception):
    """The server refuses us (HTTP 401/403): a bad or missing token; stops the whole run."""


class TileFailed(Exception):
    """The tile could not be fetched after every retry."""


class _RedactHttpxLog(logging.Filter):
    """Masks secret query values in httpx's ``HTTP Request: GET <url>`` log lines."""

    def filter(self, record: logging.LogRecord) -> bool:
        if isinstance(record.args, tuple):
            record.args = tuple(
                redact(str(a)) if isinstance(a, httpx.URL | str) and "?" in str(a) else a
                for a in record.args
            )
        return True


_HTTPX_FILTER = _RedactHttpxLog()


def _install_log_filter() -> None:
    httpx_log = logging.getLogger("httpx")
    if _HTTPX_FILTER not in httpx_log.filters:
        httpx_log.addFilter(_HTTPX_FILTER)


def retry_after_s(value: str | None, now: float | None = None) -> float | None:
    """Seconds to wait from a ``Retry-After`` header (delta-seconds or HTTP-date), or None.

    >>> retry_after_s("3")
    3.0
    >>> retry_after_s("Wed, 21 Oct 2015 07:28:00 GMT", now=1445412470.0)
    10.0
    """
    if not value:
        return None
    value = value.strip()
    if value.isdigit():
        return float(value)
    try:
        when = email.utils.parsedate_to_datetime(value).timestamp()
    except (TypeError, ValueError):
        return None
    return max(0.0, when - (time.time() if now is None else now))


@dataclass
class TileFetcher:
    """Fetches single tiles; thread-safe, so a pool of threads can share it and its client.

    Parameters
    ----------
    provider
        The tile service.
    client
        A shared ``httpx.Client`` (its transport decides where requests go).
    token
        Fills ``{token}`` in the template; masked in every message.
    retries
        Retries after the first attempt for timeouts, transport errors, 5xx, 429 and bad bodies.
    backoff_s
        First backoff; doubles per retry up to 30 s, with jitter, or what ``Retry-After`` asks.
    timeout_s
        Per-request timeout (connect, read, write, pool).
    seed
        Seed of the jitter.
    sleep
        The sleep function (tests may record the waits).
    """

    provider: TileProvider
    client: httpx.Client
    token: str | None = None
    retries: int = 4
    backoff_s: float = 0.5
    timeout_s: float = 15.0
    seed: int = 0
    sleep: Callable[[float], None] = time.sleep
    _rng: random.Random = field(init=False, repr=False)
    _lock: threading.Lock = field(init=False, repr=False, default_factory=threading.Lock)

    def __post_init__(self) -> None:
        self._rng = random.Random(self.seed)
        _install_log_filter()

    def scrub(self, text: str) -> str:
        """``text`` with the token masked."""
        return text.replace(self.token, "***") if self.token else text

    def backoff(self, attempt: int) -> float:
        """Wait before retry ``attempt`` (0-based): half fixed, half random ("equal jitter")."""
        base = min(MAX_BACKOFF_S, self.backoff_s * 2**attempt)
        with self._lock:
            return base / 2 + self._rng.uniform(0, base / 2)

    def fetch(self, tile: Tile) -> bytes:
        """The body of ``tile``, checked to decode to a tile of the provider's size.

        Raises
        ------
        TileGone, TileRefused, TileFailed
            See the classes.
        """
        url = self.provider.url(tile, self.token)
        reason = "no attempt made"
        for attempt in range(self.retries + 1):
            wait_s = self.backoff(attempt)
            try:
                resp = self.client.get(
                    url, headers={"User-Agent": USER_AGENT}, timeout=self.timeout_s
                )
            except httpx.TimeoutException:
                reason = f"timed out after {self.timeout_s:g} s"
            except httpx.TransportError as exc:
                reason = self.scrub(f"{type(exc).__name__}: {exc}")
            else:
                body, reason, server_wait = self._judge(resp)
                if body is not None:
                    try:
                        decode_tile(body, self.provider.tile_size)
                    except BadTile as exc:
                        ctype = resp.headers.get("content-type", "no content type")
                        reason = f"{ctype} body: {exc}"
                    else:
                        return body
                if server_wait is not None:
                    wait_s = max(wait_s, server_wait)
            if attempt < self.retries:
                log.debug("tile %s/%s/%s: %s; retry in %.2f s", *tile, reason, wait_s)
                self.sleep(wait_s)
        raise TileFailed(f"{reason} (after {self.retries + 1} attempts)")

    def _judge(self, resp: httpx.Response) -> tuple[bytes | None, str, float | None]:
        """(body, "", None) for a 200; else (None, reason, server-requested wait or None)."""
        code = resp.status_code
        if code == 200:
            return resp.content, "", None
        if code in (204, 404):
            raise TileGone(f"HTTP {code}: the server has no tile here")
        if code in (401, 403):
            raise TileRefused(f"HTTP {code}: the server refuses the request (check the token)")
        if code == 429 or code >= 500:
            wait = retry_after_s(resp.headers.get("retry-after"))
            if wait is not None and wait > MAX_RETRY_AFTER_S:
                raise TileFailed(f"HTTP {code}: the server asks to wait {wait:.0f} s")
            return None, f"HTTP {code}", wait
        raise TileFailed(f"HTTP {code}")


@dataclass
class FetchReport:
    """What a fetch pass did."""

    total: int
    cached: int = 0
    fetched: int = 0
    bytes: int = 0
    missing: dict[Tile, str] = field(default_factory=dict)

    def postfix(self) -> str:
        """The progress bar's postfix: bytes, cache hits, missing tiles."""
        return f"{self.bytes / 1e6:.1f} MB, {self.cached} cached, {len(self.missing)} missing"


def fetch_tiles(
    tiles: Iterable[Tile],
    store: TileStore,
    provider: TileProvider,
    fetcher: TileFetcher | None,
    *,
    concurrency: int = 16,
    progress: ProgressFactory | None = None,
) -> FetchReport:
    """Bring every tile not yet in ``store`` into it (``fetcher`` None: offline, cache only).

    Threads fetch and decode; this thread stores, so the store needs no locking.
    Tiles that fail are listed in the report's ``missing`` with the reason.

    Raises
    ------
    TileFetchError
        The server refused a request (401/403): no other tile would fare better.
    """
    todo: list[Tile] = []
    report = FetchReport(total=0)
    for t in tiles:
        report.total += 1
        if store.has(provider.id, t):
            report.cached += 1
        else:
            todo.append(t)
    log.info(
        "%d tiles: %d cached, %d to fetch (~%.1f MB)",
        report.total,
        report.cached,
        0 if fetcher is None else len(todo),
        0 if fetcher is None else len(todo) * provider.bytes_per_tile / 1e6,
    )
    bar = get_progress(progress)(report.total, "tiles")
    bar.update(report.cached)
    try:
        if fetcher is None:
            report.missing.update(dict.fromkeys(todo, "not in the cache (offline)"))
        elif todo:
            _fetch_pool(todo, store, provider, fetcher, concurrency, report, bar)
    finally:
        bar.set_postfix_str(report.postfix())
        bar.close()
    return report


def _fetch_pool(
    todo: list[Tile],
    store: TileStore,
    provider: TileProvider,
    fetcher: TileFetcher,
    concurrency: int,
    report: FetchReport,
    bar: ProgressBar,
) -> None:
    pool = ThreadPoolExecutor(max_workers=concurrency, thread_name_prefix="lmpath-tiles")
    pending: dict[Future[bytes], Tile] = {}
    queue = iter(todo)
    try:
        # A bounded number of requests in flight, so finished bodies never pile up in memory.
        for t in itertools.islice(queue, 2 * concurrency):
            pending[pool.submit(fetcher.fetch, t)] = t
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                t = pending.pop(fut)
                _settle(fut, t, store, provider, fetcher, report)
                bar.update(1)
                for nxt in itertools.islice(queue, 1):
                    pending[pool.submit(fetcher.fetch, nxt)] = nxt
            bar.set_postfix_str(report.postfix())
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _settle(
    fut: Future[bytes],
    t: Tile,
    store: TileStore,
    provider: TileProvider,
    fetcher: TileFetcher,
    report: FetchReport,
) -> None:
    """Store or record one finished fetch."""
    try:
        data = fut.result()
    except TileRefused as exc:
        raise TileFetchError(f"{provider.label}: {exc}") from None
    except (TileGone, TileFailed) as exc:
        report.missing[t] = fetcher.scrub(str(exc))
        return
    store.put(provider.id, t, data)
    report.fetched += 1
    report.bytes += len(data)
