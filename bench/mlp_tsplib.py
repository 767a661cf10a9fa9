"""The min-time solver on TSPLIB minimum latency instances (p_i = 1, depot return counted).

    python bench/mlp_tsplib.py --instances DIR --values CSV [--time-limit S] [--method M] [--json OUT]

Prints instance, published optimum, ours, gap % and seconds per instance; ``--json`` writes the
same records (``instance``, ``published``, ``ours``, ``gap_pct``, ``seconds``). Instances without a
published value are skipped.
"""

from __future__ import annotations

import argparse
import csv
import json
import platform
import time
from pathlib import Path

import numpy as np

from lmpath.planning import solve_min_latency
from lmpath.planning.tsplib import read_tsplib


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", required=True, type=Path)
    ap.add_argument("--values", required=True, type=Path)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--method", default="gils-rvnd")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", nargs="*", default=None, help="instance names to run")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    with a.values.open(encoding="utf-8") as f:
        published = {
            r["instance"]: float(r["optimal_latency_return_counted"]) for r in csv.DictReader(f)
        }
    rows = []
    print(
        f"# {platform.node()}, {time.strftime('%Y-%m-%d')}, method {a.method}, limit {a.time_limit} s"
    )
    print(f"{'instance':<10} {'n':>4} {'published':>10} {'ours':>10} {'gap %':>7} {'seconds':>8}")
    for name, best in published.items():
        if a.only and name not in a.only:
            continue
        path = a.instances / f"{name}.tsp"
        if not path.exists():
            print(f"{name:<10} missing {path}")
            continue
        d = read_tsplib(path)
        res = solve_min_latency(
            d,
            np.ones(len(d)),
            0,
            method=a.method,
            time_limit_s=a.time_limit,
            seed=a.seed,
            count_return=True,
        )
        gap = 100 * (res.objective - best) / best
        print(
            f"{name:<10} {len(d):>4} {best:>10.0f} {res.objective:>10.0f} {gap:>7.2f} {res.seconds:>8.1f}"
        )
        rows.append(
            {
                "instance": name,
                "published": best,
                "ours": res.objective,
                "gap_pct": gap,
                "seconds": res.seconds,
            }
        )
    if rows:
        print(
            f"mean gap {np.mean([r['gap_pct'] for r in rows]):.3f} %, "
            f"{sum(r['gap_pct'] <= 1e-9 for r in rows)}/{len(rows)} at 0.00 %"
        )
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
