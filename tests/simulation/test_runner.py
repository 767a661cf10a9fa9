from __future__ import annotations

import pytest

from lmpath.errors import ConfigError
from lmpath.params import Params
from lmpath.planning import planners
from lmpath.simulation.runner import (
    DEFAULT_BUDGET_SHARE,
    DEFAULT_KEEP_MASS,
    DEFAULT_PLANNERS,
    parse_planners,
    planner_settings,
    spread_note,
)


def test_parse_planners_puts_the_baseline_first_once() -> None:
    assert parse_planners("min-time,coverage-tsp,min-time", "coverage-tsp") == [
        "coverage-tsp",
        "min-time",
    ]
    default = parse_planners(None, "coverage-tsp")
    assert default[0] == "coverage-tsp"
    assert set(default) == {n for n in DEFAULT_PLANNERS if n in planners}


@pytest.mark.parametrize(
    ("text", "baseline"), [("min-time,nope", "coverage-tsp"), ("", "x"), ("min-time", "nope")]
)
def test_parse_planners_rejects_unknown_names(text: str, baseline: str) -> None:
    with pytest.raises(ConfigError):
        parse_planners(text, baseline)


def test_planner_settings_fill_only_what_is_missing() -> None:
    p = planner_settings(Params(), "threshold", None)
    assert p.planner.name == "threshold" and p.planner.keep_mass == DEFAULT_KEEP_MASS
    given = Params().replace("planner", threshold=0.01)
    assert planner_settings(given, "threshold", None).planner.keep_mass is None
    b = planner_settings(Params(), "budget", 1000.0)
    assert b.planner.budget_m == pytest.approx(DEFAULT_BUDGET_SHARE * 1000.0)
    assert planner_settings(Params(), "min-time", 1000.0).planner.budget_m is None


def test_spread_note_tells_broad_from_concentrated_priors() -> None:
    broad, sharp = spread_note(76.0, 98), spread_note(12.0, 98)
    assert "76 equally likely cells of 98" in broad and "broad" in broad
    assert "12 equally likely cells of 98" in sharp and "broad" not in sharp
