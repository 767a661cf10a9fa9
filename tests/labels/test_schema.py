from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lmpath.errors import LabelError
from lmpath.labels.schema import (
    MAX_LABEL_CHARS,
    MAX_RATIONALE_CHARS,
    MIN_WEIGHT,
    extract_json,
    parse_answer,
)


def answer(*items: object) -> str:
    return json.dumps({"labels": list(items)})


def test_normalised_and_deduplicated_keeping_the_higher_weight() -> None:
    got = parse_answer(
        answer(
            {"label": " Parking-Lot. ", "weight": 0.4, "rationale": "a"},
            {"label": "road", "weight": 0.6, "rationale": "b"},
            {"label": "parking lot", "weight": 0.8, "rationale": "c"},
        ),
        target="car",
        n=5,
    )
    assert [(lab.label, lab.weight) for lab in got] == [("parking lot", 0.8), ("road", 0.6)]


def test_weights_are_clipped_into_the_unit_interval() -> None:
    got = parse_answer(
        answer({"label": "road", "weight": 1.7}, {"label": "lawn", "weight": -0.2}),
        target="car",
        n=5,
    )
    assert [lab.weight for lab in got] == [1.0, MIN_WEIGHT]


def test_percent_weights_are_rescaled() -> None:
    got = parse_answer(
        answer({"label": "road", "weight": 90}, {"label": "lawn", "weight": "35"}),
        target="car",
        n=5,
    )
    assert [lab.weight for lab in got] == pytest.approx([0.9, 0.35])


def test_too_long_and_empty_labels_are_dropped_and_the_target_itself_too() -> None:
    got = parse_answer(
        answer(
            {"label": "x" * 60},
            {"label": "the area right next to the big old red barn"},
            {"label": "  "},
            {"label": "Cars"},
            {"label": "field", "weight": "NaN"},
            {"label": "meadow", "weight": 0.5, "rationale": "r" * 500 + "\x00"},
        ),
        target="car",
        n=5,
    )
    assert [lab.label for lab in got] == ["meadow"]
    assert len(got[0].rationale) == MAX_RATIONALE_CHARS and "\x00" not in got[0].rationale


def test_sorted_by_weight_and_truncated_to_n() -> None:
    got = parse_answer(
        answer(*({"label": f"region {i}", "weight": i / 10} for i in range(1, 9))), target="x", n=3
    )
    assert [lab.label for lab in got] == ["region 8", "region 7", "region 6"]


def test_tolerated_shapes() -> None:
    assert parse_answer('["road", "lawn"]', target="car", n=3)[0].weight == 1.0
    got = parse_answer('{"regions": [{"label": "road", "weight": 0.3}]}', target="car", n=3)
    assert got[0].label == "road" and got[0].weight == 0.3


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "empty answer"),
        ("I think parking lots.", "not valid JSON"),
        ('{"labels": []}', "no list of labels|no usable label"),
        ('{"labels": [{"label": "car"}]}', "no usable label"),
        ('{"labels": "road"}', "no list of labels"),
        ("42", "no list of labels"),
    ],
)
def test_unusable_answers(text: str, match: str) -> None:
    with pytest.raises(LabelError, match=match):
        parse_answer(text, target="car", n=3)


def test_extract_json_skips_non_json_braces() -> None:
    text = 'Use {curly} words? Answer: {"labels": [{"label": "road"}]} done'
    assert extract_json(text) == {"labels": [{"label": "road"}]}


label_text = st.text(min_size=0, max_size=70)
weights = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 500))
items = st.fixed_dictionaries(
    {"label": label_text, "weight": weights, "rationale": st.text(max_size=300)}
)


@settings(max_examples=200, deadline=None)
@given(st.lists(items, max_size=12), st.integers(1, 12))
def test_any_answer_gives_valid_labels_or_a_label_error(
    rows: list[dict[str, object]], n: int
) -> None:
    try:
        got = parse_answer(json.dumps({"labels": rows}), target="car", n=n)
    except LabelError:
        return
    names = [lab.label for lab in got]
    assert 1 <= len(got) <= n and len(set(names)) == len(names)
    assert all(0 < lab.weight <= 1 for lab in got)
    assert all(0 < len(x) <= MAX_LABEL_CHARS and x == x.strip() and x != "car" for x in names)
    assert all(len(lab.rationale) <= MAX_RATIONALE_CHARS for lab in got)
    assert [lab.weight for lab in got] == sorted((lab.weight for lab in got), reverse=True)
