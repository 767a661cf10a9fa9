"""Target words -> profiles; find-location shares -> context labels."""

from __future__ import annotations

import pytest

from lmpath.subjects import find_labels, get_profile, profile_for_target
from lmpath.vocabulary import LABEL_CLASSES


@pytest.mark.parametrize(
    ("target", "profile"),
    [
        ("lost hiker", "hiker"),
        ("missing child", "child"),
        ("person with dementia", "dementia"),
        ("Lost Mountain-Biker", "mountain-biker"),
        ("missing toddler", "child-1-3"),
        ("car", None),
        ("person", None),
        ("bike rack", None),
    ],
)
def test_target_word_maps_to_profile(target: str, profile: str | None) -> None:
    assert profile_for_target(target) == profile


def test_find_labels_are_in_the_vocabulary_and_weighted_by_share() -> None:
    labels = find_labels(get_profile("hiker").find_shares())
    assert labels.names[0] == "trail" and labels.labels[0].weight == 1.0
    assert all(name in LABEL_CLASSES for name in labels.names)
    w = dict(zip(labels.names, labels.weights, strict=True))
    assert w["shrubland"] == pytest.approx((0.02 + 0.03) / 0.25)  # brush and scrub add up
    assert w["field"] > w["woodland"] > w["rocky terrain"]
