"""Subject profiles: the registry, the protocol, bad settings."""

from __future__ import annotations

import pytest

from lmpath.errors import ConfigError
from lmpath.subjects import SubjectProfile, get_profile, subject_profiles


def test_registry_holds_the_issue_categories() -> None:
    for name in (
        "hiker",
        "hunter",
        "child",
        "child-1-3",
        "child-13-15",
        "dementia",
        "despondent",
        "autistic",
        "mountain-biker",
        "climber",
        "vehicle",
        "atv",
    ):
        assert name in subject_profiles
        assert isinstance(get_profile(name), SubjectProfile)


def test_profiles_give_km_rings_and_shares() -> None:
    dry = get_profile("hiker").ring("mountainous", "dry")
    assert dry.source == "hiker/dry/mountainous"
    assert dry.quartiles_km == pytest.approx((1.6, 3.2, 6.4, 19.2), abs=0.05)
    assert get_profile("Child").ring("flat", "urban").source == "child-4-6/urban/*"
    assert (
        max(get_profile("dementia").find_shares(), key=get_profile("hiker").find_shares().get)
        == "linear"
    )


def test_unknown_profile_and_settings_are_config_errors() -> None:
    with pytest.raises(ConfigError, match="hiker"):
        get_profile("astronaut")
    with pytest.raises(ConfigError, match="terrain"):
        get_profile("hiker").ring("hilly", "dry")
    with pytest.raises(ConfigError, match="eco-region"):
        get_profile("hiker").ring("flat", "tropical")
