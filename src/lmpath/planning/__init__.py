"""Route planning: the travel model and the planners (a registry keyed by ``--planner`` name)."""

from lmpath.planning.result import LatencyResult

__all__ = ["LatencyResult"]
