from __future__ import annotations

import numpy as np
import pytest

from lmpath.planning import PlanningProblem
from lmpath.planning.fleet_baseline import equal_parts, split_coverage
from lmpath.planning.fleet_plan import _evaluate
from lmpath.planning.route import best_direction
from lmpath.planning.tsp import tsp_tour


def _cycle(problem: PlanningProblem) -> np.ndarray:
    nodes = np.arange(1, problem.m + 1)
    return tsp_tour(problem.dist_m, nodes, time_limit_s=5, solver="fast-tsp")


def test_one_drone_is_the_coverage_tour_in_its_better_direction(
    square_problem: PlanningProblem,
) -> None:
    cyc = _cycle(square_problem)
    fp = split_coverage(square_problem.time_s, square_problem.weights, cyc, 1)
    want = best_direction(square_problem, cyc - 1) + 1
    assert fp.sorties[0][0].tolist() == want.tolist()


def test_parts_are_contiguous_and_balanced(square_problem: PlanningProblem) -> None:
    t = square_problem.time_s
    cyc = _cycle(square_problem)
    parts = equal_parts(t, cyc, 3)
    assert np.concatenate(parts).tolist() == cyc.tolist()
    seq = np.r_[0, cyc]
    along = np.cumsum(t[seq[:-1], seq[1:]])
    ends = [along[sum(len(p) for p in parts[: k + 1]) - 1] for k in range(3)]
    leg = t[seq[:-1], seq[1:]].max()
    for k, e in enumerate(ends[:-1]):  # each cut within one leg of k/3 of the tour
        assert abs(e - (k + 1) * along[-1] / 3) <= leg


def test_battery_sorties_fit_and_each_part_takes_its_better_direction(
    square_problem: PlanningProblem,
) -> None:
    t, w = square_problem.time_s, square_problem.weights
    cyc = _cycle(square_problem)
    battery = 1.2 * float((t[0] + t[:, 0]).max())  # the farthest round trip, and a bit
    fp = split_coverage(t, w, cyc, 2, battery_s=battery, swap_s=30.0, p_detect=0.8)
    for d, part in zip(fp.sorties, equal_parts(t, cyc, 2), strict=True):
        flown = np.concatenate(d)
        assert sorted(flown.tolist()) == sorted(part.tolist())
        assert flown.tolist() in (part.tolist(), part[::-1].tolist())
    for dur in fp.duration_s:
        assert (dur <= battery + 1e-9).all()
    assert fp.expected_time_s == pytest.approx(
        _evaluate(t, w, np.array([0, 0]), [list(d) for d in fp.sorties], 0.8, battery, 30.0)
    )
