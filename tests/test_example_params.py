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


def test_every_key_is_documented_in_the_example() -> None:
    import dataclasses
    import re

    text = EXAMPLE.read_text()
    missing = []
    for table in dataclasses.fields(Params):
        m = re.search(rf"^\[{table.name}\][^\n]*\n(.*?)(?=^\[|\Z)", text, re.S | re.M)
        body = m.group(1) if m else ""
        for key in dataclasses.fields(getattr(Params(), table.name)):
            if not re.search(rf"^(# )?{key.name} =", body, re.M):  # set, or shown commented out
                missing.append(f"[{table.name}] {key.name}")
    assert not missing, missing
