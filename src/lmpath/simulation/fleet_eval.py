"""``lmpath simulate`` with drones and sorties: the fleet plan against the split coverage baseline.

The pipeline outcome (planned with ``coverage-tsp``) gives the problem and the coverage tour; the
fleet plan (:func:`~lmpath.planning.fleet_route.plan_fleet_routes`, min-time, planned for the
simulated detection probability) and the split coverage baseline
(:func:`~lmpath.planning.fleet_baseline.split_coverage`) are flown with
:func:`~lmpath.simulation.fleet_sim.simulate_fleet`, every mission on one clock and the same
detection draws for both, then scored by :func:`~lmpath.simulation.compare.compare` (unfound
targets charged at the later search end of the two).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from lmpath.params import FleetParams
from lmpath.planning.fleet_baseline import split_coverage
from lmpath.planning.fleet_launch import drone_starts, with_launches
from lmpath.planning.fleet_route import FleetRoutes, plan_fleet_routes, routes_from_plan
from lmpath.simulation.compare import compare
from lmpath.simulation.evaluate import FlightModel
from lmpath.simulation.fleet_sim import simulate_fleet

FLEET = "fleet:min-time"
SPLIT = "split:coverage-tsp"


def evaluate_fleet(
    outcome: Any,
    fleet: FleetParams,
    targets_xy: np.ndarray,
    flight: FlightModel,
    *,
    seed: int,
    launches_xy: np.ndarray | None = None,
) -> dict[str, Any]:
    """The ``simulation.json`` record of a fleet run (``outcome`` planned with coverage-tsp).

    ``launches_xy`` (k, 2): launch points besides the outcome's, one drone each (or
    ``fleet.uavs / (k + 1)`` at each); both plans fly from the same launches.
    """
    problem = outcome.problem
    if launches_xy is not None and len(launches_xy):
        problem = with_launches(problem, launches_xy)
    starts = drone_starts(problem.launch_nodes, fleet.uavs)
    fleet = dataclasses.replace(fleet, p_detect=flight.p_detect)
    planner = dataclasses.replace(outcome.params.planner, name="min-time")
    ours = plan_fleet_routes(problem, planner, fleet)
    base_plan = split_coverage(
        problem.time_s,
        problem.weights,
        outcome.route.order + 1,
        len(starts),
        starts=starts,
        battery_s=fleet.battery_s,
        swap_s=fleet.swap_s,
        p_detect=flight.p_detect,
    )
    base = routes_from_plan(problem, base_plan, SPLIT)
    runs: dict[str, FleetRoutes] = {FLEET: ours, SPLIT: base}
    results = {
        name: simulate_fleet(
            [(m.route, m.takeoff_s) for m in fr.missions],
            targets_xy,
            speed_m_s=flight.speed_m_s,
            footprint_m=flight.footprint_m,
            dwell_s=flight.dwell_s,
            mode=flight.mode,
            p_detect=flight.p_detect,
            rng=seed,
            line_angle_rad=flight.line_angle_rad,
            yaw=flight.yaw,
            planner=name,
        )
        for name, fr in runs.items()
    }
    record = compare(results, baseline=SPLIT, n_boot=1000, seed=seed).to_dict()
    for name, fr in runs.items():
        rec = record["planners"][name]
        rec["model_expected_time_s"] = fr.plan.expected_time_s
        rec["missions"] = [
            {"uav": m.uav, "sortie": m.sortie, "takeoff_s": m.takeoff_s,
             "flight_time_s": m.flight_time_s, "n_waypoints": int(m.route.path_is_waypoint.sum()),
             "start_xy": [float(v) for v in m.route.path_xy[0]]}
            for m in fr.missions
        ]  # fmt: skip
    record["flight"] = flight.to_dict()
    record["fleet"] = dataclasses.asdict(fleet)
    record["n_targets"] = len(targets_xy)
    record["launches"] = len(problem.launch_nodes)
    return record
