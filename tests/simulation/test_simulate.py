from __future__ import annotations

import importlib
import itertools
import time

import numpy as np
import pytest

from lmpath.errors import SimulationError
from lmpath.simulation.simulate import simulate
from lmpath.types import Route

sim_mod = importlib.import_module("lmpath.simulation.simulate")


def make_route(waypoints: np.ndarray, launch: tuple[float, float] = (0.0, 0.0)) -> Route:
    """A route from launch through ``waypoints`` in order and back."""
    wp = np.asarray(waypoints, dtype=float)
    path = np.vstack([launch, wp, launch])
    flags = np.r_[False, np.ones(len(wp), bool), False]
    n = len(wp)
    return Route("hand", np.arange(n), path, flags, np.zeros(n), 0.0, 0.0)


def lattice_route(m_side: int, spacing: float) -> Route:
    """A boustrophedon over an m_side x m_side lattice."""
    rows = []
    for j in range(m_side):
        xs = np.arange(m_side) * spacing
        rows.append(np.column_stack([xs if j % 2 == 0 else xs[::-1], np.full(m_side, j * spacing)]))
    return make_route(np.vstack(rows) + spacing / 2)


def brute_force_waypoint(route: Route, q: np.ndarray, speed: float, half: tuple, dwell: float):
    """First photo that sees each target, by plain loops."""
    t = 0.0
    out = np.full(len(q), np.inf)
    path = route.path_xy
    for j in range(len(path)):
        if j > 0:
            t += np.hypot(*(path[j] - path[j - 1])) / speed
        if route.path_is_waypoint[j]:
            for i, p in enumerate(q):
                inside = abs(p[0] - path[j, 0]) <= half[0] and abs(p[1] - path[j, 1]) <= half[1]
                if inside and not np.isfinite(out[i]):
                    out[i] = t
            t += dwell
    return out


def test_times_and_distances_by_hand() -> None:
    r = make_route([[10.0, 0.0], [10.0, 20.0]])
    q = np.array([[10.0, 1.0], [11.0, 19.0], [100.0, 100.0]])
    res = simulate(r, q, speed_m_s=5.0, footprint_m=(4.0, 4.0), dwell_s=2.0)
    # 10 m at 5 m/s = 2 s; then 2 s dwell and 20 m more = 4 s.
    assert res.times_s[:2].tolist() == [2.0, 8.0]
    assert res.distance_m[:2].tolist() == [10.0, 30.0]
    assert np.isinf(res.times_s[2]) and np.isinf(res.distance_m[2])
    assert res.found.tolist() == [True, True, False]
    assert res.n_targets == 3
    # Mission: 10 + 20 + hypot(10, 20) metres, plus two dwells.
    assert res.mission_s == pytest.approx((30 + np.hypot(10, 20)) / 5.0 + 4.0)


def test_footprint_along_the_lines_and_across_them() -> None:
    r = make_route([[0.0, 0.0]], launch=(-50.0, 0.0))
    q = np.array([[2.4, 0.0], [0.0, 2.4], [0.0, 4.9], [4.9, 0.0], [0.0, 5.1]])
    # Lines run east (angle 0): along = x (5 m), across = y (10 m).
    res = simulate(r, q, speed_m_s=10.0, footprint_m=(10.0, 5.0))
    assert res.found.tolist() == [True, True, True, False, False]
    # Lines running north: the rectangle turns with them.
    north = simulate(r, q, speed_m_s=10.0, footprint_m=(10.0, 5.0), line_angle_rad=np.pi / 2)
    assert north.found.tolist() == [True, True, False, True, False]


def test_rotated_lines_equal_rotating_the_world() -> None:
    rng = np.random.default_rng(9)
    wp, q = rng.uniform(0, 100, (20, 2)), rng.uniform(0, 100, (400, 2))
    ang = 0.6
    rot = np.array(
        [[np.cos(ang), np.sin(ang)], [-np.sin(ang), np.cos(ang)]]
    )  # x @ rot turns by ang
    kw = {"speed_m_s": 4.0, "footprint_m": (12.0, 7.0), "mode": "sweep"}
    plain = simulate(make_route(wp), q, **kw)
    turned = simulate(make_route(wp @ rot), q @ rot, line_angle_rad=ang, **kw)
    np.testing.assert_allclose(turned.times_s, plain.times_s)
    assert plain.found.any() and not plain.found.all()


def test_matches_brute_force_on_random_route() -> None:
    rng = np.random.default_rng(3)
    r = make_route(rng.uniform(0, 200, (60, 2)))
    q = rng.uniform(0, 200, (300, 2))
    res = simulate(r, q, speed_m_s=7.0, footprint_m=(30.0, 20.0), dwell_s=1.5)
    ref = brute_force_waypoint(r, q, 7.0, (10.0, 15.0), 1.5)
    np.testing.assert_allclose(res.times_s, ref)


def test_sweep_is_never_later_and_matches_dense_sampling() -> None:
    rng = np.random.default_rng(5)
    r = make_route(rng.uniform(0, 100, (15, 2)))
    q = rng.uniform(0, 100, (200, 2))
    way = simulate(r, q, speed_m_s=10.0, footprint_m=(8.0, 6.0))
    sweep = simulate(r, q, speed_m_s=10.0, footprint_m=(8.0, 6.0), mode="sweep")
    assert (sweep.times_s <= way.times_s).all()
    assert sweep.found.sum() > way.found.sum()
    # Reference: sample the flight every 1 cm and take the first sample whose footprint holds q.
    path = r.path_xy
    pts, ts = [], []
    t0 = 0.0
    for a, b in itertools.pairwise(path):
        seg = np.hypot(*(b - a))
        s = np.linspace(0, 1, max(2, int(seg / 0.01)))
        pts.append(a + s[:, None] * (b - a))
        ts.append(t0 + s * seg / 10.0)
        t0 += seg / 10.0
    P, T = np.vstack(pts), np.concatenate(ts)
    for i in range(0, len(q), 20):
        inside = (np.abs(P[:, 0] - q[i, 0]) <= 3.0) & (np.abs(P[:, 1] - q[i, 1]) <= 4.0)
        expect = T[np.argmax(inside)] if inside.any() else np.inf
        assert sweep.times_s[i] == pytest.approx(expect, abs=2e-3)


def test_detection_probability_is_seeded_and_calibrated() -> None:
    r = make_route([[0.0, 0.0]], launch=(-10.0, 0.0))
    q = np.zeros((20_000, 2))
    a = simulate(r, q, speed_m_s=10.0, footprint_m=(2.0, 2.0), p_detect=0.3, rng=7)
    b = simulate(r, q, speed_m_s=10.0, footprint_m=(2.0, 2.0), p_detect=0.3, rng=7)
    c = simulate(r, q, speed_m_s=10.0, footprint_m=(2.0, 2.0), p_detect=0.3, rng=8)
    np.testing.assert_array_equal(a.times_s, b.times_s)
    assert not np.array_equal(a.times_s, c.times_s)
    assert a.found.mean() == pytest.approx(0.3, abs=0.015)


def test_repeated_looks_raise_the_find_probability() -> None:
    # Three photos over the same spot: P(found) = 1 - 0.5**3.
    r = make_route([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]], launch=(-10.0, 0.0))
    q = np.full((20_000, 2), 0.5)
    res = simulate(r, q, speed_m_s=1.0, footprint_m=(4.0, 4.0), p_detect=0.5, rng=1)
    assert res.found.mean() == pytest.approx(0.875, abs=0.01)
    # Found at the first, second or third photo, in proportion 4:2:1.
    share = np.array([np.mean(res.times_s == t) for t in (10.0, 10.5, 11.0)]) / 0.875
    np.testing.assert_allclose(share, [4 / 7, 2 / 7, 1 / 7], atol=0.02)


def test_chunking_does_not_change_results(monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(2)
    r = make_route(rng.uniform(0, 50, (30, 2)))
    q = rng.uniform(0, 50, (500, 2))
    kw = {"speed_m_s": 3.0, "footprint_m": (10.0, 10.0), "p_detect": 0.6, "mode": "sweep"}
    whole = simulate(r, q, **kw)
    monkeypatch.setattr(sim_mod, "_CHUNK_TARGETS", 37)
    chunked = simulate(r, q, **kw)
    np.testing.assert_array_equal(whole.times_s, chunked.times_s)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"mode": "spiral"}, "unknown simulation mode"),
        ({"speed_m_s": 0.0}, "speed"),
        ({"footprint_m": (0.0, 5.0)}, "footprint"),
        ({"dwell_s": -1.0}, "dwell"),
        ({"p_detect": 0.0}, "p_detect"),
        ({"p_detect": 1.5}, "p_detect"),
    ],
)
def test_bad_arguments_raise(kw: dict, match: str) -> None:
    args = {"speed_m_s": 5.0, "footprint_m": (5.0, 5.0)} | kw
    with pytest.raises(SimulationError, match=match):
        simulate(make_route([[1.0, 1.0]]), np.zeros((1, 2)), **args)


def test_bad_targets_raise() -> None:
    r = make_route([[1.0, 1.0]])
    with pytest.raises(SimulationError, match="NaN"):
        simulate(r, np.array([[np.nan, 0.0]]), speed_m_s=1.0, footprint_m=(1.0, 1.0))
    with pytest.raises(SimulationError, match="shape"):
        simulate(r, np.zeros((2, 3)), speed_m_s=1.0, footprint_m=(1.0, 1.0))


def test_no_targets_gives_empty_result() -> None:
    res = simulate(make_route([[1.0, 1.0]]), np.zeros((0, 2)), speed_m_s=1.0, footprint_m=(1, 1))
    assert res.n_targets == 0


@pytest.mark.parametrize("yaw", ["fixed", "heading"])
@pytest.mark.parametrize("mode", ["waypoint", "sweep"])
def test_ten_thousand_targets_two_thousand_waypoints_under_5_s(mode: str, yaw: str) -> None:
    r = lattice_route(45, 20.0)  # 2,025 waypoints over 900 m x 900 m
    q = np.random.default_rng(0).uniform(0, 900, (10_000, 2))
    t0 = time.perf_counter()
    res = simulate(r, q, speed_m_s=10.0, footprint_m=(20.0, 20.0), mode=mode, p_detect=0.8, yaw=yaw)
    assert time.perf_counter() - t0 < 5.0
    assert res.found.mean() > 0.7


def test_heading_yaw_turns_the_footprint_with_the_arrival_leg() -> None:
    # Arrive at (10, 10) flying north-east; a 2 m x 10 m footprint (across, along).
    r = make_route([[10.0, 10.0]])
    d = 4.0 / np.sqrt(2)
    q = np.array([[10 + d, 10 + d], [10 + d, 10 - d]])  # 4 m ahead / 4 m to the side
    fixed = simulate(r, q, speed_m_s=1.0, footprint_m=(2.0, 10.0))
    turned = simulate(r, q, speed_m_s=1.0, footprint_m=(2.0, 10.0), yaw="heading")
    assert fixed.found.tolist() == [False, False]
    assert turned.found.tolist() == [True, False]


def brute_force_heading(route: Route, q: np.ndarray, speed: float, fp: tuple, sweep: bool):
    """Dense sampling of the flight with the footprint aligned to each leg."""
    path = route.path_xy
    best = np.full(len(q), np.inf)
    t0 = 0.0
    for j, (a, b) in enumerate(itertools.pairwise(path)):
        seg = np.hypot(*(b - a))
        ang = np.arctan2(*(b - a)[::-1])
        s = np.linspace(0, 1, max(2, int(seg / 0.01))) if sweep else np.array([1.0])
        c = a + s[:, None] * (b - a)
        rel = q[:, None, :] - c[None]
        u = np.cos(ang) * rel[..., 0] + np.sin(ang) * rel[..., 1]
        v = np.cos(ang) * rel[..., 1] - np.sin(ang) * rel[..., 0]
        inside = (np.abs(u) <= fp[1] / 2) & (np.abs(v) <= fp[0] / 2)
        if not sweep and not route.path_is_waypoint[j + 1]:
            inside[:] = False
        ts = t0 + s * seg / speed
        first = np.where(inside.any(axis=1), ts[np.argmax(inside, axis=1)], np.inf)
        best = np.minimum(best, first)
        t0 += seg / speed
    return best


@pytest.mark.parametrize("mode", ["waypoint", "sweep"])
def test_heading_yaw_matches_brute_force(mode: str) -> None:
    rng = np.random.default_rng(11)
    r = make_route(rng.uniform(0, 60, (10, 2)))
    q = rng.uniform(0, 60, (150, 2))
    res = simulate(r, q, speed_m_s=5.0, footprint_m=(6.0, 9.0), mode=mode, yaw="heading")
    ref = brute_force_heading(r, q, 5.0, (6.0, 9.0), sweep=mode == "sweep")
    np.testing.assert_allclose(res.times_s, ref, atol=3e-3)
    assert res.found.any() and not res.found.all()


def test_headings_skip_zero_length_legs() -> None:
    path = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    h = sim_mod._headings(path)
    np.testing.assert_allclose(h, [0.0, 0.0, 0.0, 0.0, np.pi / 2])
    with pytest.raises(SimulationError, match="yaw"):
        simulate(
            make_route([[1.0, 1.0]]), np.zeros((1, 2)), speed_m_s=1, footprint_m=(1, 1), yaw="x"
        )
