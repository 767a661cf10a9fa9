from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import PlanningError
from lmpath.planning.exact import solve_exact, solve_paper_ilp
from lmpath.planning.exact._instance import (
    batch_objectives,
    check_instance,
    check_order,
    heuristic_order,
    route_objective,
    simple_bound,
)

SOLVERS = [solve_exact, solve_paper_ilp]
T3 = np.array([[0, 1, 5], [1, 0, 2], [5, 2, 0]], dtype=float)
W3 = np.array([0.0, 1.0, 1.0])


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize(
    ("times", "weights", "start", "needle"),
    [
        (np.zeros((2, 3)), np.zeros(2), 0, "shape (2, 3)"),
        (np.zeros(3), np.zeros(3), 0, "shape (3,)"),
        (np.array([[0, -1.0], [1, 0]]), np.ones(2), 0, "times[0, 1] = -1.0"),
        (np.array([[0, np.nan], [1, 0]]), np.ones(2), 0, "times[0, 1] = nan"),
        (np.array([[0, np.inf], [1, 0]]), np.ones(2), 0, "times[0, 1] = inf"),
        (T3, np.ones(2), 0, "weights has shape (2,)"),
        (T3, np.array([0, -0.5, 1]), 0, "weights[1] = -0.5"),
        (T3, np.array([0, np.nan, 1]), 0, "weights[1] = nan"),
        (T3, W3, 3, "start = 3 is out of range"),
        (T3, W3, -1, "start = -1 is out of range"),
        (T3, W3, 1.5, "start = 1.5"),
        (T3, W3, True, "start = True"),
        ([["a", "b"], ["c", "d"]], np.ones(2), 0, "times is not a numeric array"),
    ],
)
def test_bad_input_names_the_value(solver, times, weights, start, needle) -> None:
    with pytest.raises(PlanningError) as err:
        solver(times, weights, start)
    assert needle in str(err.value)


@pytest.mark.parametrize("limit", [0, -1.0, float("nan"), float("inf")])
def test_bad_time_limit(limit: float) -> None:
    with pytest.raises(PlanningError, match="time_limit_s"):
        solve_exact(T3, W3, time_limit_s=limit)


@pytest.mark.parametrize("order", [[1], [1, 1], [0, 1], [1, 2, 2], [1.0, 2.0]])
def test_bad_warm_start(order: list[float]) -> None:
    with pytest.raises(PlanningError, match="warm_start"):
        solve_exact(T3, W3, warm_start=np.array(order))


def test_check_order_accepts_a_permutation() -> None:
    inst = check_instance(T3, W3, 1)
    assert check_order(inst, np.array([2, 0])).tolist() == [2, 0]


def test_start_weight_is_ignored() -> None:
    inst = check_instance(T3, np.array([7.0, 1.0, 1.0]), 0)
    assert inst.weights[0] == 0.0
    assert route_objective(inst, np.array([1, 2])) == 4.0


def test_objective_by_hand_with_and_without_return() -> None:
    open_ = check_instance(T3, W3, 0)
    closed = check_instance(T3, W3, 0, count_return=True)
    assert route_objective(open_, np.array([2, 1])) == 5.0 + 7.0
    assert route_objective(closed, np.array([2, 1])) == 5.0 + 7.0 + (7.0 + 1.0)


def test_batch_matches_single(instance) -> None:
    inst = check_instance(*instance(6, 1), 0, count_return=True)
    rng = np.random.default_rng(0)
    orders = np.array([rng.permutation(np.arange(1, 7)) for _ in range(20)])
    single = [route_objective(inst, o) for o in orders]
    np.testing.assert_allclose(batch_objectives(inst, orders), single)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("count_return", [False, True])
def test_simple_bound_and_heuristic_bracket_the_optimum(instance, brute, seed, count_return):
    times, weights = instance(6, seed, asymmetric=seed % 2 == 1)
    inst = check_instance(times, weights, 0, count_return=count_return)
    opt = brute(times, weights, 0, count_return)
    heur = heuristic_order(inst)
    assert sorted(heur.tolist()) == list(range(1, 7))
    assert simple_bound(inst) <= opt + 1e-9 <= route_objective(inst, heur) + 2e-9
