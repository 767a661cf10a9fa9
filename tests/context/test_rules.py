from __future__ import annotations

import pytest

from lmpath.context.rules import RULES, TagFilter, line_width_m, missing_rules, rule_for, tag_keys
from lmpath.vocabulary import LABEL_CLASSES


def test_every_vocabulary_label_has_a_rule_with_filters() -> None:
    assert missing_rules() == ()
    assert set(RULES) == set(LABEL_CLASSES)
    assert all(r.filters for r in RULES.values())


def test_plural_and_case_find_the_rule_and_unknown_is_none() -> None:
    assert rule_for("Parking-Lots") is RULES["parking lot"]
    assert rule_for("volcano") is None


@pytest.mark.parametrize(
    ("tags", "kind", "label", "expected"),
    [
        ({"amenity": "parking"}, "area", "parking lot", True),
        ({"amenity": "parking"}, "line", "parking lot", False),  # wrong geometry kind
        ({"amenity": "bench"}, "area", "parking lot", False),
        ({"building": "yes"}, "area", "building", True),  # any value
        ({"highway": "path"}, "line", "trail", True),
        ({"highway": "residential"}, "line", "trail", False),
        ({"label": "Trails"}, "line", "trail", True),  # a vector file's own label
    ],
)
def test_rule_matching(tags: dict[str, str], kind: str, label: str, expected: bool) -> None:
    rule = rule_for(label)
    assert rule is not None and rule.matches(tags, kind) is expected


def test_filter_text_round_trips_and_bad_text_fails() -> None:
    for text in ("line:highway=path|footway", "area:building", "point:amenity=parking"):
        assert TagFilter.parse(text).text == text
    with pytest.raises(ValueError, match="bad tag filter"):
        TagFilter.parse("volume:highway=path")


def test_line_widths_follow_width_then_lanes_then_class() -> None:
    assert line_width_m({"highway": "residential", "width": "5.5"}) == 5.5
    assert line_width_m({"highway": "residential", "width": "wide", "lanes": "4"}) == 14.0
    assert line_width_m({"road_type": "5", "lane_number": "2"}) == 7.0  # SpaceNet attributes
    assert line_width_m({"highway": "motorway"}) > line_width_m({"highway": "residential"})
    assert line_width_m({"highway": "footway"}) == 2.0
    assert line_width_m({"waterway": "river"}) == 20.0
    assert line_width_m({}) == 3.0


def test_near_and_edge_rules() -> None:
    assert RULES["trail"].near_m == 30.0 and RULES["marina"].near_m > 0
    assert RULES["forest edge"].edge_m > 0 and RULES["forest"].edge_m == 0


def test_tag_keys_are_what_the_rules_read() -> None:
    keys = tag_keys([RULES["parking lot"], RULES["trail"]])
    assert keys == ("amenity", "highway")
