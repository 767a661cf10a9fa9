"""A thin, silent HiGHS driver: a sparse MILP in, the solution, bound and status out."""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from lmpath.errors import PlanningError

log = logging.getLogger("lmpath")

INF = 1e30  # HiGHS's infinity


@dataclass
class RowBuilder:
    """Collects sparse constraint rows ``lo <= sum a_k x_k <= hi`` in coordinate form."""

    rows: list[np.ndarray] = field(default_factory=list)
    cols: list[np.ndarray] = field(default_factory=list)
    vals: list[np.ndarray] = field(default_factory=list)
    lo: list[np.ndarray] = field(default_factory=list)
    hi: list[np.ndarray] = field(default_factory=list)
    count: int = 0

    def add(self, cols: np.ndarray, vals: np.ndarray | float, lo: object, hi: object) -> None:
        """Add k rows at once: ``cols``/``vals`` have shape (k, terms); ``lo``/``hi`` broadcast to (k,)."""
        cols = np.atleast_2d(np.asarray(cols, dtype=np.int64))
        vals = np.broadcast_to(np.asarray(vals, dtype=np.float64), cols.shape)
        k, terms = cols.shape
        self.rows.append(np.repeat(np.arange(self.count, self.count + k), terms))
        self.cols.append(cols.ravel())
        self.vals.append(np.asarray(vals).ravel())
        self.lo.append(np.broadcast_to(np.asarray(lo, dtype=np.float64), (k,)))
        self.hi.append(np.broadcast_to(np.asarray(hi, dtype=np.float64), (k,)))
        self.count += k


@dataclass(frozen=True)
class MipOutcome:
    """What HiGHS returned."""

    values: np.ndarray | None
    bound: float
    status: str
    seconds: float
    nodes: int


def solve_mip(
    cost: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    integer: np.ndarray,
    rows: RowBuilder,
    *,
    deadline: float,
    start_values: np.ndarray | None = None,
    options: dict[str, bool | float | str] | None = None,
) -> MipOutcome:
    """Minimise ``cost @ x`` over the rows, HiGHS silent, stopping by ``deadline`` (perf_counter)."""
    import highspy

    # highspy.Highs() installs its log callback before any option can be set, which prints the
    # version banner to stdout (HiGHS issues #1932, #2749); the core class stays silent.
    from highspy._core import _Highs

    n = cost.size
    lp = highspy.HighsLp()
    lp.num_col_ = n
    lp.num_row_ = rows.count
    lp.col_cost_ = cost
    lp.col_lower_ = lower
    lp.col_upper_ = upper
    lp.row_lower_ = np.concatenate(rows.lo) if rows.lo else np.zeros(0)
    lp.row_upper_ = np.concatenate(rows.hi) if rows.hi else np.zeros(0)
    a = sp.csc_matrix(
        (np.concatenate(rows.vals), (np.concatenate(rows.rows), np.concatenate(rows.cols))),
        shape=(rows.count, n),
    )
    a.sum_duplicates()
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = a.indptr.astype(np.int32)
    lp.a_matrix_.index_ = a.indices.astype(np.int32)
    lp.a_matrix_.value_ = a.data
    kinds = (highspy.HighsVarType.kContinuous, highspy.HighsVarType.kInteger)
    lp.integrality_ = [kinds[1] if b else kinds[0] for b in integer.tolist()]
    h = _Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("mip_rel_gap", 1e-6)
    for key, value in (options or {}).items():
        h.setOptionValue(key, value)
    h.passModel(lp)
    if start_values is not None:
        sol = highspy.HighsSolution()
        sol.col_value = list(map(float, start_values))
        sol.value_valid = True
        h.setSolution(sol)
    t0 = time.perf_counter()
    # the clock starts after the model is built, so building counts against the caller's limit
    h.setOptionValue("time_limit", float(max(deadline - t0, 1e-3)))
    _run_interruptible(h)
    seconds = time.perf_counter() - t0
    info = h.getInfo()
    status = h.modelStatusToString(h.getModelStatus())
    log.debug(
        "HiGHS: %s in %.2f s, %d cols, %d rows, objective %s, bound %s, gap %s, %d nodes",
        status, seconds, n, rows.count, info.objective_function_value, info.mip_dual_bound,
        info.mip_gap, info.mip_node_count,
    )  # fmt: skip
    if status in ("Infeasible", "Unbounded", "Primal infeasible or unbounded", "Model error"):
        raise PlanningError(f"HiGHS reports the model {status.lower()}; this is a bug in lmpath")
    has_sol = info.primal_solution_status >= 2  # kSolutionStatusFeasible
    values = np.asarray(h.getSolution().col_value) if has_sol else None
    bound = float(info.mip_dual_bound)
    return MipOutcome(values, bound, status, seconds, int(info.mip_node_count))


def _run_interruptible(h: object) -> None:
    """``h.run()`` in a worker thread, so Ctrl-C (or SIGTERM) stops HiGHS within a moment.

    ``run`` blocks in C++, where Python handles no signal: Ctrl-C waited for the time limit.
    The main thread waits in short joins, where signals arrive; on one it asks HiGHS to stop
    through its interrupt callbacks, waits for it and re-raises.
    """
    from highspy._core import cb

    stop, done = threading.Event(), threading.Event()

    def interrupt(kind: object, message: str, out: object, inp: object, user: object) -> None:
        if stop.is_set():
            inp.user_interrupt = True  # type: ignore[attr-defined]

    h.setCallback(interrupt, None)  # type: ignore[attr-defined]
    kinds = cb.HighsCallbackType
    for kind in (kinds.kCallbackMipInterrupt, kinds.kCallbackSimplexInterrupt,
                 kinds.kCallbackIpmInterrupt):  # fmt: skip
        h.startCallback(kind)  # type: ignore[attr-defined]

    def work() -> None:
        try:
            h.run()  # type: ignore[attr-defined]
        finally:
            # as highspy's own threaded solve does: this thread's HiGHS scheduler goes with it
            # (left behind after an interrupt, it aborted the process at exit)
            type(h).resetThreadScheduler(False)  # type: ignore[attr-defined]
            done.set()

    threading.Thread(target=work, name="lmpath-highs", daemon=True).start()
    # an Event, not Thread.join: a join that a signal interrupts returns at once ever after
    # (CPython 3.11), which left HiGHS running
    try:
        while not done.wait(0.1):
            pass
    except BaseException:
        stop.set()
        done.wait()
        raise
