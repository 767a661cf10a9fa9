from __future__ import annotations

import importlib.util
import logging
import sys

import numpy as np
import pytest

from lmpath.errors import MissingDependencyError, PlanningError
from lmpath.planning.tsp import problem_tour, tour_time_cap, tsp_tour, tsp_tour_xy

needs_elkai = pytest.mark.skipif(
    importlib.util.find_spec("elkai") is None,
    reason="the deterministic TSP needs elkai (pip install 'lmpath[lkh]')",
)


def _points(n: int, seed: int) -> np.ndarray:
    xy = np.random.default_rng(seed).uniform(0, 1000, (n, 2))
    return np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))


def _length(d: np.ndarray, order: np.ndarray) -> float:
    seq = np.r_[0, order, 0]
    return float(d[seq[:-1], seq[1:]].sum())


@needs_elkai
def test_same_tour_under_two_generous_time_limits() -> None:
    # 300 nodes: LKH ends on its trials well inside 2 s; fast-tsp's clock-cut search does not.
    d = _points(301, 0)
    nodes = np.arange(1, 301)
    a = tsp_tour(d, nodes, time_limit_s=2.0)
    b = tsp_tour(d, nodes, time_limit_s=2.0)
    c = tsp_tour(d, nodes, time_limit_s=6.0)
    assert a.tolist() == b.tolist() == c.tolist()


@needs_elkai
def test_tour_visits_each_node_once_in_canonical_orientation() -> None:
    d = _points(60, 1)
    nodes = np.arange(5, 60, 2)
    got = tsp_tour(d, nodes, time_limit_s=2.0, start=3)
    assert sorted(got.tolist()) == nodes.tolist()
    assert got[0] < got[-1]


@needs_elkai
def test_lkh_is_no_longer_than_fast_tsp() -> None:
    d = _points(151, 2)
    nodes = np.arange(1, 151)
    lkh = _length(d, tsp_tour(d, nodes, time_limit_s=5.0, solver="lkh"))
    fast = _length(d, tsp_tour(d, nodes, time_limit_s=1.0, solver="fast-tsp"))
    assert lkh <= fast * (1 + 1e-9)


def test_fast_tsp_still_gives_a_tour() -> None:
    d = _points(40, 3)
    got = tsp_tour(d, np.arange(1, 40), time_limit_s=0.2, solver="fast-tsp")
    assert sorted(got.tolist()) == list(range(1, 40))


def test_lkh_without_elkai_names_the_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "elkai", None)
    with pytest.raises(MissingDependencyError, match="lkh"):
        tsp_tour(_points(10, 4), np.arange(1, 10), time_limit_s=1.0, solver="lkh")


def test_unknown_solver_and_unreachable_nodes_fail() -> None:
    d = _points(10, 5)
    with pytest.raises(PlanningError, match="unknown TSP solver 'concorde'"):
        tsp_tour(d, np.arange(1, 10), time_limit_s=1.0, solver="concorde")  # type: ignore[arg-type]
    d[2, 7] = d[7, 2] = np.inf
    with pytest.raises(PlanningError, match="cannot reach"):
        tsp_tour(d, np.arange(1, 10), time_limit_s=1.0)


def test_auto_falls_back_to_fast_tsp_and_says_so_once(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    from lmpath.planning import tsp

    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None)
    monkeypatch.setattr(tsp, "_told", [])
    with caplog.at_level(logging.INFO, logger="lmpath"):
        got = tsp_tour(_points(30, 6), np.arange(1, 30), time_limit_s=0.2)
        tsp_tour(_points(30, 6), np.arange(1, 30), time_limit_s=0.2)
    assert sorted(got.tolist()) == list(range(1, 30))
    assert caplog.text.count("differ run to run") == 1


@needs_elkai
def test_tour_from_coordinates_matches_the_matrix_tour() -> None:
    # 300 random points: the coordinate tour (Delaunay candidates, no matrix) is as short as
    # the matrix tour to within 2 % (both LKH; the integer rounding differs)
    rng = np.random.default_rng(3)
    xy = rng.uniform(0, 1000, (301, 2))
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    nodes = np.arange(1, 301)
    a = tsp_tour(d, nodes, time_limit_s=2.0)
    b = tsp_tour_xy(xy, nodes, time_limit_s=2.0)
    assert sorted(b.tolist()) == nodes.tolist()
    assert _length(d, b) <= 1.02 * _length(d, a)
    assert b[0] < b[-1]  # the same canonical orientation as tsp_tour


@needs_elkai
def test_problem_tour_skips_the_matrix_only_when_every_leg_is_straight(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from shapely.geometry import box

    from lmpath.planning import tsp as tsp_mod
    from tests.planning.conftest import make_area, problem_for

    monkeypatch.setattr(tsp_mod, "XY_ABOVE", 10)
    open_sq = problem_for(make_area(box(0, 0, 300, 300), (), (5.0, 5.0)))
    assert not len(open_sq.blocked.i)
    order = problem_tour(open_sq, np.arange(1, open_sq.m + 1), time_limit_s=1.0)
    assert sorted(order.tolist()) == list(range(1, open_sq.m + 1))
    assert "dist_m" not in open_sq.__dict__  # no n^2 matrix was built
    zoned = problem_for(make_area(box(0, 0, 300, 300), (box(100, 100, 200, 200),), (0.0, 0.0)))
    assert len(zoned.blocked.i)
    problem_tour(zoned, np.arange(1, zoned.m + 1), time_limit_s=1.0)
    assert "dist_m" in zoned.__dict__  # legs round the zone need the matrix's path lengths


@needs_elkai
def test_a_run_cut_by_its_time_limit_says_so(caplog: pytest.LogCaptureFixture) -> None:
    """LKH checks its clock between trials: a run that lasts its limit may differ by machine."""
    d = _points(801, 3)
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        tsp_tour(d, np.arange(1, 801), time_limit_s=0.01)
    assert "may have stopped on its 0.01 s time limit before its 500 trials" in caplog.text
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="lmpath"):
        tsp_tour(d[:31, :31], np.arange(1, 31), time_limit_s=5.0)
    assert "time limit" not in caplog.text


def test_lkh_gets_the_planner_limit_and_fast_tsp_at_most_10_s() -> None:
    assert tour_time_cap("fast-tsp", 30.0) == 10.0
    assert tour_time_cap("fast-tsp", 2.0) == 2.0
    if importlib.util.find_spec("elkai") is not None:
        assert tour_time_cap("lkh", 30.0) == 30.0
        assert tour_time_cap("auto", 900.0) == 900.0
