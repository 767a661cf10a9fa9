from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import PlanningError
from lmpath.planning.exact._instance import check_instance, route_objective
from lmpath.planning.exact.dp import DP_MAX_M, DpTimeout, dp_order


@pytest.mark.parametrize("m", [1, 2, 5, 7, 8])
@pytest.mark.parametrize("count_return", [False, True])
def test_dp_matches_brute_force(instance, brute, m: int, count_return: bool) -> None:
    times, weights = instance(m, 10 + m, asymmetric=True)
    inst = check_instance(times, weights, 0, count_return=count_return)
    order, value = dp_order(inst)
    assert sorted(order.tolist()) == list(range(1, m + 1))
    assert value == pytest.approx(route_objective(inst, order))
    assert value == pytest.approx(brute(times, weights, 0, count_return))


def test_dp_with_a_start_in_the_middle(instance, brute) -> None:
    times, weights = instance(6, 3)
    weights = np.roll(weights, 1)  # the start node 2 below then holds some weight, ignored
    inst = check_instance(times, weights, 2)
    order, value = dp_order(inst)
    assert 2 not in order.tolist()
    assert value == pytest.approx(brute(times, inst.weights, 2))


def test_dp_rejects_too_many_waypoints() -> None:
    inst = check_instance(np.zeros((DP_MAX_M + 2,) * 2), np.ones(DP_MAX_M + 2), 0)
    with pytest.raises(PlanningError, match=f"at most {DP_MAX_M} waypoints"):
        dp_order(inst)


def test_dp_stops_at_the_deadline(instance) -> None:
    inst = check_instance(*instance(12, 0), 0)
    with pytest.raises(DpTimeout):
        dp_order(inst, deadline=0.0)
