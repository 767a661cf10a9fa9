"""The ISRID tables: rows as published, MapScore's lookup rule, SAREnv's kilometre values."""

from __future__ import annotations

import itertools

import pytest

from lmpath.subjects.isrid import (
    DISTANCE_MILES,
    FIND_SHARES,
    ISRID_NAMES,
    KM_PER_MILE,
    distance_row,
)

# SAREnv sarenv/utils/lost_person_behavior.py (hiker, km): the reading of MapScore's table must match
SARENV_HIKER_KM = {
    ("temperate", "flat"): (0.6, 1.8, 3.2, 9.9),
    ("temperate", "mountainous"): (1.1, 3.1, 5.8, 18.3),
    ("dry", "flat"): (1.3, 2.1, 6.6, 13.1),
    ("dry", "mountainous"): (1.6, 3.2, 6.5, 19.3),
}


@pytest.mark.parametrize(("setting", "km"), SARENV_HIKER_KM.items())
def test_hiker_rows_equal_sarenv_kilometres(
    setting: tuple[str, str], km: tuple[float, ...]
) -> None:
    miles, _ = distance_row("hiker", *setting)
    assert [round(m * KM_PER_MILE, 1) for m in miles] == pytest.approx(km, abs=0.11)


def test_every_row_has_four_increasing_distances() -> None:
    for key, row in DISTANCE_MILES.items():
        assert len(row) == 4, key
        assert all(b > a > 0 for a, b in itertools.pairwise(row)), key


def test_lookup_falls_back_as_mapscore_does() -> None:
    assert distance_row("dementia", "dry", "flat")[1] == "dementia/dry/flat"
    assert distance_row("child-1-3", "dry", "mountainous")[1] == "child-1-3/dry/*"
    assert distance_row("camper", "temperate", "mountainous")[1] == "camper/*/mountainous"
    assert distance_row("hiker", "urban", "flat")[1] == "hiker/*/*"
    # a category without a table gets the "other" row
    assert distance_row("abduction", "dry", "flat")[1] == "other/*/*"


def test_issue_categories_have_tables() -> None:
    for cat in (
        "hiker",
        "hunter",
        "dementia",
        "despondent",
        "autistic",
        "mountain-biker",
        "climber",
        "atv",
        "child-1-3",
        "child-4-6",
        "child-7-9",
        "child-10-12",
        "child-13-15",
    ):
        assert (cat, "*", "*") in DISTANCE_MILES or any(k[0] == cat for k in DISTANCE_MILES)


def test_find_shares_and_names() -> None:
    assert sum(FIND_SHARES.values()) == pytest.approx(1.01)  # as SAREnv publishes them
    assert ISRID_NAMES["mental retardation"] == "intellectual-disability"
    assert all(v in {k[0] for k in DISTANCE_MILES} for v in ISRID_NAMES.values())
