"""The ``openai`` label source: any OpenAI-compatible chat-completions API over an injected httpx client.

Works with the OpenAI API and with local servers that speak the same protocol (Ollama at
``http://localhost:11434/v1``, vLLM at ``http://localhost:8000/v1``, llama.cpp's ``llama-server`` at
``http://localhost:8080/v1``). The API key is sent only in the Authorization header: it never
appears in logs, errors or the cache.
"""

from __future__ import annotations

import email.utils
import logging
import math
import time
from collections.abc import Callable
from typing import Any
from urllib.parse import urlsplit, urlunsplit

import httpx

from lmpath.errors import ConfigError, LabelError
from lmpath.labels.base import label_sources
from lmpath.labels.prompt import PROMPT_VERSION, RESPONSE_FORMAT, build_messages
from lmpath.labels.schema import parse_answer
from lmpath.types import LabelSet

log = logging.getLogger("lmpath")

DEFAULT_BASE_URL = "https://api.openai.com/v1"
DEFAULT_MODEL = "gpt-4o-mini"
#: The longest wait a server's Retry-After header can impose.
MAX_RETRY_AFTER_S = 60.0
_RETRYABLE = frozenset({408, 409, 429, 500, 502, 503, 504})


def display_url(url: str) -> str:
    """``url`` without any user:password part, safe to show.

    Examples
    --------
    >>> display_url("https://me:secret@llm.example/v1/")
    'https://llm.example/v1'
    """
    parts = urlsplit(url.strip())
    host = parts.hostname or ""
    netloc = f"{host}:{parts.port}" if parts.port else host
    return urlunsplit((parts.scheme, netloc, parts.path.rstrip("/"), "", ""))


def retry_after_s(value: str | None) -> float | None:
    """Seconds a ``Retry-After`` header asks for (delta-seconds or an HTTP date), or None.

    Examples
    --------
    >>> retry_after_s("7"), retry_after_s("soon")
    (7.0, None)
    """
    if not value:
        return None
    try:
        secs = float(value)
    except ValueError:
        try:
            when = email.utils.parsedate_to_datetime(value)
        except (TypeError, ValueError):
            return None
        secs = when.timestamp() - time.time()
    return min(max(secs, 0.0), MAX_RETRY_AFTER_S) if math.isfinite(secs) else None


class OpenAISource:
    """Labels from an OpenAI-compatible ``POST {base_url}/chat/completions``.

    Parameters
    ----------
    model
        Model name as the server knows it (``gpt-4o-mini``, ``llama3.1:8b``, ...).
    base_url
        API root including ``/v1``; None means the OpenAI API.
    api_key
        Bearer token; None sends no Authorization header (local servers need none).
    client
        The HTTP client to use; None makes a private one per call.
    timeout_s, retries, backoff_s
        Per-request timeout; extra attempts on 429, 5xx, timeouts and dropped connections; the
        first back-off delay, doubling each time (a Retry-After header wins, capped at 60 s).
    sleep
        How to wait between attempts (tests record the delays instead of sleeping).
    """

    def __init__(
        self,
        *,
        model: str = DEFAULT_MODEL,
        base_url: str | None = None,
        api_key: str | None = None,
        client: httpx.Client | None = None,
        timeout_s: float = 30.0,
        retries: int = 3,
        backoff_s: float = 1.0,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        url = (base_url or DEFAULT_BASE_URL).strip().rstrip("/")
        if urlsplit(url).scheme not in ("http", "https") or not urlsplit(url).hostname:
            raise ConfigError(f"the LLM base URL must be http(s)://host[:port]/path, got {url!r}")
        if not model.strip():
            raise ConfigError("the LLM model name is empty")
        self.model = model.strip()
        self.base_url = url
        self.shown_url = display_url(url)
        self._key = api_key or None
        self._client = client
        self.timeout_s = timeout_s
        self.retries = retries
        self.backoff_s = backoff_s
        self._sleep = sleep

    @property
    def cache_key(self) -> str:
        """Backend, URL, model and prompt version: what makes two answers comparable."""
        return f"openai|{self.shown_url}|{self.model}|{PROMPT_VERSION}"

    @property
    def source(self) -> str:
        """The LabelSet source string, e.g. ``openai:gpt-4o-mini@http://127.0.0.1:8000/v1``."""
        return f"openai:{self.model}@{self.shown_url}"

    def labels(self, target: str, n: int) -> LabelSet:
        """Ask the model for ``n`` labels for ``target`` and validate the answer."""
        if self._key is None and urlsplit(self.base_url).hostname == "api.openai.com":
            raise LabelError(
                f"the OpenAI API at {self.shown_url} needs an API key: set OPENAI_API_KEY "
                "(or pass --base-url of a local server such as Ollama, which needs none)"
            )
        body: dict[str, Any] = {
            "model": self.model,
            "messages": build_messages(target, n),
            "temperature": 0,
            "response_format": RESPONSE_FORMAT,
        }
        content = self._complete(body)
        try:
            labels = parse_answer(content, target=target, n=n)
        except LabelError as exc:
            raise LabelError(
                f"{self._redact(exc.message)} (model {self.model} at {self.shown_url})"
            ) from None
        return LabelSet(target, labels, self.source)

    def _redact(self, text: str) -> str:
        return text.replace(self._key, "***") if self._key else text

    def _complete(self, body: dict[str, Any]) -> str | None:
        if self._client is not None:
            return self._post_with_retries(self._client, body)
        with httpx.Client() as client:
            return self._post_with_retries(client, body)

    def _post_with_retries(self, client: httpx.Client, body: dict[str, Any]) -> str | None:
        url = f"{self.base_url}/chat/completions"
        headers = {"Authorization": f"Bearer {self._key}"} if self._key else {}
        last = ""
        attempt = 0
        while True:
            wait: float | None = None
            try:
                resp = client.post(url, json=body, headers=headers, timeout=self.timeout_s)
            except httpx.TimeoutException:
                last = f"timed out after {self.timeout_s:g} s"
            except httpx.TransportError as exc:
                last = f"cannot reach the server ({type(exc).__name__}: {self._redact(str(exc))})"
            else:
                if resp.status_code == 200:
                    return self._content(resp)
                if resp.status_code == 400 and "response_format" in body:
                    # Older servers reject structured output; the prompt asks for JSON anyway.
                    log.info(
                        "%s rejected response_format (HTTP 400); retrying without", self.shown_url
                    )
                    body = {k: v for k, v in body.items() if k != "response_format"}
                    continue
                if resp.status_code not in _RETRYABLE:
                    raise self._http_error(resp)
                last = f"HTTP {resp.status_code}{self._server_says(resp)}"
                wait = retry_after_s(resp.headers.get("retry-after"))
            if attempt >= self.retries:
                break
            delay = self.backoff_s * 2**attempt if wait is None else wait
            log.info("LLM request to %s failed (%s); retry in %.1f s", self.shown_url, last, delay)
            self._sleep(delay)
            attempt += 1
        hint = (
            "; the server is rate limiting: wait and re-run" if last.startswith("HTTP 429") else ""
        )
        raise LabelError(
            f"the LLM server at {self.shown_url} failed {self.retries + 1} time(s); last: {last}{hint}"
        )

    def _server_says(self, resp: httpx.Response) -> str:
        try:
            err = resp.json().get("error")
            msg = err.get("message") if isinstance(err, dict) else err
        except (ValueError, AttributeError):
            msg = resp.text
        msg = " ".join(str(msg or "").split())[:200]
        return f": {self._redact(msg)}" if msg else ""

    def _http_error(self, resp: httpx.Response) -> LabelError:
        code = resp.status_code
        where = f"{self.shown_url}/chat/completions"
        hint = {
            401: "the server refused the API key: check OPENAI_API_KEY",
            403: "the API key may not use this model or endpoint",
            404: f"check that the base URL ends in /v1 and that the server has model {self.model!r}",
        }.get(code, "the server rejected the request")
        return LabelError(f"HTTP {code} from {where}: {hint}{self._server_says(resp)}")

    def _content(self, resp: httpx.Response) -> str | None:
        try:
            message = resp.json()["choices"][0]["message"]
        except (ValueError, KeyError, IndexError, TypeError):
            raise LabelError(
                f"{self.shown_url} did not answer like a chat-completions API: "
                f"{self._redact(resp.text[:80])!r}"
            ) from None
        content = message.get("content") if isinstance(message, dict) else None
        if not content and isinstance(message, dict) and message.get("refusal"):
            raise LabelError(f"the model refused: {self._redact(str(message['refusal'])[:120])}")
        return content if isinstance(content, str) else None


@label_sources.register("openai")
def _openai(
    params: Any,
    *,
    client: httpx.Client | None = None,
    api_key: str | None = None,
    progress: Any = None,
) -> OpenAISource:
    return OpenAISource(
        model=params.model,
        base_url=params.base_url,
        api_key=api_key,
        client=client,
        timeout_s=params.timeout_s,
        retries=params.retries,
        backoff_s=params.backoff_s,
    )
