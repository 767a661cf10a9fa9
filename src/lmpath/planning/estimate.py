"""Memory and time of the travel model, estimated from the waypoint count before it is built.

The planners work on dense (m + 1) x (m + 1) matrices, so their memory follows from ``m`` and the
planner alone; :func:`check_memory` refuses a problem whose estimate exceeds
``[planner] memory_fraction`` of the memory available now, with the estimate and what to change,
instead of letting it run into a MemoryError (or the machine's OOM killer) minutes later.

Bytes per matrix entry, measured with ``bench/scale.py`` and the route stage's RSS growth (the
constants round the measurements up: coverage-tsp took 71.5 bytes an entry at 1,728 waypoints,
min-time 0.67 GiB in all at 10,591):

* ``min-time``, ``greedy``, ``paper-ilp``, ``exact``: the time matrix (with the solver's end node
  already appended), float32 above :data:`FLOAT32_ABOVE` waypoints.
* ``coverage-tsp``, ``threshold``: the distance and time matrices plus the TSP solver's input,
  an integer matrix passed as Python lists or text (about 70 bytes an entry while it is built).
* ``budget``: both matrices plus PyVRP's integer copies.
* ``lawnmower``: the distance matrix.

Examples
--------
>>> round(matrix_bytes(10_000, "min-time") / 1e9, 2)
0.71
>>> matrix_bytes(100, "min-time") == 9 * 101 * 101 + FIXED_BYTES
True
"""

from __future__ import annotations

import logging
import os
import resource

from lmpath.errors import ResourceLimitError
from lmpath.params import PlannerParams

log = logging.getLogger("lmpath")

#: Above this many waypoints the matrices are float32 (half the memory), below float64.
FLOAT32_ABOVE = 2000
#: Bytes per matrix entry besides the matrices themselves (solver inputs built from them; the
#: matrix solvers' input checks make two bool temporaries, one at a time).
_EXTRA = {"coverage-tsp": 72, "threshold": 72, "budget": 32}
_EXTRA_DEFAULT = 1
#: Row-block temporaries and the like, whatever the size.
FIXED_BYTES = 200 * 2**20
#: Matrices each planner holds.
_MATRICES = {"coverage-tsp": 2, "threshold": 2, "budget": 2}
#: Matrix entries a second through the work the time limit cannot cut short (the time matrix,
#: the input checks, the greedy start, the neighbour lists): 19,200 waypoints took 46 s on the
#: shared 2-core VM at load 7 (2026-12-15), about 8 million entries a second.
ENTRIES_PER_S = 8.0e6


def matrix_bytes(m: int, planner: str) -> int:
    """Bytes the travel model of ``m`` waypoints takes for ``planner`` (see the module text)."""
    n = m + 1
    item = 4 if m > FLOAT32_ABOVE else 8
    per = _MATRICES.get(planner, 1) * item + _EXTRA.get(planner, _EXTRA_DEFAULT)
    return int(per * n * n) + FIXED_BYTES


def setup_seconds(m: int) -> float:
    """Rough seconds the route stage needs for ``m`` waypoints before its search can stop."""
    return (m + 2) ** 2 / ENTRIES_PER_S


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


def check_memory(m: int, params: PlannerParams, *, available: int | None = None) -> int:
    """Refuse ``m`` waypoints when their travel model would not fit; returns the estimate (bytes).

    Raises
    ------
    ResourceLimitError
        The estimate exceeds ``params.memory_fraction`` of the available memory.
    """
    need = matrix_bytes(m, params.name)
    avail = available_bytes() if available is None else available
    limit = params.memory_fraction * avail
    setup = setup_seconds(m)
    log.info(
        "travel model: %d waypoints, ~%.2f GB for planner %s (limit %.2f GB), ~%.0f s to set up",
        m,
        need / 1e9,
        params.name,
        limit / 1e9,
        setup,
    )
    if setup > params.time_limit_s and need <= limit:
        log.warning(
            "%d waypoints need ~%.0f s to set up the route search, more than the %.0f s time "
            "limit: the route stage will run over it (raise --altitude or --time-limit)",
            m,
            setup,
            params.time_limit_s,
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
    return need
