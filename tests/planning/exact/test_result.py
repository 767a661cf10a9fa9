from __future__ import annotations

import time

import numpy as np
import pytest

import lmpath.planning.exact as exact
from lmpath.planning.exact._instance import check_instance
from lmpath.planning.exact._result import make_result

T3 = np.array([[0, 1, 5], [1, 0, 2], [5, 2, 0]], dtype=float)


def test_public_exports() -> None:
    assert exact.__all__ == ["solve_exact", "solve_paper_ilp"]


def test_gap_from_bound() -> None:
    inst = check_instance(T3, [0, 1, 1], 0)
    res = make_result(inst, np.array([1, 2]), 3.0, time.perf_counter(), "x")
    assert res.objective == 4.0 and res.bound == 3.0 and res.gap == pytest.approx(0.25)
    assert not res.proven_optimal


def test_infinite_or_negative_bound_becomes_zero() -> None:
    inst = check_instance(T3, [0, 1, 1], 0)
    for bound in (-np.inf, -3.0, np.nan):
        res = make_result(inst, np.array([1, 2]), bound, time.perf_counter(), "x")
        assert res.bound == 0.0 and res.gap == 1.0


def test_bound_above_objective_is_a_bug() -> None:
    inst = check_instance(T3, [0, 1, 1], 0)
    with pytest.raises(AssertionError, match=r"bound 5\.0 above objective 4\.0"):
        make_result(inst, np.array([1, 2]), 5.0, time.perf_counter(), "x")
