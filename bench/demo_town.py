"""Time the demo-town generator per layout and per stage, on one core.

Usage: ``python bench/demo_town.py [--seeds 3] [--size 600x400] [--gsd 0.5]``

The baseline, measured in the same run, is the floor any polygon-burning generator pays: one
``rasterio.features.rasterize`` of the town's class polygons into the grid (``burn_classes``). The
target is ``make_town()`` under 5 s on one core for the default size.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core

import numpy as np

from lmpath.demo import make_town
from lmpath.demo.cars import car_count, place_cars
from lmpath.demo.layouts import LAYOUTS
from lmpath.demo.render import Grid, burn_classes, render_image


def _stages(layout: str, seed: int, size: tuple[float, float], gsd: float) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    bp = LAYOUTS.get(layout)(rng, *size)
    t1 = time.perf_counter()
    grid = Grid.for_blueprint(bp, gsd)
    classes = burn_classes(bp, grid)
    t2 = time.perf_counter()
    cars = place_cars(bp, grid, classes, rng, car_count(*size))
    t3 = time.perf_counter()
    render_image(bp, grid, classes, cars.xy, cars.heading, rng)
    t4 = time.perf_counter()
    return {"layout": t1 - t0, "burn": t2 - t1, "cars": t3 - t2, "render": t4 - t3}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--size", default="600x400")
    ap.add_argument("--gsd", type=float, default=0.5)
    args = ap.parse_args()
    w, h = (float(v) for v in args.size.split("x"))
    print(f"make_town, {args.size} m at {args.gsd} m/px, median of {args.seeds} seeds, one core")
    print(
        "| layout | make_town s | layout s | burn (baseline) s | cars s | render s | total / baseline |"
    )
    print("|---|---|---|---|---|---|---|")
    for layout in LAYOUTS.names():
        totals, parts = [], []
        for seed in range(args.seeds):
            t = time.perf_counter()
            make_town(seed, layout=layout, size_m=(w, h), gsd_m=args.gsd)
            totals.append(time.perf_counter() - t)
            parts.append(_stages(layout, seed, (w, h), args.gsd))
        med = {k: statistics.median(p[k] for p in parts) for k in parts[0]}
        total = statistics.median(totals)
        print(
            f"| {layout} | {total:.2f} | {med['layout']:.2f} | {med['burn']:.2f} | {med['cars']:.2f} "
            f"| {med['render']:.2f} | {total / med['burn']:.1f}x |"
        )


if __name__ == "__main__":
    main()
