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
