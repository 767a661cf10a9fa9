"""A real OpenAI-compatible HTTP server on 127.0.0.1 that answers from a script (for the tests)."""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any


@dataclass
class Reply:
    """One scripted answer: status, body (a dict is sent as JSON), headers, delay before answering."""

    status: int = 200
    body: str | dict[str, Any] = ""
    headers: dict[str, str] = field(default_factory=dict)
    delay_s: float = 0.0


@dataclass
class Seen:
    """One request the server received."""

    path: str
    headers: dict[str, str]
    body: dict[str, Any]


def chat(content: str | None) -> Reply:
    """A 200 chat-completions answer whose message content is ``content``."""
    message = {"role": "assistant", "content": content}
    return Reply(
        body={"id": "x", "object": "chat.completion", "choices": [{"index": 0, "message": message}]}
    )


class LLMServer:
    """The server's script and what it saw; ``url`` is the API root ending in ``/v1``."""

    def __init__(self, url: str) -> None:
        self.url = url
        self.script: list[Reply] = []
        self.seen: list[Seen] = []
        self.lock = threading.Lock()

    def next_reply(self) -> Reply:
        with self.lock:
            if not self.script:
                return Reply(500, {"error": {"message": "test script exhausted"}})
            return self.script.pop(0)


def handler_for(server: LLMServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def do_POST(self) -> None:
            raw = self.rfile.read(int(self.headers.get("Content-Length", 0)))
            server.seen.append(
                Seen(self.path, dict(self.headers.items()), json.loads(raw or b"{}"))
            )
            reply = server.next_reply()
            time.sleep(reply.delay_s)
            body = reply.body if isinstance(reply.body, str) else json.dumps(reply.body)
            data = body.encode()
            try:
                self.send_response(reply.status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                for k, v in reply.headers.items():
                    self.send_header(k, v)
                self.end_headers()
                self.wfile.write(data)
            except (BrokenPipeError, ConnectionResetError):
                pass  # the client gave up (timeout tests)

        def log_message(self, format: str, *args: Any) -> None:
            pass

    return Handler


def start(state: LLMServer) -> ThreadingHTTPServer:
    """Serve ``state``'s script on a free loopback port in a daemon thread; sets ``state.url``."""
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), handler_for(state))
    httpd.daemon_threads = True
    state.url = f"http://127.0.0.1:{httpd.server_address[1]}/v1"
    thread = threading.Thread(
        target=httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
    )
    thread.start()
    return httpd
