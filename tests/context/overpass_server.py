"""A real Overpass-like HTTP server on 127.0.0.1 that answers from a script (for the tests).

Answers are in the recorded format of ``[out:json]`` with ``out tags geom``: nodes with lat/lon,
ways with a ``geometry`` list, relations with member geometries.
"""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any
from urllib.parse import parse_qs


@dataclass
class Reply:
    """One scripted answer; ``chunk_delay_s`` trickles the body out in ten parts (a slow body)."""

    status: int = 200
    body: str | dict[str, Any] = ""
    headers: dict[str, str] = field(default_factory=dict)
    chunk_delay_s: float = 0.0


@dataclass
class Seen:
    """One request: its headers and its ``data`` form field (the query)."""

    headers: dict[str, str]
    query: str


class OverpassServer:
    """The script and what was seen; ``url`` is the interpreter endpoint."""

    def __init__(self) -> None:
        self.url = ""
        self.script: list[Reply] = []
        self.seen: list[Seen] = []
        self.lock = threading.Lock()

    def next_reply(self) -> Reply:
        with self.lock:
            if not self.script:
                return Reply(500, "test script exhausted")
            return self.script.pop(0)


def _handler(server: OverpassServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def do_POST(self) -> None:
            raw = self.rfile.read(int(self.headers.get("Content-Length", 0))).decode()
            query = parse_qs(raw).get("data", [""])[0]
            server.seen.append(Seen({k.lower(): v for k, v in self.headers.items()}, query))
            reply = server.next_reply()
            body = reply.body if isinstance(reply.body, str) else json.dumps(reply.body)
            data = body.encode()
            try:
                self.send_response(reply.status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                for k, v in reply.headers.items():
                    self.send_header(k, v)
                self.end_headers()
                if reply.chunk_delay_s <= 0:
                    self.wfile.write(data)
                    return
                step = max(1, len(data) // 10)
                for i in range(0, len(data), step):
                    self.wfile.write(data[i : i + step])
                    self.wfile.flush()
                    time.sleep(reply.chunk_delay_s)
            except (BrokenPipeError, ConnectionResetError):
                pass  # the client gave up (timeout tests)

        def log_message(self, format: str, *args: Any) -> None:
            pass

    return Handler


def start(state: OverpassServer) -> ThreadingHTTPServer:
    """Serve ``state``'s script on a free loopback port in a daemon thread; sets ``state.url``."""
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), _handler(state))
    httpd.daemon_threads = True
    state.url = f"http://127.0.0.1:{httpd.server_address[1]}/api/interpreter"
    threading.Thread(
        target=httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
    ).start()
    return httpd


def answer(elements: list[dict[str, Any]]) -> dict[str, Any]:
    """An Overpass JSON answer in the recorded format (as overpass-api.de sends it)."""
    return {
        "version": 0.6,
        "generator": "Overpass API 0.7.62.1 084b4234",
        "osm3s": {
            "timestamp_osm_base": "2026-12-15T04:00:00Z",
            "copyright": "The data included in this document is from www.openstreetmap.org. "
            "The data is made available under ODbL.",
        },
        "elements": elements,
    }


def way(wid: int, lonlat: list[tuple[float, float]], tags: dict[str, str]) -> dict[str, Any]:
    """A way element with ``out tags geom`` geometry."""
    lats, lons = [p[1] for p in lonlat], [p[0] for p in lonlat]
    return {
        "type": "way",
        "id": wid,
        "bounds": {
            "minlat": min(lats),
            "minlon": min(lons),
            "maxlat": max(lats),
            "maxlon": max(lons),
        },
        "geometry": [{"lat": lat, "lon": lon} for lon, lat in lonlat],
        "tags": tags,
    }
