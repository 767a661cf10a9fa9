import lmpath.planning as planning


def test_public_exports() -> None:
    assert sorted(planning.__all__) == [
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
    assert set(planning.planners.names()) >= {
        "min-time",
        "greedy",
        "threshold",
        "budget",
        "lawnmower",
        "coverage-tsp",
        "paper-ilp",
        "exact",
    }
