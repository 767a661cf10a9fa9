"""Route planning: the travel model and the planners (a registry keyed by ``--planner`` name).

The pipeline calls :func:`build_problem` once, then :func:`plan_route`; :func:`solve_min_latency`
serves plain matrices that do not come from a ``.plan``.
"""

from lmpath.planning.check import check_route
from lmpath.planning.planners import Planner, plan_route, planners
from lmpath.planning.problem import PlanningProblem, build_problem
from lmpath.planning.result import LatencyResult
from lmpath.planning.solve import solve_min_latency
from lmpath.planning.visibility import TravelGraph

__all__ = [
    "LatencyResult",
    "Planner",
    "PlanningProblem",
    "TravelGraph",
    "build_problem",
    "check_route",
    "plan_route",
    "planners",
    "solve_min_latency",
]
