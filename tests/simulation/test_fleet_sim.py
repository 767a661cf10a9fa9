from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import SimulationError
from lmpath.simulation.fleet_sim import simulate_fleet
from lmpath.simulation.simulate import simulate
from lmpath.types import Route


def _route(points: list[tuple[float, float]]) -> Route:
    path = np.vstack([[0, 0], points, [0, 0]]).astype(float)
    flags = np.r_[False, [True] * len(points), False]
    return Route("r", np.arange(len(points)), path, flags, np.zeros(len(points)), 0.0, 0.0)


def test_one_mission_at_time_zero_is_the_single_route_simulator() -> None:
    rng = np.random.default_rng(0)
    r = _route([(x, y) for x in range(10, 200, 20) for y in (10, 30, 50)])
    targets = rng.uniform(0, 200, (500, 2))
    kw = {"speed_m_s": 8.0, "footprint_m": (20.0, 20.0), "dwell_s": 1.0, "p_detect": 0.7, "rng": 3}
    a = simulate(r, targets, **kw)  # type: ignore[arg-type]
    b = simulate_fleet([(r, 0.0)], targets, **kw)  # type: ignore[arg-type]
    assert np.array_equal(a.times_s, b.times_s)
    assert a.mission_s == pytest.approx(b.mission_s)


def test_looks_from_all_missions_count_in_time_order() -> None:
    a = _route([(10, 0)])  # photo at t = 1
    b = _route([(0, 30), (10, 0)])  # second photo of (10, 0) at 3 + 100 + sqrt(1000)/10
    n = 2000
    targets = np.tile([[10.0, 0.0]], (n, 1))
    res = simulate_fleet(
        [(b, 100.0), (a, 0.0)], targets, speed_m_s=10, footprint_m=(4, 4), p_detect=0.5, rng=9
    )
    need = np.random.default_rng(9).geometric(0.5, size=n)
    t2 = 100.0 + 3.0 + np.hypot(10, 30) / 10
    want = np.where(need == 1, 1.0, np.where(need == 2, t2, np.inf))
    assert np.allclose(res.times_s, want)
    assert res.mission_s == pytest.approx(100 + (30 + np.hypot(10, 30) + 10) / 10)


def test_no_missions_is_an_error() -> None:
    with pytest.raises(SimulationError, match="no missions"):
        simulate_fleet([], np.zeros((1, 2)), speed_m_s=1, footprint_m=(1, 1))
