from __future__ import annotations

import time

import numpy as np
import pytest

from lmpath.planning.exact._instance import check_instance, route_objective
from lmpath.planning.exact.flow import FlowModel, solve_flow


@pytest.mark.parametrize("count_return", [False, True])
def test_route_columns_cost_the_route_objective(instance, count_return: bool) -> None:
    inst = check_instance(*instance(7, 4, asymmetric=True), 0, count_return=count_return)
    model = FlowModel(inst)
    order = np.array([3, 1, 7, 2, 6, 4, 5])
    values = model.values_of(order)
    assert model.cost() @ values == pytest.approx(route_objective(inst, order))
    assert model.order_of(values).tolist() == order.tolist()


def test_route_columns_satisfy_every_row(instance) -> None:
    inst = check_instance(*instance(6, 5), 0, count_return=True)
    model = FlowModel(inst)
    values = model.values_of(np.array([6, 5, 4, 3, 2, 1]))
    rows = model.rows()
    act = np.zeros(rows.count)
    np.add.at(
        act,
        np.concatenate(rows.rows),
        np.concatenate(rows.vals) * values[np.concatenate(rows.cols)],
    )
    assert np.all(act >= np.concatenate(rows.lo) - 1e-9)
    assert np.all(act <= np.concatenate(rows.hi) + 1e-9)


@pytest.mark.parametrize("m", [4, 6, 7])
@pytest.mark.parametrize("count_return", [False, True])
def test_flow_milp_matches_brute_force(instance, brute, m: int, count_return: bool) -> None:
    times, weights = instance(m, 20 + m, asymmetric=m % 2 == 1)
    inst = check_instance(times, weights, 0, count_return=count_return)
    order, out = solve_flow(inst, deadline=time.perf_counter() + 20.0)
    assert order is not None
    opt = brute(times, weights, 0, count_return)
    assert route_objective(inst, order) == pytest.approx(opt)
    assert out.bound == pytest.approx(opt, rel=1e-5)
