r"""A multi-commodity flow MILP with precedence variables for the weighted minimum-latency path.

Number the start :math:`0` and the waypoints :math:`V = \{1..m\}`. Binary :math:`x_{ab}` says the
route flies arc :math:`(a, b)` (the tour closes with an arc back to 0, costed only when the return
counts). For each waypoint :math:`j`, a unit of commodity :math:`j` flows from 0 to :math:`j` along
the route, :math:`z^j_{ab} \in [0, 1]`, so the arrival time is
:math:`t_j = \sum_{ab} c_{ab} z^j_{ab}`. Continuous :math:`y_{kj}` says :math:`k` is visited before
:math:`j`:

.. math::

    \min \sum_{j \in V} w_j \sum_{(a,b)} c_{ab} z^j_{ab} + r \sum_{(a,b)} c_{ab} x_{ab}
    \quad\text{s.t.}\quad
    \sum_b x_{ab} = \sum_b x_{ba} = 1, \qquad
    z^j_{aj} = x_{aj}, \qquad z^j_{ab} \le x_{ab},

.. math::

    \sum_b z^j_{0b} = 1, \qquad
    \sum_a z^j_{ak} = \sum_b z^j_{kb} = y_{kj} \;\; (k \ne j), \qquad
    y_{kj} + y_{jk} = 1.

Commodity :math:`j` passes node :math:`k` exactly when :math:`k` precedes :math:`j`, and of two
waypoints one precedes the other; these precedence rows are what make the LP strong. Measured on
seeded instances with m = 6-25: the LP bound lies 0-6 % under the optimum (14-41 % without the
precedence rows, 21-36 % for a single-commodity flow, about 0 for the paper's big-M rows), and HiGHS
usually closes the rest at the root. The model has :math:`O(m^3)` columns and its LP gets slow past
m = 20, so :func:`~lmpath.planning.exact.solve_exact` uses it only above the subset DP's range.
"""

from __future__ import annotations

import numpy as np

from lmpath.planning.exact._highs import MipOutcome, RowBuilder, solve_mip
from lmpath.planning.exact._instance import Instance

#: HiGHS options for this model, measured on the bench instance at m = 18 (2 loaded cores): 45 s
#: with the defaults, 29 s without presolve and primal heuristics, 9 s with the root heuristics
#: (feasibility jump, RINS, RENS, reduced-cost) off too. The warm start already supplies a
#: near-optimal incumbent; the work that remains is the proof.
TUNING: dict[str, bool | float | str] = {
    "presolve": "off",
    "mip_heuristic_effort": 0.0,
    "mip_heuristic_run_feasibility_jump": False,
    "mip_heuristic_run_rins": False,
    "mip_heuristic_run_rens": False,
    "mip_heuristic_run_root_reduced_cost": False,
}


class FlowModel:
    """Column layout and rows of the flow MILP on a local numbering (0 = start, 1..m = waypoints).

    Parameters
    ----------
    inst
        The instance; its waypoints are renumbered 1..m in ascending order of their node index.
    """

    def __init__(self, inst: Instance) -> None:
        self.inst = inst
        self.nodes = np.r_[inst.start, inst.others]  # local -> original index
        n = self.n = self.nodes.size
        self.c = inst.times[np.ix_(self.nodes, self.nodes)]
        self.w = inst.weights[self.nodes]
        off = ~np.eye(n, dtype=bool)
        self.x = np.full((n, n), -1, dtype=np.int64)
        self.x[off] = np.arange(n * (n - 1))
        col = n * (n - 1)
        # z[j, a, b]: commodity j on arc (a, b), a != j, b not in {0, j, a}
        a_, b_, j_ = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing="ij")
        valid = (j_ > 0) & (a_ != j_) & (b_ > 0) & (b_ != j_) & (a_ != b_)
        self.z = np.full((n, n, n), -1, dtype=np.int64)
        zj, za, zb = j_[valid], a_[valid], b_[valid]
        self.z[zj, za, zb] = col + np.arange(zj.size)
        self.zj, self.za, self.zb = zj, za, zb
        col += zj.size
        self.y = np.full((n, n), -1, dtype=np.int64)
        yk, yj = np.nonzero(off & (np.arange(n)[:, None] > 0) & (np.arange(n)[None, :] > 0))
        self.y[yk, yj] = col + np.arange(yk.size)
        col += yk.size
        self.ncol = col

    def rows(self) -> RowBuilder:
        """All constraint rows."""
        n, x, z, y = self.n, self.x, self.z, self.y
        rows = RowBuilder()
        nodes = np.arange(n)
        rows.add(np.array([x[a][x[a] >= 0] for a in nodes]), 1.0, 1.0, 1.0)
        rows.add(np.array([x[:, b][x[:, b] >= 0] for b in nodes]), 1.0, 1.0, 1.0)
        wp = nodes[1:]
        # commodity j leaves the start once: sum_b z^j_0b + x_0j = 1
        rows.add(np.array([np.r_[z[j, 0][z[j, 0] >= 0], x[0, j]] for j in wp]), 1.0, 1.0, 1.0)
        jj, kk = np.nonzero((y >= 0).T)  # pairs (j, k), k != j, both waypoints
        inflow = [np.r_[z[j, :, k][z[j, :, k] >= 0], y[k, j]] for j, k in zip(jj, kk, strict=True)]
        outflow = [
            np.r_[z[j, k][z[j, k] >= 0], x[k, j], y[k, j]] for j, k in zip(jj, kk, strict=True)
        ]
        if inflow:
            terms_in = np.r_[np.ones(len(inflow[0]) - 1), -1.0]
            rows.add(np.array(inflow), terms_in, 0.0, 0.0)
            terms_out = np.r_[np.ones(len(outflow[0]) - 1), -1.0]
            rows.add(np.array(outflow), terms_out, 0.0, 0.0)
        zc = z[self.zj, self.za, self.zb]
        rows.add(np.stack([zc, x[self.za, self.zb]], axis=1), np.array([1.0, -1.0]), -np.inf, 0.0)
        k, j = np.nonzero(np.triu(y >= 0))
        if k.size:
            rows.add(np.stack([y[k, j], y[j, k]], axis=1), 1.0, 1.0, 1.0)
        return rows

    def cost(self) -> np.ndarray:
        """Objective coefficients."""
        c, w = self.c, self.w
        cost = np.zeros(self.ncol)
        cost[self.z[self.zj, self.za, self.zb]] = w[self.zj] * c[self.za, self.zb]
        a, b = np.nonzero(self.x >= 0)
        cost[self.x[a, b]] += np.where(b > 0, w[b], 0.0) * c[a, b] + self.inst.ret * c[a, b]
        return cost

    def values_of(self, order: np.ndarray) -> np.ndarray:
        """The column values of the route ``start -> order -> start`` (original node indices)."""
        local = {int(v): i for i, v in enumerate(self.nodes)}
        path = [0, *(local[int(v)] for v in order)]
        vals = np.zeros(self.ncol)
        for a, b in zip(path, [*path[1:], 0], strict=True):
            vals[self.x[a, b]] = 1.0
        for pos_j in range(1, len(path)):
            j = path[pos_j]
            for pos in range(1, pos_j):
                vals[self.y[path[pos], j]] = 1.0
                vals[self.z[j, path[pos - 1], path[pos]]] = 1.0
        return vals

    def order_of(self, values: np.ndarray) -> np.ndarray:
        """Visit order (original node indices) from a solution vector."""
        succ = np.zeros((self.n, self.n))
        off = self.x >= 0
        succ[off] = values[self.x[off]]
        order: list[int] = []
        here = 0
        for _ in range(self.n - 1):
            here = int(np.argmax(succ[here]))
            if here == 0 or here in order:
                break
            order.append(here)
        return self.nodes[np.array(order, dtype=np.int64)]


def solve_flow(
    inst: Instance, *, deadline: float, incumbent: np.ndarray | None = None
) -> tuple[np.ndarray | None, MipOutcome]:
    """Solve the flow MILP; returns the order found (None without one) and HiGHS's outcome."""
    model = FlowModel(inst)
    lower = np.zeros(model.ncol)
    upper = np.ones(model.ncol)
    integer = np.zeros(model.ncol, dtype=bool)
    integer[: model.n * (model.n - 1)] = True
    start = None if incumbent is None else model.values_of(incumbent)
    out = solve_mip(
        model.cost(),
        lower,
        upper,
        integer,
        model.rows(),
        deadline=deadline,
        start_values=start,
        options=TUNING,
    )
    order = None if out.values is None else model.order_of(out.values)
    return order, out
