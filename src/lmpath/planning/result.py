"""The result of a solver run on a plain time matrix (the library-level planning contract)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class LatencyResult:
    """An order over the nodes of a time matrix and what is known of its quality.

    Attributes
    ----------
    order
        Node indices in visit order, excluding the start node.
    objective
        sum_i w_i t_i of ``order`` (plus the weighted return when the solver counted it).
    bound
        A proven lower bound on the optimum, or None.
    gap
        (objective - bound) / objective, or None without a bound; 0.0 means proven optimal.
    seconds
        Wall time spent.
    method
        Name of the method that produced it (e.g. ``"gils-rvnd"``, ``"paper-ilp"``).
    """

    order: np.ndarray
    objective: float
    bound: float | None
    gap: float | None
    seconds: float
    method: str

    @property
    def proven_optimal(self) -> bool:
        """True when the gap is closed (within 1e-6 relative)."""
        return self.gap is not None and self.gap <= 1e-6
