"""Exact minimum-expected-time solvers on plain time matrices.

- :func:`solve_paper_ilp`: the paper's big-M ILP on HiGHS, kept as written as the reference.
- :func:`solve_exact`: subset dynamic programming up to 20 waypoints, a multi-commodity flow MILP
  with precedence variables above; both prove optimality far faster than the reference.

Both return a :class:`~lmpath.planning.result.LatencyResult` with the proven bound and gap.
"""

from lmpath.planning.exact.paper_ilp import solve_paper_ilp
from lmpath.planning.exact.solve import solve_exact

__all__ = ["solve_exact", "solve_paper_ilp"]
