from __future__ import annotations

import logging

import pytest

from lmpath.errors import LabelError
from lmpath.labels.similarity import EmbeddingMatcher, StringMatcher
from lmpath.labels.table import OfflineSource, load_table, parse_table
from lmpath.vocabulary import LABEL_CLASSES, classes_for

# The targets the issue names; every one must be in the table.
NAMED = [
    "car",
    "truck",
    "person",
    "hiker",
    "child",
    "boat",
    "kayak",
    "bicycle",
    "tent",
    "dog",
    "cow",
    "horse",
    "deer",
    "aircraft",
    "drone",
    "backpack",
    "building",
]


def test_table_covers_at_least_40_targets_including_the_named_ones() -> None:
    table = load_table()
    assert len(table.targets) >= 40
    assert set(NAMED) <= set(table.targets)


def test_every_label_is_served_by_the_offline_vocabulary() -> None:
    for target, labels in load_table().targets.items():
        for lab in labels:
            assert lab.label in LABEL_CLASSES, (target, lab.label)
            assert classes_for(lab.label), (target, lab.label)


def test_entries_are_well_formed() -> None:
    for target, labels in load_table().targets.items():
        names = [lab.label for lab in labels]
        assert 3 <= len(labels) <= 6, target
        assert len(set(names)) == len(names), target
        weights = [lab.weight for lab in labels]
        assert weights == sorted(weights, reverse=True), target
        assert all(0 < w <= 1 for w in weights) and all(lab.rationale for lab in labels)


def test_aliases_point_to_targets() -> None:
    table = load_table()
    assert table.aliases
    assert set(table.aliases.values()) <= set(table.targets)


@pytest.mark.parametrize(
    ("text", "entry"),
    [("car", "car"), ("Cars", "car"), ("a kayak", "kayak"), ("buses", "bus"), ("people", "person")],
)
def test_lookup_normalises(text: str, entry: str) -> None:
    assert load_table().lookup(text) == entry


def test_table_hit_is_exact_and_truncated() -> None:
    src = OfflineSource(StringMatcher())
    got = src.labels("car", 2)
    assert got.source == "offline"
    assert got.names == ("parking lot", "road")
    assert got.labels == load_table().targets["car"][:2]


def test_parse_table_rejects_labels_outside_the_vocabulary() -> None:
    bad = {"targets": {"car": [["volcano", 0.5, "why not"]]}}
    with pytest.raises(LabelError, match="volcano"):
        parse_table(bad, source="mytable.json")


def test_parse_table_rejects_dangling_alias_and_bad_rows() -> None:
    with pytest.raises(LabelError, match="aliases"):
        parse_table({"targets": {"car": [["road", 0.5, "x"]]}, "aliases": {"auto": "lorry"}})
    with pytest.raises(LabelError, match="bad label row"):
        parse_table({"targets": {"car": [["road", 5.0, "x"]]}})
    with pytest.raises(LabelError, match="malformed"):
        parse_table({"no": "targets"})


CAR_LIKE = set(load_table().targets["car"][:4])
KAYAK_LIKE = {lab.label for lab in load_table().targets["kayak"]}


def _overlap(names: tuple[str, ...], target: str) -> int:
    return len(set(names) & {lab.label for lab in load_table().targets[target]})


def test_embedding_minivan_is_like_car(embedding_matcher: EmbeddingMatcher) -> None:
    got = OfflineSource(embedding_matcher).labels("minivan", 4)
    assert got.source.startswith("offline:nearest=")
    assert _overlap(got.names, "car") >= 3
    assert got.names[0] in {"parking lot", "road"}


def test_embedding_canoe_is_like_kayak(embedding_matcher: EmbeddingMatcher) -> None:
    got = OfflineSource(embedding_matcher).labels("canoe", 4)
    assert "kayak" in got.source.removeprefix("offline:nearest=").split(",")
    assert _overlap(got.names, "kayak") >= 3
    # Every label is a water or waterside region.
    assert all(classes_for(n) and 6 in {int(c) for c in classes_for(n) or ()} for n in got.names)


def test_string_fallback_minivan_is_like_car() -> None:
    got = OfflineSource(StringMatcher()).labels("minivan", 4)
    assert got.source == "offline:nearest=van"
    assert _overlap(got.names, "car") >= 3


def test_string_fallback_finds_a_kayak_by_spelling() -> None:
    got = OfflineSource(StringMatcher()).labels("sea kayak", 4)
    assert got.source.split("=")[1].split(",")[0] == "kayak"
    assert _overlap(got.names, "kayak") >= 3


def test_weak_match_is_a_warning_of_the_label_set(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.INFO, logger="lmpath"):
        got = OfflineSource(StringMatcher()).labels("qwertyuiop", 3)
    assert len(got.labels) == 3
    (warning,) = got.warnings  # carried to summary.json and the report, not only to the log
    assert "no close match for the target 'qwertyuiop'" in warning and "--labels" in warning
    assert warning in caplog.text
    assert OfflineSource(StringMatcher()).labels("car", 3).warnings == ()


@pytest.mark.parametrize("target", ["qqqq", "x" * 80, "1234"])
def test_a_target_nothing_matches_is_an_error(target: str) -> None:
    with pytest.raises(LabelError, match="nothing in the offline label table matches"):
        OfflineSource(StringMatcher()).labels(target, 3)


def test_blended_weights_stay_in_range_and_sorted() -> None:
    got = OfflineSource(StringMatcher()).labels("minibus", 6)
    assert 1 <= len(got.labels) <= 6
    w = list(got.weights)
    assert w == sorted(w, reverse=True) and all(0 < x <= 1 for x in w)


class _Bars:
    """A progress factory that records the bars it made and whether each was closed."""

    def __init__(self) -> None:
        self.made: list[tuple[int | None, str]] = []
        self.closed = 0

    def __call__(self, total: int | None, desc: str) -> _Bars:
        self.made.append((total, desc))
        return self

    def update(self, n: int = 1) -> None:
        pass

    def set_postfix_str(self, s: str) -> None:
        pass

    def close(self) -> None:
        self.closed += 1


def test_the_model_load_for_an_unseen_word_shows_a_bar(monkeypatch: pytest.MonkeyPatch) -> None:
    import lmpath.labels.table as table_mod

    loads: list[str] = []

    def fake_resolve(similarity: str) -> StringMatcher:
        loads.append(similarity)
        return StringMatcher()

    monkeypatch.setattr(table_mod, "resolve_matcher", fake_resolve)
    bars = _Bars()
    src = table_mod.OfflineSource(progress=bars)
    assert src.labels("car", 2).source == "offline"  # a table word: no model, no bar
    assert bars.made == [] and loads == []
    assert src.labels("carr", 2).source == "offline:nearest=car"  # unseen: the matcher loads
    src.labels("hikerr", 2)  # the matcher is kept: one load, one bar
    assert loads == ["auto"]
    assert bars.made == [(None, "loading the word-matching model")] and bars.closed == 1


def test_string_matching_loads_nothing_and_shows_no_bar() -> None:
    bars = _Bars()
    src = OfflineSource(similarity="string", progress=bars)
    assert src.labels("carr", 2).source == "offline:nearest=car"
    assert bars.made == []
