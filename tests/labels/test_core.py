from __future__ import annotations

import dataclasses

import pytest

import lmpath.labels as labels
from lmpath.errors import ConfigError, LabelError
from lmpath.labels import get_labels, label_sources, parse_override
from lmpath.params import LabelParams, Params
from lmpath.types import Label, LabelSet


def test_public_exports() -> None:
    assert set(labels.__all__) == {
        "LabelSource",
        "OfflineSource",
        "OpenAISource",
        "clean_target",
        "get_labels",
        "label_sources",
        "load_table",
        "parse_override",
    }
    assert "offline" in label_sources


def test_offline_default_needs_no_network_or_key() -> None:
    got = get_labels("truck", LabelParams())
    assert isinstance(got, LabelSet)
    assert got.source == "offline"
    assert len(got.labels) == LabelParams().n_labels
    assert got.target == "truck"


def test_n_labels_is_honoured() -> None:
    assert len(get_labels("hiker", LabelParams(n_labels=2)).labels) == 2


def test_override_wins_over_everything() -> None:
    params = LabelParams(llm="no-such-backend", override=("Parking-Lot", "road=0.4"))
    got = get_labels("car", params)
    assert got.source == "override"
    assert got.labels == (
        Label("parking lot", 1.0, "given by the user"),
        Label("road", 0.4, "given by the user"),
    )


@pytest.mark.parametrize("bad", [("road", " "), ("road=2",), ("road=x",), ("=0.5",)])
def test_bad_override_is_a_label_error(bad: tuple[str, ...]) -> None:
    with pytest.raises(LabelError, match="--labels"):
        parse_override(bad)


def test_override_duplicates_keep_the_first() -> None:
    got = parse_override(["road=0.3", "Road", "beach"])
    assert got.names == ("road", "beach") and got.labels[0].weight == 0.3


def test_unknown_backend_lists_the_choices() -> None:
    with pytest.raises(ConfigError, match="offline"):
        get_labels("car", LabelParams(llm="gpt"))


def test_offline_answers_are_never_cached(tmp_path: object) -> None:
    get_labels("car", LabelParams(cache_dir=str(tmp_path)))
    assert not list(tmp_path.iterdir())  # type: ignore[attr-defined]


def test_params_validation_and_toml() -> None:
    p = Params.from_toml_text("[labels]\nllm = 'openai'\nsimilarity = 'string'\nretries = 0\n")
    assert p.labels.similarity == "string" and p.labels.retries == 0
    for bad in ({"similarity": "fuzzy"}, {"retries": -1}, {"timeout_s": 0}, {"backoff_s": -1}):
        with pytest.raises(ConfigError):
            dataclasses.replace(LabelParams(), **bad)


def test_given_labels_need_no_match_in_the_table() -> None:
    from lmpath.labels import get_labels
    from lmpath.params import LabelParams

    got = get_labels("qqqq", LabelParams(override=("road",), similarity="string"))
    assert got.names == ("road",) and got.warnings == ()


def test_an_overlong_target_is_refused_by_the_offline_table() -> None:
    # issue 17: 10,000 characters of gibberish were capped to 80 and matched, exit 0
    target = "zq" * 5000
    with pytest.raises(LabelError, match=r"10,000 characters long.*--labels"):
        get_labels(target, LabelParams())
    given = get_labels(target, LabelParams(override=("road",)))  # --labels still wins
    assert given.names == ("road",)
    assert get_labels("red car " * 10, LabelParams()).source.startswith("offline")  # 79 chars
