from __future__ import annotations

from pathlib import Path

from lmpath.params import Params

EXAMPLE = Path(__file__).resolve().parents[1] / "docs" / "params.example.toml"


def test_documented_example_loads() -> None:
    p = Params.from_toml(EXAMPLE)
    assert (
        p.survey.camera == "dji-mavic-3e"
        and p.prior.overlap == 0.75
        and p.planner.name == "min-time"
    )
