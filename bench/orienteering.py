"""The budget planner's orienteering solver on OPLib instances against the EA4OP solutions.

    python bench/orienteering.py --data DIR [--time-limit S] [--max-iterations K] [--only NAME ...]
        [--json OUT]

DIR is ``shared/data/op``: ``oplib/instances/gen*/NAME.oplib`` with ``oplib/solutions/ea4op/gen*/NAME.sol``.
Scores include the depot's, as the .sol files do. EA4OP values are heuristic, not proven optima.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

from lmpath.planning.orienteering import solve_orienteering
from lmpath.planning.tsplib import parse_tsplib, read_tsplib


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", required=True, type=Path)
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-iterations", type=int, default=None, help="PyVRP iterations per run")
    ap.add_argument("--only", nargs="+", default=None, help="instance names (default: all)")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    rows = []
    print(
        f"# {platform.node()}, {time.strftime('%Y-%m-%d')}, limit {a.time_limit} s,"
        f" max iterations {a.max_iterations or 'default'}"
    )
    print(
        f"{'instance':<24} {'limit':>7} {'EA4OP':>6} {'ours':>6} {'diff %':>7} {'length':>8} {'s':>5}"
    )
    for inst in sorted((a.data / "oplib" / "instances").glob("gen*/*.oplib")):
        sol = a.data / "oplib" / "solutions" / "ea4op" / inst.parent.name / (inst.stem + ".sol")
        if not sol.exists() or (a.only and inst.stem not in a.only):
            continue
        head, sec = parse_tsplib(inst)
        ref = float(parse_tsplib(sol)[0]["ROUTE_SCORE"])
        d = read_tsplib(inst)
        score = np.array([float(r[1]) for r in sec["NODE_SCORE_SECTION"]])
        limit = float(head["COST_LIMIT"])
        kw = {} if a.max_iterations is None else {"max_iterations": a.max_iterations}
        res = solve_orienteering(
            d, score, 0, max_distance=limit, time_limit_s=a.time_limit, seed=a.seed, **kw
        )
        ours = res.prize + score[0]
        diff = 100 * (ours - ref) / ref
        assert res.length <= limit + 1e-9, f"{inst.name}: tour {res.length} over the limit {limit}"
        print(
            f"{inst.stem:<24} {limit:>7.0f} {ref:>6.0f} {ours:>6.0f} {diff:>7.2f} {res.length:>8.0f} {res.seconds:>5.1f}"
        )
        rows.append(
            {
                "instance": inst.stem,
                "cost_limit": limit,
                "ea4op": ref,
                "ours": ours,
                "diff_pct": diff,
                "length": res.length,
                "seconds": res.seconds,
            }
        )
    if rows:
        diffs = np.array([r["diff_pct"] for r in rows])
        print(f"mean diff {diffs.mean():.2f} %, >= EA4OP on {int((diffs >= 0).sum())}/{len(rows)}")
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
