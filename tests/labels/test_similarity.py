from __future__ import annotations

import logging

import numpy as np
import pytest

from lmpath.errors import ConfigError, MissingDependencyError
from lmpath.labels.similarity import (
    EmbeddingMatcher,
    StringMatcher,
    resolve_matcher,
    string_similarity,
)

INDEX = (("car", "car"), ("automobile", "car"), ("kayak", "kayak"), ("van", "van"))


def _missing() -> object:
    raise ImportError("No module named 'torch'")


def test_auto_falls_back_to_string_and_says_so_at_info(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.INFO, logger="lmpath"):
        m = resolve_matcher("auto", loader=_missing)
    assert isinstance(m, StringMatcher)
    assert "matching targets by spelling" in caplog.text
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING]


def test_explicit_embedding_fails_with_install_command() -> None:
    with pytest.raises(MissingDependencyError, match=r"pip install 'lmpath\[embed\]'"):
        resolve_matcher("embedding", loader=_missing)


def test_string_choice_never_loads_a_model() -> None:
    def boom() -> object:
        raise AssertionError("loaded")

    assert isinstance(resolve_matcher("string", loader=boom), StringMatcher)


def test_unknown_similarity_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="'fuzzy'"):
        resolve_matcher("fuzzy")


def test_string_matcher_one_neighbour_per_target_best_first() -> None:
    got = StringMatcher().nearest("automobiles", INDEX)
    assert got[0].target == "car"
    assert got[0].phrase == "automobile"
    assert len({nb.target for nb in got}) == len(got) == 3
    assert [nb.score for nb in got] == sorted((nb.score for nb in got), reverse=True)


def test_string_similarity_bounds() -> None:
    for a, b in [("x", "kayak"), ("minivan", "van"), ("tent", "tents")]:
        assert 0.0 <= string_similarity(a, b) <= 1.0
    assert string_similarity("tent", "tents") > string_similarity("tent", "kayak")


class FakeModel:
    """Embeds by character histogram: enough to test the matcher's bookkeeping."""

    def __init__(self) -> None:
        self.calls: list[list[str]] = []

    def encode(self, texts: list[str], **kw: object) -> np.ndarray:
        self.calls.append(list(texts))
        out = np.zeros((len(texts), 26))
        for i, t in enumerate(texts):
            for ch in t:
                if "a" <= ch <= "z":
                    out[i, ord(ch) - 97] += 1
        return out / np.linalg.norm(out, axis=1, keepdims=True)


def test_embedding_matcher_embeds_the_index_once() -> None:
    model = FakeModel()
    m = EmbeddingMatcher(model)
    m.nearest("kayaks", INDEX)
    m.nearest("vans", INDEX)
    assert len(model.calls) == 3  # index once, then one call per query
    assert len(model.calls[0]) == len(INDEX)
    assert m.nearest("kayak", INDEX)[0].target == "kayak"


def test_real_model_ranks_by_meaning(embedding_matcher: EmbeddingMatcher) -> None:
    got = embedding_matcher.nearest("puppy", (("dog", "dog"), ("car", "car"), ("lake", "lake")))
    assert got[0].target == "dog"
    assert got[0].score > got[1].score


def test_embedding_runs_on_one_torch_thread_and_restores_the_count() -> None:
    torch = pytest.importorskip("torch")
    seen: list[int] = []

    class Recorder(FakeModel):
        def encode(self, texts: list[str], **kw: object) -> np.ndarray:
            seen.append(torch.get_num_threads())
            return super().encode(texts, **kw)

    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        EmbeddingMatcher(Recorder()).nearest("kayak", INDEX)
        assert seen == [1, 1]
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)
