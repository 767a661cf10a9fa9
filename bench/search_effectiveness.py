"""Search effectiveness: scenario x planner, time-to-find against the coverage-tsp baseline.

For every scenario the pipeline plans once with the baseline (coverage-tsp), every other planner
re-plans on the same waypoints and travel model, and all routes are flown over the same targets
(waypoint mode: a photo at each search waypoint, p_detect 1). Targets are ground-truth cars drawn
at random (50 as in the paper, and 500): in the synthetic town from its cars (placed by the demo's
fixed rule), in the Potsdam crop from its 4 cars (one per connected component of class 5).

Every scenario is run with the prior the offline segmenter makes from the image (``/segmenter``)
and with a ground-truth context prior (``/gt-context``): what a perfect segmentation of the labels
would give, to tell the prior's errors from the planners'. In the towns that is each pixel's
largest weight among the offline labels for "car" whose classes hold the pixel's ground-truth class;
in the Potsdam crop, the impervious-surface class (the crop's classes are ISPRS ones, not lmpath's).
The towns also get two reference priors, upper bounds, not methods: ``/class-density`` gives each
pixel the measured car density of its ground-truth class, the best any prior made of labels could do
(perfect segmentation, ideal label weights); ``/oracle`` puts the mass on the cars themselves, the
best any prior could do on that lattice and camera.

Usage::

    python bench/search_effectiveness.py --data ../shared/data [--towns grid:0,suburb:0]
        [--n-targets 50,500] [--time-limit 5] [--json OUT.json] [--reports DIR]
        [--context-model MODEL.npz]   # also a /context row per town: --segmenter context
"""

from __future__ import annotations

import argparse
import itertools
import json
import platform
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from lmpath.errors import LmpathError
from lmpath.labels import get_labels
from lmpath.params import LabelParams, Params
from lmpath.raster_io import write_geotiff
from lmpath.report import write_report
from lmpath.simulation.evaluate import evaluate_routes
from lmpath.simulation.runner import build_report_context, flight_model, parse_planners, plan_all
from lmpath.simulation.scenarios import (
    POTSDAM_IMPERVIOUS_CLASS,
    Scenario,
    pick_targets,
    potsdam_scenario,
    town_scenario,
    write_scenario,
)
from lmpath.simulation.targets import inside_area, load_target_points
from lmpath.types import GeoRaster
from lmpath.vocabulary import classes_for

PLANNERS = "min-time,threshold,budget,lawnmower,coverage-tsp"
BASELINE = "coverage-tsp"


def _runs(args: argparse.Namespace, work: Path) -> list[tuple[str, Scenario, dict[str, Any]]]:
    """(row name, scenario, pipeline inputs) for every scenario asked for."""
    runs: list[tuple[str, Scenario, dict[str, Any]]] = []
    for spec in filter(None, args.towns.split(",")):
        layout, _, seed = spec.partition(":")
        try:
            s = town_scenario(int(seed or 0), layout=layout)
        except ImportError:
            print("lmpath.demo is not installed here: town scenarios skipped", file=sys.stderr)
            break
        files = write_scenario(s, work / s.name)
        common = {"plan": files.plan, "cars": files.cars}
        runs.append((f"{s.name}/segmenter", s, {**common, "imagery": str(files.image)}))
        if args.context_model is not None:  # the same image through --segmenter context
            ctx = {"segmenter": "context", "model": str(args.context_model)}
            runs.append((f"{s.name}/context", s, {**common, "imagery": str(files.image), **ctx}))
        if s.classes is not None:
            gt_path = write_geotiff(work / s.name / "gt-context.tif", context_prior(s.classes))
            runs.append((f"{s.name}/gt-context", s, {**common, "prior": gt_path}))
            density_path = write_geotiff(
                work / s.name / "class-density.tif", class_density_prior(s)
            )
            runs.append((f"{s.name}/class-density", s, {**common, "prior": density_path}))
            oracle_path = write_geotiff(work / s.name / "oracle.tif", oracle_prior(s))
            runs.append((f"{s.name}/oracle", s, {**common, "prior": oracle_path}))
    if args.data is not None:
        s = potsdam_scenario(args.data)
        files = write_scenario(s, work / s.name)
        assert s.classes is not None
        gt = s.classes.with_data((s.classes.data == POTSDAM_IMPERVIOUS_CLASS).astype(np.float32))
        gt_path = write_geotiff(work / s.name / "gt-context-prior.tif", gt)
        common = {"plan": files.plan, "cars": files.cars}
        runs.append(("potsdam/segmenter", s, {**common, "imagery": str(files.image)}))
        runs.append(("potsdam/gt-context", s, {**common, "prior": gt_path}))
    return runs


def oracle_prior(s: Scenario, radius_m: float = 2.5) -> GeoRaster:
    """The prior that knows where every car is: equal mass on a small disc at each car.

    Not a method: the upper bound of what any prior could give these planners on this lattice.
    """
    grid = s.classes if s.classes is not None else s.image
    heat = np.zeros((grid.height, grid.width), np.float32)
    rows, cols = grid.xy_to_rowcol(s.candidates_xy)
    r = int(np.ceil(radius_m / grid.pixel_size[0]))
    dy, dx = np.mgrid[-r : r + 1, -r : r + 1]
    disc = (dy**2 + dx**2) <= r * r
    for row, col in zip(rows, cols, strict=True):
        rr, cc = row + dy[disc], col + dx[disc]
        ok = (rr >= 0) & (rr < grid.height) & (cc >= 0) & (cc < grid.width)
        heat[rr[ok], cc[ok]] = 1.0
    return grid.with_data(heat)


def class_density_prior(s: Scenario) -> GeoRaster:
    """Per pixel, the true car density of its ground-truth class (cars per pixel of that class).

    Not a method: the best any prior built from labels could do, even with a perfect segmentation
    and label weights equal to the measured density of each class, because the town's rule places
    cars uniformly within a class (stalls, kerb slots, driveways), so nothing finer than the class
    is knowable from the image.
    """
    assert s.classes is not None
    c = s.classes.data
    rows, cols = s.classes.xy_to_rowcol(s.candidates_xy)
    under = c[rows, cols]
    heat = np.zeros(c.shape, np.float32)
    for k in np.unique(c):
        heat[c == k] = np.count_nonzero(under == k) / np.count_nonzero(c == k)
    return s.classes.with_data(heat)


def context_prior(classes: GeoRaster, target: str = "car") -> GeoRaster:
    """Per pixel, the largest offline label weight whose classes hold its ground-truth class."""
    labels = get_labels(target, LabelParams())
    heat = np.zeros(classes.data.shape, np.float32)
    for lab in labels.labels:
        covered = np.isin(classes.data, [int(c) for c in classes_for(lab.label) or ()])
        heat = np.where(covered, np.maximum(heat, lab.weight), heat)
    return classes.with_data(heat)


def prior_spread(outcome: Any) -> dict[str, float]:
    """How broad the prior is: area share above 5 % of its peak, effective number of cells."""
    heat = np.asarray(outcome.heatmap.data, dtype=np.float64)[outcome.mask]
    p = outcome.waypoints.p
    return {
        "prior_area_share": float(np.mean(heat > 0.05 * heat.max())) if heat.size else 0.0,
        "effective_cells": float(1.0 / np.sum(p**2)),
        "m": len(p),
    }


def _params(s: Scenario, args: argparse.Namespace) -> Params:
    p = Params().replace("planner", time_limit_s=args.time_limit, seed=args.seed, **s.planner)
    p = p.replace("survey", **s.survey) if s.survey else p
    if args.altitude is not None and s.name.startswith("town"):
        p = p.replace("survey", altitude_m=args.altitude)
    if args.uniform_share:
        p = p.replace("prior", uniform_share=args.uniform_share)
    if args.cell_weighting is not None:
        p = p.replace("survey", cell_weighting=args.cell_weighting)
    return p


def _run_params(s: Scenario, args: argparse.Namespace, inputs: dict[str, Any]) -> Params:
    p = _params(s, args)
    if "segmenter" in inputs:
        p = p.replace("prior", segmenter=inputs["segmenter"], model=inputs["model"])
    return p


def _row(
    name: str, n: int, yaw: str, planner: str, rec: dict[str, Any], base: dict[str, Any]
) -> dict[str, Any]:
    mean, bmean = rec["mean_time_s"], base["mean_time_s"]
    return {
        "scenario": name,
        "n_targets": n,
        "yaw": yaw,
        "planner": planner,
        "mean_time_s": mean,
        "ratio_to_baseline": None if mean is None or not bmean else mean / bmean,
        "median_time_s": rec["median_time_s"],
        "p90_time_s": rec["p90_time_s"],
        "found_fraction": rec["found_fraction"],
        "penalised_mean_time_s": rec["penalised_mean_time_s"],
        "penalised_ratio": rec["penalised_mean_time_s"] / base["penalised_mean_time_s"],
        "win_rate": rec["win_rate_vs_baseline"],
        "win_rate_ci95": rec["win_rate_ci95"],
        "path_length_m": rec["route_path_length_m"],
        "n_waypoints_visited": rec["n_waypoints_visited"],
    }


def _fmt(v: Any, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def print_table(rows: list[dict[str, Any]]) -> None:
    """The result table, one line per scenario x targets x planner."""
    head = (
        f"{'scenario':<26} {'n':>4} {'yaw':<7} {'planner':<13} {'mean s':>8} {'ratio':>6} {'median':>7} "
        f"{'p90':>7} {'found':>6} {'pen.mean':>8} {'pen.ratio':>9} {'win rate':>8} {'95% CI':>13} "
        f"{'path m':>7} {'wps':>4}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        ci = r["win_rate_ci95"]
        print(
            f"{r['scenario']:<26} {r['n_targets']:>4} {r['yaw']:<7} {r['planner']:<13} "
            f"{_fmt(r['mean_time_s'], '8.1f')} {_fmt(r['ratio_to_baseline'], '6.2f')} "
            f"{_fmt(r['median_time_s'], '7.1f')} {_fmt(r['p90_time_s'], '7.1f')} "
            f"{r['found_fraction']:>6.0%} {r['penalised_mean_time_s']:>8.1f} {r['penalised_ratio']:>9.2f} "
            f"{r['win_rate']:>8.0%} {'' if ci is None else f'[{ci[0]:.2f}, {ci[1]:.2f}]':>13} "
            f"{r['path_length_m']:>7.0f} {r['n_waypoints_visited']:>4}"
        )


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns the exit code."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--data", type=Path, default=None, help="the shared data folder (Potsdam crop)")
    ap.add_argument(
        "--towns",
        default="grid:0,grid:1,grid:2,suburb:0,industrial:0",
        help="town layouts and seeds, LAYOUT:SEED,... ('' for none)",
    )
    ap.add_argument("--n-targets", default="50,500", help="target counts, comma-separated")
    ap.add_argument("--planners", default=PLANNERS)
    ap.add_argument(
        "--time-limit", type=float, default=5.0, help="solver time limit per planner (s)"
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--altitude", type=float, default=None, help="town flight altitude (m; default: lmpath's)"
    )
    ap.add_argument(
        "--cell-weighting",
        choices=["paper", "mass"],
        default=None,
        help="waypoint probabilities: the paper's mean cell density or the cell mass (default: lmpath's)",
    )
    ap.add_argument(
        "--uniform-share",
        type=float,
        default=0.0,
        help="share of the prior spread uniformly over the area ([prior] uniform_share)",
    )
    ap.add_argument(
        "--context-model",
        type=Path,
        default=None,
        help="also plan each town with --segmenter context and this model file (row /context)",
    )
    ap.add_argument("--mode", choices=["waypoint", "sweep"], default="waypoint")
    ap.add_argument("--yaw", default="fixed,heading", help="camera yaw models: fixed, heading")
    ap.add_argument("--json", type=Path, default=None, help="write the rows as JSON here")
    ap.add_argument(
        "--reports", type=Path, default=None, help="write one report.html per scenario here"
    )
    args = ap.parse_args(argv)
    from lmpath.planning import planners as registry

    wanted = [n for n in args.planners.split(",") if n]
    missing = [n for n in wanted if n not in registry]
    if missing:
        print(f"planners not available here (left out): {', '.join(missing)}", file=sys.stderr)
    names = parse_planners(",".join(n for n in wanted if n in registry), BASELINE)
    counts = [int(c) for c in args.n_targets.split(",")]
    rows: list[dict[str, Any]] = []
    failures: list[str] = []
    spreads: dict[str, dict[str, float]] = {}
    t_all = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="lmpath-bench-") as tmp:
        for name, scen, inputs in _runs(args, Path(tmp)):
            t0 = time.perf_counter()
            try:
                planned = plan_all(
                    inputs["plan"],
                    _run_params(scen, args, inputs),
                    names,
                    imagery=inputs.get("imagery"),
                    prior=inputs.get("prior"),
                )
            except LmpathError as exc:  # reported, not hidden: the table says why
                print(f"{name}: FAILED: {exc}", file=sys.stderr)
                failures.append(f"{name}: {exc}")
                continue
            area = planned.outcome.area
            cars = load_target_points(inputs["cars"], area.frame)
            cars = cars[inside_area(area, cars)]
            for yaw, n in itertools.product(args.yaw.split(","), counts):
                flight = flight_model(planned.outcome, mode=args.mode, yaw=yaw)
                xy = pick_targets(cars, n, rng=args.seed)
                ev = evaluate_routes(planned.routes, xy, flight, baseline=BASELINE, seed=args.seed)
                rec = ev.to_dict()["planners"]
                rows += [_row(name, n, yaw, p, rec[p], rec[BASELINE]) for p in names]
                if args.reports is not None and n == counts[0]:
                    ctx = build_report_context(planned.outcome, ev, (scen.notes,), show=names[1])
                    folder = args.reports / f"{name.replace('/', '-')}-{yaw}"
                    write_report(folder / "report.html", context=ctx)
            spread = prior_spread(planned.outcome)
            spreads[name] = spread
            print(
                f"{name}: {len(cars)} cars, {len(planned.outcome.waypoints)} waypoints, prior on "
                f"{spread['prior_area_share']:.0%} of the area, effective cells "
                f"{spread['effective_cells']:.0f}, {time.perf_counter() - t0:.1f} s",
                file=sys.stderr,
            )
    print(
        f"# search effectiveness, baseline {BASELINE}, {args.mode} mode, seed {args.seed}, "
        f"solver time limit {args.time_limit} s, town altitude "
        f"{args.altitude or Params().survey.altitude_m} m; {platform.node()} "
        f"{platform.machine()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
        f"{time.perf_counter() - t_all:.0f} s"
    )
    print_table(rows)
    print(
        "\nprior spread (share of the searchable area above 5 % of the peak; 1 / sum p_i^2 of m):"
    )
    for name, sp in spreads.items():
        print(
            f"  {name:<26} {sp['prior_area_share']:6.0%}   {sp['effective_cells']:5.1f} of {sp['m']}"
        )
    for f in failures:
        print(f"FAILED {f}")
    if args.json is not None:
        doc = {"rows": rows, "prior_spread": spreads, "failures": failures}
        args.json.write_text(json.dumps(doc, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
