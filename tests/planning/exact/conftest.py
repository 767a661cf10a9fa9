"""Small random weighted-latency instances and a brute-force reference for the exact solvers."""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np
import pytest

Instance = tuple[np.ndarray, np.ndarray]


def make_instance(m: int, seed: int, *, asymmetric: bool = False) -> Instance:
    """m waypoints plus a start (node 0) in a 300 m x 450 m box, times at 10 m/s, random weights."""
    rng = np.random.default_rng(seed)
    pts = np.vstack([[0.0, 0.0], rng.uniform((0, 0), (300, 450), size=(m, 2))])
    times = np.linalg.norm(pts[:, None] - pts[None], axis=2) / 10.0
    if asymmetric:  # e.g. a dwell time at the arrival node
        times = times + rng.uniform(0, 5, size=m + 1)[None, :]
        np.fill_diagonal(times, 0.0)
    weights = rng.uniform(0.0, 1.0, size=m + 1)
    weights[0] = 0.0
    return times, weights / max(weights.sum(), 1e-12)


def brute_force(
    times: np.ndarray, weights: np.ndarray, start: int = 0, count_return: bool = False
) -> float:
    """The optimum by enumerating every permutation (m <= 8)."""
    others = [i for i in range(len(times)) if i != start]
    best = np.inf
    for perm in itertools.permutations(others):
        t = total = 0.0
        here = start
        for node in perm:
            t += times[here, node]
            total += weights[node] * t
            here = node
        if count_return:
            total += t + times[here, start]
        best = min(best, total)
    return float(best)


@pytest.fixture
def instance() -> Callable[..., Instance]:
    """Factory: ``instance(m, seed, asymmetric=False)``."""
    return make_instance


@pytest.fixture
def brute() -> Callable[..., float]:
    """Factory: ``brute(times, weights, start=0, count_return=False)``."""
    return brute_force
