"""Memory and time of the travel model, estimated from the waypoint count before it is built.

Most planners work on dense (m + 1) x (m + 1) matrices, so their memory follows from ``m`` and the
planner alone; min-time and greedy above :data:`LAZY_ABOVE` waypoints compute leg times on demand
(:mod:`lmpath.planning.legs`) in memory linear in ``m``. :func:`check_memory` refuses a problem
whose estimate exceeds ``[planner] memory_fraction`` of the memory available now, with the
estimate and what to change, instead of letting it run into a MemoryError (or the machine's OOM
killer) minutes later. It also refuses a ``--time-limit`` that the work the clock cannot cut
short (the matrices, their checks, the greedy start and the neighbour lists) would overrun by
itself: :func:`setup_seconds` prices that work by a rate measured on this machine when first
needed (:func:`entries_per_second`), so a loaded or slow machine is judged at its own speed.

Bytes per matrix entry, measured with ``bench/scale.py`` and the route stage's RSS growth (the
constants round the measurements up: coverage-tsp took 71.5 bytes an entry at 1,728 waypoints,
min-time 0.67 GiB in all at 10,591):

* ``min-time``, ``greedy``, ``paper-ilp``, ``exact``: the time matrix (with the solver's end node
  already appended), float32 above :data:`FLOAT32_ABOVE` waypoints.
* ``coverage-tsp``, ``threshold``: the distance and time matrices plus the TSP solver's input,
  an integer matrix passed as Python lists or text (about 70 bytes an entry while it is built).
* ``budget``: both matrices plus PyVRP's integer copies.
* ``lawnmower``: the distance matrix.
* ``min-time``, ``greedy`` above :data:`LAZY_ABOVE`: :data:`LAZY_BYTES_PER_NODE` a waypoint.

Examples
--------
>>> round(matrix_bytes(10_000, "min-time", dense=True) / 1e9, 2)
0.71
>>> round(matrix_bytes(10_000, "min-time") / 1e9, 2)  # on-demand legs above LAZY_ABOVE
0.37
>>> matrix_bytes(100, "min-time") == 9 * 101 * 101 + FIXED_BYTES
True
"""

from __future__ import annotations

import functools
import logging
import math
import os
import resource
import time

import numpy as np

from lmpath.errors import ResourceLimitError
from lmpath.params import PlannerParams
from lmpath.types import SearchArea

log = logging.getLogger("lmpath")

#: Above this many waypoints the matrices are float32 (half the memory), below float64.
FLOAT32_ABOVE = 2000
#: Above this many waypoints min-time and greedy compute leg times on demand
#: (:class:`~lmpath.planning.legs.LegTimes`): no matrix, near-linear memory and setup.
LAZY_ABOVE = 5000
#: Bytes per matrix entry besides the matrices themselves (solver inputs built from them; the
#: matrix solvers' input checks make two bool temporaries, one at a time).
_EXTRA = {"coverage-tsp": 72, "threshold": 72, "budget": 32}
_EXTRA_DEFAULT = 1
#: Row-block temporaries and the like, whatever the size.
FIXED_BYTES = 200 * 2**20
#: Matrices each planner holds.
_MATRICES = {"coverage-tsp": 2, "threshold": 2, "budget": 2}
#: Planners that search on-demand leg times above :data:`LAZY_ABOVE` waypoints.
LAZY_PLANNERS = ("min-time", "greedy")
#: Bytes a waypoint of the on-demand model and its search (k-d tree, neighbour lists, tour
#: arrays, candidate moves): an upper bound, since with ``bench/scale.py`` the whole process grew
#: 461 MiB over the interpreter at 19,200 waypoints (24 KiB a waypoint, every stage included)
#: and the route stage's RSS stayed below the waypoints stage's.
LAZY_BYTES_PER_NODE = 16_384
#: Work the clock cannot cut short, in units of one calibrated matrix entry
#: (:func:`entries_per_second`): dense, ``DENSE_WORK`` per entry of the (m + 2)^2 matrix (build,
#: input checks, greedy start, neighbour lists); on demand, ``LAZY_WORK`` per waypoint (k-d tree,
#: neighbour lists, first tour, route). Measured against the calibration in the same process
#: (2-core VM under load 7, 2026-12-15, two runs): dense 3.0-6.0 an entry at 1,681 and 3,844
#: waypoints, on demand 500-720 a waypoint at 10,609 and 19,044; rounded up. Under such load
#: the estimate is good to about 2x.
DENSE_WORK = 6.0
LAZY_WORK = 800.0
#: Where a no-fly zone or a concave fence makes ``build_problem`` test every pair of waypoints
#: for a clear straight leg: work per pair (13.5-16.5 at 2,852-3,772 waypoints, one zone or a
#: notched fence, same machine and calibration).
PAIR_WORK = 16.0
#: Setups estimated below this many seconds are never refused (they overrun by at most that).
REFUSE_ABOVE_S = 2.0
#: The calibration block: rows x columns of the time matrix's own arithmetic.
_CAL_ROWS, _CAL_COLS = 128, 4096


def lazy(m: int, planner: str, *, dense: bool = False) -> bool:
    """Whether ``planner`` on ``m`` waypoints uses on-demand leg times (no matrix).

    ``dense``: the caller builds the matrices anyway (a fleet plans on them).
    """
    return planner in LAZY_PLANNERS and m > LAZY_ABOVE and not dense


def matrix_bytes(m: int, planner: str, *, dense: bool = False) -> int:
    """Bytes the travel model of ``m`` waypoints takes for ``planner`` (see the module text)."""
    n = m + 1
    if lazy(m, planner, dense=dense):
        return LAZY_BYTES_PER_NODE * n + FIXED_BYTES
    item = 4 if m > FLOAT32_ABOVE else 8
    per = _MATRICES.get(planner, 1) * item + _EXTRA.get(planner, _EXTRA_DEFAULT)
    return int(per * n * n) + FIXED_BYTES


@functools.cache
def entries_per_second() -> float:
    """Matrix entries a second on this machine now, timed on a block of the time matrix's work.

    The block (128 x 4096 legs: float32 lengths, times, a nearest-neighbour partition) runs five
    times and the median counts, so a loaded machine is timed at its load; about 50 ms, once per
    process.
    """
    rng = np.random.default_rng(0)
    a = rng.uniform(0, 5000, (_CAL_ROWS, 1, 2))
    b = rng.uniform(0, 5000, (1, _CAL_COLS, 2))
    leave = np.full((_CAL_ROWS, 1), 2.0)
    runs = []
    for _ in range(5):
        t0 = time.perf_counter()
        d = np.hypot(
            (a[..., 0] - b[..., 0]).astype(np.float32), (a[..., 1] - b[..., 1]).astype(np.float32)
        )
        d /= 10.0
        d += leave
        np.argpartition(d, 19, axis=1)
        runs.append(time.perf_counter() - t0)
    return _CAL_ROWS * _CAL_COLS / max(float(np.median(runs)), 1e-9)


def every_pair_tested(area: SearchArea) -> bool:
    """Whether the travel model tests every pair of points (a no-fly zone or a concave fence)."""
    fence = area.fence
    return bool(area.no_fly) or fence.convex_hull.area > fence.area * (1 + 1e-3)


def setup_seconds(
    m: int,
    planner: str = "min-time",
    *,
    rate: float | None = None,
    dense: bool = False,
    every_pair: bool = False,
) -> float:
    """Seconds the route stage needs for ``m`` waypoints before its search can stop.

    ``rate`` is the machine's matrix entries a second (default: :func:`entries_per_second`);
    ``every_pair``: the travel model tests every pair of waypoints (:func:`every_pair_tested`).
    """
    on_demand = lazy(m, planner, dense=dense)
    work = LAZY_WORK * (m + 1) if on_demand else DENSE_WORK * (m + 2) ** 2
    if every_pair:
        work += PAIR_WORK * m * (m + 1) / 2
    return work / (entries_per_second() if rate is None else rate)


def available_bytes() -> int:
    """Memory this process may still take: MemAvailable, capped by an address-space limit."""
    avail = None
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
                    break
    except OSError:
        pass
    if avail is None:
        try:
            avail = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError, AttributeError):
            avail = 2**63 - 1
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        try:
            with open("/proc/self/statm") as f:
                used = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
        except OSError:
            used = 0
        avail = min(avail, max(soft - used, 0))
    return int(avail)


def check_memory(
    m: int,
    params: PlannerParams,
    *,
    available: int | None = None,
    rate: float | None = None,
    dense: bool = False,
    every_pair: bool = False,
) -> int:
    """Refuse ``m`` waypoints when their travel model would not fit; returns the estimate (bytes).

    Also refuses (after the memory) a time limit that the setup alone would overrun by more
    than :data:`REFUSE_ABOVE_S`, and warns when it takes over half the limit; ``rate`` overrides
    the measured :func:`entries_per_second`; ``dense`` prices the matrices even where the planner
    alone would not build them (the fleet planner does); ``every_pair`` adds the leg tests of a
    fence with no-fly zones or a concave outline (:func:`every_pair_tested`).

    Raises
    ------
    ResourceLimitError
        The estimate exceeds ``params.memory_fraction`` of the available memory, or the setup's
        the time limit.
    """
    need = matrix_bytes(m, params.name, dense=dense)
    avail = available_bytes() if available is None else available
    limit = params.memory_fraction * avail
    setup = setup_seconds(m, params.name, rate=rate, dense=dense, every_pair=every_pair)
    log.info(
        "travel model: %d waypoints, ~%.2f GB for planner %s (limit %.2f GB), ~%.0f s to set up",
        m,
        need / 1e9,
        params.name,
        limit / 1e9,
        setup,
    )
    if need > limit:
        cheaper = [
            p for p in ("min-time", "lawnmower") if matrix_bytes(m, p) <= limit and p != params.name
        ]
        other = f", or use --planner {cheaper[0]}" if cheaper else ""
        raise ResourceLimitError(
            f"~{m:,} waypoints need ~{need / 1e9:.1f} GB for the travel model of planner "
            f"{params.name} (limit: {100 * params.memory_fraction:.0f} % of the "
            f"{avail / 1e9:.1f} GB available, [planner] memory_fraction); raise --altitude or "
            f"split the fence{other}"
        )
    _check_time(m, params, setup, dense)
    return need


def _check_time(m: int, params: PlannerParams, setup: float, dense: bool) -> None:
    cap = params.time_limit_s
    if setup <= 0.5 * cap:
        return
    faster = (
        f", or use --planner {LAZY_PLANNERS[0]}"
        if lazy(m, LAZY_PLANNERS[0], dense=dense) and not lazy(m, params.name, dense=dense)
        else ""
    )
    if setup > cap and setup > REFUSE_ABOVE_S:
        raise ResourceLimitError(
            f"~{m:,} waypoints need ~{setup:.0f} s before planner {params.name} has a first "
            f"route on this machine (timed now), more than the {cap:g} s time limit; raise "
            f"--time-limit to {math.ceil(1.5 * setup)} s or more, raise --altitude or split the "
            f"fence{faster}"
        )
    log.warning(
        "%d waypoints need ~%.0f s to set up the route search of the %g s time limit "
        "(raise --time-limit or --altitude for more search)",
        m,
        setup,
        cap,
    )
