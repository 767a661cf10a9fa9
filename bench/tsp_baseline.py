"""The coverage-tsp tour: fast-tsp cut by the clock (the old call) against LKH's fixed trials.

Instances as in ``bench/heuristic_scaling.py`` (uniform points at the density of m = 100 in a
300 m x 450 m field, launch at a corner). Both solvers get the same matrix in the same process;
fast-tsp runs with the planners' old cap (10 s, returning early once converged), LKH with
``tsp_tour``'s trials (min(n, 500)) and the same cap on its trials.

    python bench/tsp_baseline.py [--sizes 100 500 1000 2000] [--time-limit 10] [--repeat-cap S]
        [--json OUT]

``--repeat-cap S`` reruns LKH with cap S and reports whether it gave the same tour.
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np

from lmpath.planning.tsp import tsp_tour


def instance(m: int, seed: int) -> np.ndarray:
    """Distance matrix (m + 1 nodes, launch = 0) of one seeded instance."""
    rng = np.random.default_rng(seed)
    size = np.array([300.0, 450.0]) * np.sqrt(m / 100)
    xy = np.vstack([[0.0, 0.0], rng.uniform(0, 1, (m, 2)) * size])
    return np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))


def tour_length(d: np.ndarray, order: np.ndarray) -> float:
    """Closed tour length launch -> order -> launch."""
    seq = np.r_[0, order, 0]
    return float(d[seq[:-1], seq[1:]].sum())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 500, 1000, 2000])
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat-cap", type=float, default=0.0)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    rows = []
    print(f"# {platform.node()}, {time.strftime('%Y-%m-%d %H:%M')}, cap {a.time_limit} s")
    print(
        f"{'m':>5} {'fast-tsp m':>11} {'s':>6} {'LKH m':>11} {'s':>6} {'LKH vs fast %':>14}"
        f" {'LKH same':>9}"
    )
    for m in a.sizes:
        d = instance(m, a.seed + m)
        nodes = np.arange(1, m + 1)
        res = {}
        for solver in ("fast-tsp", "lkh"):
            t0 = time.perf_counter()
            order = tsp_tour(d, nodes, time_limit_s=a.time_limit, solver=solver)
            res[solver] = (tour_length(d, order), time.perf_counter() - t0)
        same = "-"
        if a.repeat_cap > 0:
            again = tsp_tour(d, nodes, time_limit_s=a.repeat_cap, solver="lkh")
            same = "yes" if again.tolist() == order.tolist() else "no"
        (fl, fs), (ll, ls) = res["fast-tsp"], res["lkh"]
        diff = 100 * (ll - fl) / fl
        print(
            f"{m:>5} {fl:>11.1f} {fs:>6.1f} {ll:>11.1f} {ls:>6.1f} {diff:>14.3f} {same:>9}",
            flush=True,
        )
        rows.append(
            {
                "m": m,
                "fast_tsp_m": fl,
                "fast_tsp_s": fs,
                "lkh_m": ll,
                "lkh_s": ls,
                "diff_pct": diff,
                "lkh_same": same,
            }
        )
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
