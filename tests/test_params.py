from __future__ import annotations

from pathlib import Path

import pytest

from lmpath.errors import ConfigError
from lmpath.params import Params


def test_empty_toml_gives_defaults() -> None:
    assert Params.from_toml_text("") == Params()


def test_full_toml_roundtrip(tmp_path: Path) -> None:
    f = tmp_path / "p.toml"
    f.write_text(
        "[survey]\naltitude_m = 80\nspeed_m_s = 12\n"
        "[planner]\nname = 'budget'\nbudget_m = 3000\nseed = 7\n"
        "[labels]\noverride = ['road', 'parking lot']\n"
        "[prior]\nwindow_m = 50\noverlap = 0.5\n"
    )
    p = Params.from_toml(f)
    assert p.survey.altitude_m == 80
    assert p.planner.name == "budget" and p.planner.budget_m == 3000 and p.planner.seed == 7
    assert p.labels.override == ("road", "parking lot")
    assert p.prior.window_m == 50


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[nope]\n", "unknown section"),
        ("[planner]\nnam = 'x'\n", "unknown key"),
        ("[survey]\naltitude_m = -1\n", "altitude_m"),
        ("[prior]\noverlap = 1.0\n", "overlap"),
        ("[prior]\nuniform_share = 1.0\n", "uniform_share"),
        ("[planner\n", "not valid TOML"),
    ],
)
def test_bad_toml_is_config_error(text: str, needle: str) -> None:
    with pytest.raises(ConfigError, match=needle):
        Params.from_toml_text(text, source="x.toml")


def test_missing_file_names_it(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"missing\.toml"):
        Params.from_toml(tmp_path / "missing.toml")


def test_replace_ignores_none() -> None:
    p = Params().replace("survey", altitude_m=None, speed_m_s=5.0)
    assert p.survey.speed_m_s == 5.0 and p.survey.altitude_m == Params().survey.altitude_m


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[planner]\nseed = 1.5\n", "[planner] seed must be an integer, got 1.5"),
        ("[survey]\naltitude_m = 'high'\n", "[survey] altitude_m must be a number, got 'high'"),
        ("[survey]\naltitude_m = true\n", "[survey] altitude_m must be a number, got True"),
        ("[labels]\noverride = 'parking lot'\n", "[labels] override must be a list of strings"),
        ("[labels]\noverride = ['road', 3]\n", "[labels] override must be a list of strings"),
        ("[imagery]\noffline = 1\n", "[imagery] offline must be true or false"),
        ("[imagery]\nzoom = 17.0\n", "[imagery] zoom must be an integer"),
        ("[planner]\nbudget_m = '100'\n", "[planner] budget_m must be a number"),
        ("[planner]\nname = 3\n", "[planner] name must be a string"),
    ],
)
def test_config_types_are_checked_at_load(tmp_path: Path, text: str, needle: str) -> None:
    f = tmp_path / "p.toml"
    f.write_text(text)
    with pytest.raises(ConfigError) as info:
        Params.from_toml(f)
    assert str(info.value).startswith(f"{f}: {needle}")


def test_integers_are_numbers_and_replace_checks_types() -> None:
    assert Params.from_toml_text("[survey]\naltitude_m = 50\n").survey.altitude_m == 50
    with pytest.raises(ConfigError, match=r"\[planner\] seed must be an integer"):
        Params().replace("planner", seed=1.5)
