"""Settings of the search itself: the planner and its travel model, and the fleet (drones,
battery sorties, detection probability). Re-exported by :mod:`lmpath.params`.

>>> PlannerParams().name, FleetParams().active
('min-time', False)
"""

from __future__ import annotations

from dataclasses import dataclass

from lmpath.params_check import check as _check

#: The TSP solvers of ``[planner] tsp_solver`` (see :func:`lmpath.planning.tsp.tsp_tour`).
TSP_SOLVERS = ("auto", "lkh", "fast-tsp")


#: The planner-specific ``[planner]`` keys and the planners that read them; another planner given
#: one of them set gets a warning (see :meth:`PlannerParams.ignored`).
PLANNER_OPTIONS: dict[str, tuple[str, ...]] = {
    "restarts": ("min-time", "budget"),
    "threshold": ("threshold",),
    "keep_mass": ("threshold",),
    "budget_m": ("budget",),
    "budget_s": ("budget",),
    "tsp_solver": ("coverage-tsp", "threshold"),
}
#: Planners whose use of :data:`PLANNER_OPTIONS` is known (others are never warned about).
PLANNERS_KNOWN = ("min-time", "greedy", "coverage-tsp", "threshold", "budget", "lawnmower",
                  "paper-ilp", "exact")  # fmt: skip


@dataclass(frozen=True)
class PlannerParams:
    """Which planner, and the travel model every planner shares."""

    name: str = "min-time"
    time_limit_s: float = 30.0
    seed: int = 0
    restarts: int = 10  # GILS-RVND restarts: the search's work limit (the time limit is the other)
    threshold: float | None = None
    keep_mass: float | None = None
    budget_m: float | None = None
    budget_s: float | None = None
    dwell_s: float = 0.0
    turn_penalty_s: float = 0.0
    safety_margin_m: float = 5.0
    # TSP tours of coverage-tsp/threshold: "auto" (LKH when the `lkh` extra is installed, else
    # fast-tsp), "lkh" (reproducible; non-commercial licence) or "fast-tsp" (differs run to run)
    tsp_solver: str = "auto"
    # largest share of the memory available at the start that the travel model may take; a
    # larger problem is refused up front with the estimate (lmpath.planning.estimate)
    memory_fraction: float = 0.7

    def __post_init__(self) -> None:
        _check(self.time_limit_s > 0, "planner", "time_limit_s must be positive")
        _check(
            0 < self.memory_fraction <= 1,
            "planner",
            f"memory_fraction must be in (0, 1], got {self.memory_fraction}",
        )
        _check(
            self.tsp_solver in TSP_SOLVERS,
            "planner",
            f"tsp_solver must be auto, lkh or fast-tsp, got {self.tsp_solver!r}",
        )
        _check(self.dwell_s >= 0, "planner", "dwell_s must be >= 0")
        _check(self.restarts >= 1, "planner", f"restarts must be >= 1, got {self.restarts}")
        # numpy's generators take no negative seed (a ValueError deep in a planner otherwise)
        _check(self.seed >= 0, "planner", f"seed must be >= 0, got {self.seed}")
        _check(self.turn_penalty_s >= 0, "planner", "turn_penalty_s must be >= 0")
        _check(self.safety_margin_m >= 0, "planner", "safety_margin_m must be >= 0")
        _check(
            self.keep_mass is None or 0 < self.keep_mass <= 1,
            "planner",
            "keep_mass must be in (0, 1]",
        )
        _check(self.threshold is None or self.threshold >= 0, "planner", "threshold must be >= 0")
        _check(self.budget_m is None or self.budget_m > 0, "planner", "budget_m must be positive")
        _check(self.budget_s is None or self.budget_s > 0, "planner", "budget_s must be positive")

    def check_needs(self) -> None:
        """Refuse, before any work, a planner without the option it cannot run without.

        >>> PlannerParams(name="budget").check_needs()
        Traceback (most recent call last):
        ...
        lmpath.errors.ConfigError: [planner] the budget planner needs --budget-m ([planner] \
budget_m) or --budget-s ([planner] budget_s)
        """
        if self.name == "threshold":
            _check(
                (self.threshold is None) != (self.keep_mass is None),
                "planner",
                "the threshold planner needs exactly one of --threshold ([planner] threshold) or "
                "--keep-mass ([planner] keep_mass)"
                + (", got both" if self.threshold is not None else ""),
            )
        elif self.name == "budget":
            _check(
                self.budget_m is not None or self.budget_s is not None,
                "planner",
                "the budget planner needs --budget-m ([planner] budget_m) or --budget-s "
                "([planner] budget_s)",
            )

    def ignored(self) -> list[str]:
        """The planner-specific keys set away from their default that planner ``name`` ignores.

        >>> PlannerParams(budget_m=100).ignored()
        ['budget_m']
        >>> PlannerParams(name="budget", budget_m=100).ignored()
        []
        """
        if self.name not in PLANNERS_KNOWN:
            return []
        default = PlannerParams()
        return [
            key
            for key, users in PLANNER_OPTIONS.items()
            if self.name not in users and getattr(self, key) != getattr(default, key)
        ]


@dataclass(frozen=True)
class FleetParams:
    """Search as teams fly it (issue 14): drones, battery sorties, detection probability."""

    uavs: int = 1  # drones taking off together from the launch point
    battery_s: float | None = None  # usable flight time per battery; None: one sortie each
    swap_s: float = 120.0  # time on the ground to swap a battery
    p_detect: float = 1.0  # probability that one photo of the target's cell finds it
    max_looks: int = 3  # looks per cell the planner may take when p_detect < 1
    # P < 1 look model: "footprint" (a photo sees every piece of ground its footprint covers,
    # as the simulator counts it) or "cell" (one look at its own cell only)
    detection_model: str = "footprint"
    # P < 1 repeat looks: "after" each drone's last photo of the P-unaware plan (no photo of that
    # plan delayed: flown once it never finds a target later), or "anywhere" in the routes
    repeat_looks: str = "after"
    # launch points [[lat, lon], ...], one drone each (--launch repeated); () = the plan's home
    launches: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        _check(1 <= self.uavs <= 64, "fleet", f"uavs must be in [1, 64], got {self.uavs}")
        pts = tuple(tuple(v) for v in self.launches)
        _check(
            all(len(v) == 2 and -90 <= v[0] <= 90 and -180 <= v[1] <= 180 for v in pts),
            "fleet",
            f"launches must be [lat, lon] pairs in degrees, got {self.launches}",
        )
        object.__setattr__(self, "launches", tuple((float(a), float(b)) for a, b in pts))
        _check(len(pts) <= 64, "fleet", f"at most 64 launches, got {len(pts)}")
        _check(
            self.battery_s is None or self.battery_s > 0,
            "fleet",
            f"battery_s must be positive, got {self.battery_s}",
        )
        _check(self.swap_s >= 0, "fleet", f"swap_s must be >= 0, got {self.swap_s}")
        _check(0 < self.p_detect <= 1, "fleet", f"p_detect must be in (0, 1], got {self.p_detect}")
        _check(
            self.detection_model in ("footprint", "cell"),
            "fleet",
            f"detection_model must be 'footprint' or 'cell', got {self.detection_model!r}",
        )
        _check(
            self.repeat_looks in ("anywhere", "after"),
            "fleet",
            f"repeat_looks must be 'anywhere' or 'after', got {self.repeat_looks!r}",
        )
        _check(
            1 <= self.max_looks <= 10,
            "fleet",
            f"max_looks must be in [1, 10], got {self.max_looks}",
        )

    @property
    def active(self) -> bool:
        """True when the run needs the fleet planning mode (not one drone, one flight, P = 1)."""
        return (
            self.uavs > 1
            or self.battery_s is not None
            or self.p_detect < 1
            or len(self.launches) > 1
        )


def check_fleet_planner(planner: str, fleet: FleetParams) -> None:
    """Refuse fleet settings with a planner that plans one drone, one flight, perfect detection.

    Only the min-time planner has a fleet mode (:mod:`lmpath.planning.fleet_route`); the others
    would silently plan one drone. The message names the planner and each fleet option set.

    >>> check_fleet_planner("lawnmower", FleetParams(uavs=2, battery_s=600))
    Traceback (most recent call last):
    ...
    lmpath.errors.ConfigError: [fleet] --uavs 2 and --battery-s 600 need the min-time planner (\
--planner min-time); the lawnmower planner plans one drone in one flight with perfect detection
    """
    if planner == "min-time" or not fleet.active:
        return
    used = []
    if fleet.uavs > 1:
        used.append(f"--uavs {fleet.uavs}")
    if len(fleet.launches) > 1:
        used.append(f"--launch ({len(fleet.launches)} points)")
    if fleet.battery_s is not None:
        used.append(f"--battery-s {fleet.battery_s:g}")
    if fleet.p_detect < 1:
        used.append(f"--p-detect {fleet.p_detect:g}")
    opts = ", ".join(used[:-1]) + (" and " if len(used) > 1 else "") + used[-1]
    _check(
        False,
        "fleet",
        f"{opts} need{'s' if len(used) == 1 else ''} the min-time planner (--planner min-time); "
        f"the {planner} planner plans one drone in one flight with perfect detection",
    )
