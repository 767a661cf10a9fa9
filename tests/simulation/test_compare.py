from __future__ import annotations

import json

import numpy as np
import pytest

from lmpath.errors import SimulationError
from lmpath.simulation.compare import compare
from lmpath.simulation.simulate import SimResult


def result(name: str, times: list[float], mission: float) -> SimResult:
    t = np.array(times)
    return SimResult(name, t, t * 10, mission)


def test_compare_scores_every_planner_against_the_baseline() -> None:
    res = {
        "min-time": result("min-time", [1.0, 2.0, 9.0, np.inf], 50.0),
        "coverage-tsp": result("coverage-tsp", [4.0, 2.0, 3.0, 8.0], 40.0),
    }
    c = compare(res, baseline="coverage-tsp", n_boot=200)
    mt = c.score("min-time")
    assert c.horizon_s == 50.0  # the longest mission
    assert mt.win.wins == 1 and mt.win.ties == 1 and mt.win.losses == 2
    assert mt.stats.found_fraction == 0.75
    assert mt.stats.penalised_mean_s == pytest.approx((1 + 2 + 9 + 50) / 4)
    assert c.score("coverage-tsp").win.rate == 0.0  # never strictly sooner than itself
    d = c.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["baseline"] == "coverage-tsp"
    rec = d["planners"]["min-time"]
    for key in ("mean_time_s", "median_time_s", "p90_time_s", "found_fraction"):
        assert key in rec
    assert rec["win_rate_vs_baseline"] == 0.25
    assert rec["mean_time_s"] == pytest.approx(4.0)


def test_compare_is_seeded() -> None:
    rng = np.random.default_rng(0)
    res = {n: result(n, list(rng.exponential(5, 100)), 100.0) for n in ("a", "b")}
    assert (
        compare(res, baseline="b", seed=4).to_dict() == compare(res, baseline="b", seed=4).to_dict()
    )


def test_compare_rejects_missing_baseline_and_unpaired_targets() -> None:
    res = {"a": result("a", [1.0], 1.0), "b": result("b", [1.0, 2.0], 2.0)}
    with pytest.raises(SimulationError, match="baseline 'c'"):
        compare(res, baseline="c")
    with pytest.raises(SimulationError, match="different target sets"):
        compare(res, baseline="b")
    with pytest.raises(SimulationError, match="no simulation result"):
        compare({"a": res["a"]}, baseline="a", n_boot=0).score("zz")


def test_public_exports_resolve() -> None:
    import lmpath.report
    import lmpath.simulation

    for mod in (lmpath.simulation, lmpath.report):
        for name in mod.__all__:
            assert getattr(mod, name) is not None
    assert "simulate" in lmpath.simulation.__all__ and "write_report" in lmpath.report.__all__
