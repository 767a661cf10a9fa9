"""A real HTTP tile server on 127.0.0.1 with injectable faults, and tile generators.

Tiles carry their own georeference: pixel (row, col) of tile (z, x, y) holds red = global column
mod 251, green = global row mod 251, blue = 200 + z, so any mosaic pixel can be checked exactly.
"""

from __future__ import annotations

import contextlib
import functools
import threading
import time
import warnings
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from urllib.parse import parse_qs, urlsplit

import httpx
import numpy as np
import pytest
from rasterio.errors import NotGeoreferencedWarning
from rasterio.io import MemoryFile

PATTERN_MOD = 251


def tile_pixels(z: int, x: int, y: int, size: int = 256) -> np.ndarray:
    """(size, size, 3) uint8 pattern of tile z/x/y (see the module docstring)."""
    rows = (np.arange(size) + y * size) % PATTERN_MOD
    cols = (np.arange(size) + x * size) % PATTERN_MOD
    rgb = np.empty((size, size, 3), np.uint8)
    rgb[..., 0] = cols[None, :]
    rgb[..., 1] = rows[:, None]
    rgb[..., 2] = 200 + z
    return rgb


_ENCODE_LOCK = threading.Lock()  # catch_warnings is not thread-safe; server threads encode too


def encode(rgb: np.ndarray, driver: str = "PNG") -> bytes:
    """Encode (H, W, C) uint8 pixels as PNG/JPEG/WEBP with GDAL."""
    h, w, c = rgb.shape
    with _ENCODE_LOCK, warnings.catch_warnings():
        warnings.simplefilter("ignore", NotGeoreferencedWarning)
        with MemoryFile() as mf:
            with mf.open(driver=driver, width=w, height=h, count=c, dtype="uint8") as ds:
                ds.write(np.moveaxis(rgb, -1, 0))
            return bytes(mf.read())


@functools.lru_cache(maxsize=4096)
def tile_png(z: int, x: int, y: int, size: int = 256) -> bytes:
    """The PNG the server sends for z/x/y."""
    return encode(tile_pixels(z, x, y, size))


@dataclass
class TileServer:
    """State shared with the handler threads."""

    port: int = 0
    latency_s: float = 0.0
    size: int = 256
    #: per-tile queue of faults applied to successive requests: "500", "429:<s>", "truncate",
    #: "short", "html", "hang:<s>", "404", "403", "big"; "always:<fault>" never runs out.
    faults: dict[tuple[int, int, int], list[str]] = field(default_factory=dict)
    hits: Counter[tuple[int, int, int]] = field(default_factory=Counter)
    user_agents: set[str] = field(default_factory=set)
    queries: list[dict[str, list[str]]] = field(default_factory=list)
    in_flight: int = 0
    max_in_flight: int = 0
    lock: threading.Lock = field(default_factory=threading.Lock)

    @property
    def template(self) -> str:
        return f"http://127.0.0.1:{self.port}/{{z}}/{{x}}/{{y}}.png"

    def requests(self) -> int:
        return sum(self.hits.values())

    def next_fault(self, key: tuple[int, int, int]) -> str | None:
        with self.lock:
            queue = self.faults.get(key)
            if not queue:
                return None
            if queue[0].startswith("always:"):
                return queue[0].removeprefix("always:")
            return queue.pop(0)


def _handler(state: TileServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"
        disable_nagle_algorithm = True  # one packet per write: no delayed-ACK stalls

        def log_message(self, format: str, *args: object) -> None:
            pass

        def do_GET(self) -> None:
            with state.lock:
                state.in_flight += 1
                state.max_in_flight = max(state.max_in_flight, state.in_flight)
            try:
                self._serve()
            finally:
                with state.lock:
                    state.in_flight -= 1

        def _serve(self) -> None:
            parts = urlsplit(self.path)
            try:
                path = parts.path.removesuffix(".png").removesuffix("@2x")
                z, x, y = (int(p) for p in path.strip("/").split("/"))
            except ValueError:
                return self._send(400, b"bad path", "text/plain")
            key = (z, x, y)
            with state.lock:
                state.hits[key] += 1
                state.user_agents.add(self.headers.get("User-Agent", ""))
                state.queries.append(parse_qs(parts.query))
            if state.latency_s:
                time.sleep(state.latency_s)
            fault = state.next_fault(key)
            body = tile_png(z, x, y, state.size)
            if fault is None:
                return self._send(200, body, "image/png")
            kind, _, arg = fault.partition(":")
            if kind in ("500", "404", "403"):
                return self._send(int(kind), b"error", "text/plain")
            if kind == "429":
                return self._send(429, b"slow down", "text/plain", {"Retry-After": arg or "1"})
            if kind == "truncate":
                return self._send(200, body[: len(body) // 2], "image/png")
            if kind == "short":  # promises the whole body, sends half, hangs up
                self.send_response(200)
                self.send_header("Content-Type", "image/png")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body[: len(body) // 2])
                self.close_connection = True
                return None
            if kind == "html":
                return self._send(200, b"<html>quota exceeded</html>", "text/html")
            if kind == "hang":
                time.sleep(float(arg or 5))
                return self._send(200, body, "image/png")
            if kind == "big":
                return self._send(200, tile_png(z, x, y, 512), "image/png")
            raise AssertionError(f"unknown fault {fault}")

        def _send(
            self, code: int, body: bytes, ctype: str, headers: dict[str, str] | None = None
        ) -> None:
            self.send_response(code)
            self.send_header("Content-Type", ctype)
            self.send_header("Content-Length", str(len(body)))
            for k, v in (headers or {}).items():
                self.send_header(k, v)
            self.end_headers()
            self.wfile.write(body)

    return Handler


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    block_on_close = False

    def handle_error(self, request: object, client_address: object) -> None:
        pass  # clients that time out hang up on us; that is the point of those tests


@contextlib.contextmanager
def serve_tiles(state: TileServer | None = None) -> Iterator[TileServer]:
    """Run a loopback tile server in a thread for the duration of the block (tests and bench)."""
    state = state or TileServer()
    server = _Server(("127.0.0.1", 0), _handler(state))
    state.port = server.server_address[1]
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05})
    thread.daemon = True
    thread.start()
    try:
        yield state
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)


@pytest.fixture
def tile_server() -> Iterator[TileServer]:
    """A loopback tile server; configure faults and latency on the yielded object."""
    with serve_tiles() as state:
        yield state


@pytest.fixture
def http_client() -> Iterator[httpx.Client]:
    """A plain client, as the pipeline would inject."""
    with httpx.Client() as client:
        yield client
