"""GILS-RVND against greedy + 2-opt on seeded instances of m = 100 ... 2000 waypoints.

Instances: m uniform points in a 300 m x 450 m field scaled so that the point density stays that of
m = 100 (side x sqrt(m / 100)), launch at a corner, v = 10 m/s, a smooth random prior p (a sum of
three Gaussian bumps). Both methods run on the same matrix in the same process.

    python bench/heuristic_scaling.py [--sizes 100 500 1000 2000] [--time-limit 60] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np

from lmpath.planning import solve_min_latency


def instance(m: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Time matrix (m + 1 nodes, launch = 0) and weights of one seeded instance."""
    rng = np.random.default_rng(seed)
    s = np.sqrt(m / 100)
    size = np.array([300.0, 450.0]) * s
    xy = np.vstack([[0.0, 0.0], rng.uniform(0, 1, (m, 2)) * size])
    centres = rng.uniform(0, 1, (3, 2)) * size
    p = sum(
        np.exp(-np.sum((xy - c) ** 2, axis=1) / (2 * (0.15 * size.mean()) ** 2)) for c in centres
    )
    p = np.asarray(p) + 0.02
    p[0] = 0.0
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    return d / 10.0, p / p.sum()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 500, 1000, 2000])
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    rows = []
    print(
        f"# {platform.node()} {platform.processor() or platform.machine()}, {time.strftime('%Y-%m-%d')}"
    )
    print(f"{'m':>5} {'greedy+2opt':>12} {'s':>6} {'gils-rvnd':>12} {'s':>6} {'improvement %':>14}")
    for m in a.sizes:
        t, w = instance(m, a.seed + m)
        g = solve_min_latency(t, w, 0, method="greedy", time_limit_s=a.time_limit)
        h = solve_min_latency(t, w, 0, method="gils-rvnd", time_limit_s=a.time_limit, seed=a.seed)
        imp = 100 * (g.objective - h.objective) / g.objective
        print(
            f"{m:>5} {g.objective:>12.2f} {g.seconds:>6.1f} {h.objective:>12.2f} {h.seconds:>6.1f} {imp:>14.2f}"
        )
        rows.append(
            {
                "m": m,
                "greedy_2opt": g.objective,
                "greedy_s": g.seconds,
                "gils_rvnd": h.objective,
                "gils_s": h.seconds,
                "improvement_pct": imp,
            }
        )
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
