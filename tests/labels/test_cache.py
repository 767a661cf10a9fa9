from __future__ import annotations

import json
import logging
from pathlib import Path

import httpx
import pytest

from lmpath.labels import cache, get_labels
from lmpath.params import LabelParams
from lmpath.types import Label, LabelSet
from tests.labels.llm_server import LLMServer, chat

ANSWER = json.dumps({"labels": [{"label": "road", "weight": 0.8, "rationale": "r"}]})


def test_round_trip(tmp_path: Path) -> None:
    ls = LabelSet("car", (Label("road", 0.5, "why"), Label("lawn", 1.0, "")), "openai:m@u")
    path = cache.store(tmp_path, "k", ls, 4)
    assert path.parent == tmp_path and path.suffix == ".json"
    got = cache.load(tmp_path, "k", "car", 4)
    assert got is not None
    assert got.labels == ls.labels and got.source == "cache:openai:m@u"
    assert cache.load(tmp_path, "other", "car", 4) is None
    assert cache.load(tmp_path, "k", "car", 3) is None


def test_corrupt_file_is_ignored_with_a_warning(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    cache.cache_file(tmp_path, "k", "car", 4).write_text("{not json")
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        assert cache.load(tmp_path, "k", "car", 4) is None
    assert "unreadable label cache" in caplog.text


def test_get_labels_second_call_is_served_from_the_cache(
    llm_server: LLMServer, tmp_path: Path
) -> None:
    llm_server.script = [chat(ANSWER), chat(ANSWER)]
    params = LabelParams(llm="openai", base_url=llm_server.url, cache_dir=str(tmp_path))
    with httpx.Client() as client:
        first = get_labels("Car", params, client=client)
        second = get_labels("car", params, client=client)
        assert len(llm_server.seen) == 1
        assert first.source.startswith("openai:") and second.source == f"cache:{first.source}"
        assert second.labels == first.labels
        # Another model is another key: asked afresh.
        get_labels("car", LabelParams(**{**params.__dict__, "model": "other"}), client=client)
    assert len(llm_server.seen) == 2
    assert len(list(tmp_path.iterdir())) == 2


def test_no_cache_dir_means_no_files(llm_server: LLMServer, tmp_path: Path) -> None:
    llm_server.script = [chat(ANSWER), chat(ANSWER)]
    params = LabelParams(llm="openai", base_url=llm_server.url)
    with httpx.Client() as client:
        get_labels("car", params, client=client)
        get_labels("car", params, client=client)
    assert len(llm_server.seen) == 2
