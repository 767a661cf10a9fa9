"""Time to proven optimality against m: the paper's big-M ILP against ``solve_exact``, side by side.

Instances (seeded, the same for both): m waypoints uniform in 300 m x 450 m, launch at the corner
(0, 0), speed 10 m/s, weights from a sum of 2-3 Gaussian bumps, normalised. Once the paper ILP fails
to prove a size within the limit, larger sizes skip it (``--paper-max`` caps it too).

Usage::

    python bench/exact_scaling.py --sizes 6,8,10,15,20,25,30 --time-limit 60 --json out.json
    python bench/exact_scaling.py --sizes 20,22 --instances 3 --paper-max 0
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
from datetime import UTC, datetime

import numpy as np

from lmpath.planning.exact import solve_exact, solve_paper_ilp
from lmpath.planning.result import LatencyResult


def bench_instance(m: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and weights of the seeded instance with m waypoints (node 0 is the launch)."""
    rng = np.random.default_rng([seed, m])
    pts = np.vstack([[0.0, 0.0], rng.uniform((0, 0), (300, 450), size=(m, 2))])
    times = np.linalg.norm(pts[:, None] - pts[None], axis=2) / 10.0
    k = int(rng.integers(2, 4))
    centres = rng.uniform((0, 0), (300, 450), size=(k, 2))
    sigma = rng.uniform(40, 120, size=k)
    height = rng.uniform(0.5, 1.0, size=k)
    d2 = ((pts[:, None, :] - centres[None]) ** 2).sum(axis=2)
    weights = (height * np.exp(-d2 / (2 * sigma**2))).sum(axis=1)
    weights[0] = 0.0
    return times, weights / weights.sum()


def _cell(res: LatencyResult | None) -> tuple[str, str]:
    if res is None:
        return "skipped", "-"
    gap = "-" if res.gap is None else f"{100 * res.gap:.2f}%"
    return f"{res.seconds:.2f}", gap


def _agree(a: LatencyResult | None, b: LatencyResult) -> str:
    if a is None:
        return "-"
    same = abs(a.objective - b.objective) <= 1e-6 * max(1.0, abs(b.objective))
    if a.proven_optimal and b.proven_optimal:
        return "equal" if same else "DIFFER"
    return "equal" if same else f"exact {'<' if b.objective < a.objective else '>'} ilp"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="6,8,10,12,15,18,20,22,25,30")
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--instances", type=int, default=1, help="seeded instances per size")
    ap.add_argument("--paper-max", type=int, default=12, help="largest m to give the paper ILP")
    ap.add_argument("--json", help="write the records here")
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",") if s]
    print(f"# exact_scaling  {datetime.now(UTC):%Y-%m-%d %H:%M} UTC  {platform.node()}")
    print(f"# time limit {args.time_limit:g} s, seed {args.seed}")
    head = f"{'m':>3} {'seed':>4} | {'paper-ilp s':>11} {'gap':>8} | {'exact s':>8} {'gap':>7} {'method':>10} | check"
    print(head)
    print("-" * len(head))
    records = []
    paper_ok = True
    for m, k in ((m, k) for m in sizes for k in range(args.instances)):
        times, weights = bench_instance(m, args.seed + k)
        paper = None
        if paper_ok and m <= args.paper_max:
            paper = solve_paper_ilp(times, weights, 0, time_limit_s=args.time_limit)
            paper_ok = paper.proven_optimal
        exact = solve_exact(times, weights, 0, time_limit_s=args.time_limit)
        ps, pg = _cell(paper)
        es, eg = _cell(exact)
        check = _agree(paper, exact)
        print(
            f"{m:>3} {args.seed + k:>4} | {ps:>11} {pg:>8} | {es:>8} {eg:>7} {exact.method:>10} | {check}",
            flush=True,
        )
        records.append(
            {
                "m": m,
                "seed": args.seed + k,
                "paper_seconds": None if paper is None else paper.seconds,
                "paper_gap": None if paper is None else paper.gap,
                "paper_objective": None if paper is None else paper.objective,
                "exact_seconds": exact.seconds,
                "exact_gap": exact.gap,
                "exact_objective": exact.objective,
                "exact_method": exact.method,
                "check": check,
            }
        )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"time_limit_s": args.time_limit, "seed": args.seed, "rows": records}, fh)
    return 0


if __name__ == "__main__":
    sys.exit(main())
