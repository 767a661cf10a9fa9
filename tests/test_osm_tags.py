from __future__ import annotations

import pytest

from lmpath.osm_tags import MAX_TAGS, clean_tags, parse_tag


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("amenity=parking", ("amenity", ("parking",))),
        ("  Highway = path|Footway ", ("highway", ("path", "footway"))),
        ("building", ("building", ())),
        ("colour=red", None),  # not a key of mapped overhead features
        ("amenity=", None),
        ("amenity=parking lot", None),  # values have no spaces
        ('amenity="parking"', None),
    ],
)
def test_parse_tag(text: str, expected: tuple[str, tuple[str, ...]] | None) -> None:
    assert parse_tag(text) == expected


def test_clean_tags_keeps_valid_dedupes_and_bounds() -> None:
    kept, dropped = clean_tags(["leisure=marina", "LEISURE=marina", 7, "x=y"])
    assert kept == ("leisure=marina",) and dropped == ("7", "x=y")
    many = [f"amenity=v{i}" for i in range(MAX_TAGS + 3)]
    kept, dropped = clean_tags(many)
    assert len(kept) == MAX_TAGS and len(dropped) == 3
