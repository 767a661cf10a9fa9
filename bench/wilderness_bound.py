"""What bounds min-time's win rate over coverage-tsp on the wilderness scene, and what a user can choose.

For each seed and configuration the scene of ``lmpath demo --scene wilderness`` is planned (the
hiker placement rule of :mod:`lmpath.demo.wilderness` is fixed and not touched here), min-time and
coverage-tsp are flown over the scene's hikers inside the searchable area, and the outcome is
broken down:

- ``ratio``: min-time's mean time-to-find / coverage-tsp's; ``win``: hikers found strictly sooner
  (the issue's measure); ``ties``: found at the same time (both unfound included); ``win+tie/2``
  counts a tie as half a win (an argued alternative, labelled as such, not the goal's measure);
- ``beatable``: share of hikers whose cell coverage-tsp reaches later than a straight flight from
  the launch could (in the planner's time model): no route at all can win the others, so this is
  an upper bound on any planner's win rate against this coverage tour;
- ``win rev``: the win rate against the same coverage tour flown the other way (the fair baseline
  flies the direction with the lower expected time under the prior);
- ``loss<q25``: share of the losses within ISRID's 25 % distance of the IPP;
- ``prior_ratio``: min-time's expected time-to-find under the prior it planned on over
  coverage-tsp's (the planner's own objective: what a longer ``--time-limit`` should lower).

Configurations (fixed before any was run): ``demo`` (``lmpath demo``'s prior at 80 m AGL: since
the find-share rule, ring x the map's find shares per ring, :mod:`lmpath.subjects.find_context`),
``weights`` (the demo's prior before it: ring x (image + map.osm), shares as label weights),
``alt60`` / ``alt100`` / ``alt120`` (the same at 60, 100, 120 m: the lattice scale; any
``altN`` is accepted, e.g. ``alt40``, which runs the whole pipeline at N m),
``hedge`` (``[prior] uniform_share = 0.3``), ``lognormal`` (``[subject] ring_model``), and
``oracle`` / ``oracle@ALT`` (the hikers' true density: see ``bench/wilderness.py``) and
``oracle-x3`` (the oracle with 3x min-time's restarts: whether more search raises it). When
``demo`` runs first, the altitude and hedge configurations plan on its heatmap (written as a
GeoTIFF and read back with ``--prior``) instead of segmenting the image again; ``alt80`` is the
demo that way, the check that the reuse changes nothing but run-to-run noise.

Protocol: choose on seeds 3-5 (the rule: the highest mean win rate among the configurations whose
mean ratio is <= 0.6, else the highest win rate; ``alt80``, the reuse check, is no candidate),
report the demo, the choice and the oracle (at the demo's and the choice's altitude) on seeds
6-11. Seeds 0-2 were used before. ``--time-limit S`` sets min-time's limit for every configuration
(default 30 s, the demo's): the convergence check. Each row says whether min-time may have
ended on that clock (``clock``) and carries a hash of both routes (``route``), so a rerun of a seed
shows whether the search repeats; the means come with a 95 % t-interval of the win rate over seeds.

    nice python bench/wilderness_bound.py --seeds 3 4 5 --configs demo alt60 alt100 alt120 hedge
        lognormal [--json OUT]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats
from scipy.spatial import cKDTree

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lmpath.demo.wilderness import ECO, TERRAIN, make_wilderness, write_wilderness
from lmpath.params import Params
from lmpath.pipeline import run_plan
from lmpath.planning import plan_route
from lmpath.planning.route import route_from_order
from lmpath.raster_io import write_geotiff
from lmpath.simulation.evaluate import evaluate_routes
from lmpath.simulation.runner import flight_model, planner_settings
from lmpath.simulation.targets import inside_area
from lmpath.subjects import get_profile
from wilderness import ALTITUDE_M, oracle_prior

CONFIGS = (
    "demo", "weights", "alt60", "alt80", "alt100", "alt120", "hedge", "lognormal", "oracle",
    "oracle-x3",
)  # fmt: skip
#: configurations planned on the demo's heatmap (run ``demo`` first in the same call)
REUSE = ("alt60", "alt80", "alt100", "alt120", "hedge")
RESTARTS = 3  # min-time's GRASP restarts, as the demo; ``oracle-x3`` searches 3x as many
#: min-time surely ended on its iteration limits when its wall time is below this share of its
#: limit: the deadline is its only other way out (a restart is declined only within one GRASP
#: construction, milliseconds here, of it)
CLOCK_SHARE = 0.5


def config_params(
    name: str, seed: int, ipp: tuple[float, float], time_limit_s: float = 30.0
) -> tuple[Params, float, bool]:
    """(params, altitude, oracle?) of configuration ``name`` (``oracle@ALT`` too)."""
    alt = ALTITUDE_M
    if name.startswith("alt"):
        alt = float(name[3:])
    if name.startswith("oracle@"):
        alt = float(name.split("@")[1])
    base = Params().replace("survey", altitude_m=alt)
    restarts = 3 * RESTARTS if name == "oracle-x3" else RESTARTS
    base = base.replace("planner", restarts=restarts, seed=seed, time_limit_s=time_limit_s)
    if name.startswith("oracle"):
        return base, alt, True
    p = base.replace("prior", fusion="weighted").replace(
        "subject", name="hiker", terrain=TERRAIN, eco=ECO, ipp=ipp
    )
    if name == "hedge":
        p = p.replace("prior", uniform_share=0.3)
    if name == "lognormal":
        p = p.replace("subject", ring_model="lognormal")
    if name == "weights":  # the demo's prior before the shares rule (find shares as label weights)
        p = p.replace("subject", context_rule="weights")
    return p, alt, False


def _altitude_config(name: str) -> bool:
    """True for ``altN`` / ``oracle@N`` with a positive number N (any altitude, not only CONFIGS)."""
    for prefix in ("alt", "oracle@"):
        if name.startswith(prefix):
            try:
                return float(name[len(prefix) :]) > 0
            except ValueError:
                return False
    return False


def route_hash(*orders: np.ndarray) -> str:
    """A short hash of visit orders: equal for two runs that flew the same routes.

    >>> route_hash(np.array([2, 0, 1])) == route_hash(np.array([2, 0, 1]))
    True
    >>> route_hash(np.array([2, 0, 1])) == route_hash(np.array([0, 2, 1]))
    False
    """
    h = hashlib.sha1()
    for o in orders:
        h.update(np.asarray(o, dtype=np.int64).tobytes() + b"|")
    return h.hexdigest()[:8]


def t_interval(values: Sequence[float], level: float = 0.95) -> tuple[float, float]:
    """Student-t interval of the mean of ``values`` (one value per seed); (nan, nan) below two.

    >>> lo, hi = t_interval([0.70, 0.80, 0.75])
    >>> round(lo, 3), round(hi, 3)
    (0.626, 0.874)
    """
    v = np.asarray(values, dtype=np.float64)
    if len(v) < 2:
        return float("nan"), float("nan")
    half = float(stats.t.ppf(0.5 + level / 2, len(v) - 1) * v.std(ddof=1) / np.sqrt(len(v)))
    return float(v.mean()) - half, float(v.mean()) + half


def tie_sources(
    tm: np.ndarray, tc: np.ndarray, route: Any, cov: Any, features: Sequence[str] | None
) -> dict[str, Any]:
    """Where the ties come from: both unfound, within the two routes' common first photos, or later.

    ``prefix`` is how many photo points min-time and coverage-tsp take in the same order from the
    start; a tie ``in_prefix`` is found no later than the last of them (so both routes photograph
    it at the same point at the same moment); ``first_photo`` ties are found at the first photo
    point of both. ``tie_features`` counts the tied hikers' find features (placement rule's names).
    """
    a, b = np.asarray(route.order), np.asarray(cov.order)
    k = min(len(a), len(b))
    same = a[:k] == b[:k]
    prefix = int(k if same.all() else np.argmin(same))
    tie = tm == tc
    unfound = ~np.isfinite(tm) & ~np.isfinite(tc)
    found_tie = tie & np.isfinite(tm)
    end = float(route.visit_times_s[a[prefix - 1]]) if prefix else -np.inf
    first = float(route.visit_times_s[a[0]]) if len(a) else -np.inf
    n = max(int(found_tie.sum() + unfound.sum()), 1)
    feats: dict[str, int] = {}
    if features is not None:
        for i in np.flatnonzero(found_tie | unfound):
            feats[features[i]] = feats.get(features[i], 0) + 1
    return {
        "prefix": prefix,
        "ties_unfound": float(unfound.sum() / n),
        "ties_in_prefix": float((found_tie & (tm <= end + 1e-6)).sum() / n),
        "ties_first_photo": float((found_tie & (tm <= first + 1e-6)).sum() / n),
        "tie_features": dict(sorted(feats.items(), key=lambda kv: -kv[1])),
    }


def breakdown(
    outcome: Any,
    hikers_lonlat: np.ndarray,
    ipp_lonlat: np.ndarray,
    features: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Win/tie/loss of min-time against coverage-tsp, the beatable share and the reverse tour."""
    problem = outcome.problem
    settings = planner_settings(outcome.params, "coverage-tsp", None)
    cov = plan_route(problem, settings.planner)
    rev = route_from_order(problem, cov.order[::-1], "coverage-rev")
    routes = {"min-time": outcome.route, "coverage-tsp": cov, "coverage-rev": rev}
    area = outcome.area
    xy = area.frame.to_local(hikers_lonlat)
    keep = inside_area(area, xy)
    xy = xy[keep]
    feats = None if features is None else [f for f, k in zip(features, keep, strict=True) if k]
    ev = evaluate_routes(routes, xy, flight_model(outcome), baseline="coverage-tsp", n_boot=0)
    tm = ev.results["min-time"].times_s
    tc = ev.results["coverage-tsp"].times_s
    tr = ev.results["coverage-rev"].times_s
    n = len(xy)
    win = tm < tc
    tie = (tm == tc) | (~np.isfinite(tm) & ~np.isfinite(tc))
    loss = ~win & ~tie
    # the planner's time model: a hiker's cell (its nearest waypoint), reached no sooner than
    # the straight flight from the launch; coverage-tsp reaching it that soon cannot be beaten
    cell = cKDTree(problem.waypoints.xy).query(xy)[1]
    direct = np.asarray(problem.time_s[0, cell + 1], dtype=np.float64)
    beatable = cov.visit_times_s[cell] > direct * (1 + 1e-6) + 1e-6
    ipp = area.frame.to_local(ipp_lonlat)[0]
    dist = np.hypot(*(xy - ipp).T)
    q25 = get_profile("hiker").ring(TERRAIN, ECO).quartiles_km[0] * 1000.0
    base = float(np.mean(tc[np.isfinite(tc)]))
    return {
        "n": n,
        "cells": problem.m,
        "ratio": float(np.mean(tm[np.isfinite(tm)])) / base,
        "win": float(win.mean()),
        "ties": float(tie.mean()),
        "losses": float(loss.mean()),
        "win_half_ties": float(win.mean() + 0.5 * tie.mean()),
        "beatable": float(beatable.mean()),
        "win_vs_reverse": float((tm < tr).mean()),
        "reverse_ratio": float(np.mean(tr[np.isfinite(tr)])) / base,
        "loss_within_q25": float((loss & (dist <= q25)).sum() / max(loss.sum(), 1)),
        "hikers_within_q25": float((dist <= q25).mean()),
        "win_rate_reported": ev.comparison.score("min-time").win.rate,
        "found": float(np.isfinite(tm).mean()),
        "found_cov": float(np.isfinite(tc).mean()),
        "mt_s": float(outcome.route.solver_seconds),
        "cov_s": float(cov.solver_seconds),
        "route": route_hash(outcome.route.order, cov.order),
        # the planner's own objective: E[T] under the prior it planned on, over coverage-tsp's
        "prior_ratio": outcome.route.expected_time_s / cov.expected_time_s,
        **tie_sources(tm, tc, outcome.route, cov, feats),
    }


def print_row(r: dict[str, Any], cols: Sequence[str], width: int) -> None:
    """One table line: seed, config (``width`` wide), the ``cols`` of ``r``, its seconds."""
    vals = " ".join(f"{r[c]:>9}" if isinstance(r[c], int | str) else f"{r[c]:>9.3f}" for c in cols)
    print(f"{r['seed']:>4} {r['config']:<{width}} {vals} {r['seconds']:>5.0f}", flush=True)


def print_means(
    rows: Sequence[dict[str, Any]], configs: Sequence[str], cols: Sequence[str], width: int
) -> None:
    """The mean over seeds of each config, for ``cols`` after the first two (n, cells)."""
    print("\nmean over seeds (win95: 95 % t-interval of the mean win rate over seeds; clock: rows")
    print("that may have ended on min-time's time limit):")
    num = [c for c in cols[2:] if c not in ("route", "clock")]
    for name in configs:
        sel = [r for r in rows if r["config"] == name]
        vals = " ".join(f"{c}={np.mean([r[c] for r in sel]):.3f}" for c in num)
        lo, hi = t_interval([r["win"] for r in sel])
        clock = sum(r["clock"] for r in sel)
        print(f"  {name:<{width}} {vals} win95=[{lo:.3f}, {hi:.3f}] clock={clock}/{len(sel)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[3, 4, 5])
    ap.add_argument("--configs", nargs="+", default=["demo"])
    ap.add_argument("--json", default=None)
    ap.add_argument("--time-limit", type=float, default=30.0, help="min-time's limit (s)")
    a = ap.parse_args()
    for c in a.configs:
        if c not in CONFIGS and not _altitude_config(c):
            ap.error(f"unknown configuration {c!r}; choose from {CONFIGS}, altALT or oracle@ALT")
    cols = ("n", "cells", "ratio", "win", "ties", "win_half_ties", "found", "found_cov",
            "beatable", "win_vs_reverse", "prior_ratio", "prefix", "mt_s", "cov_s", "clock",
            "route")  # fmt: skip
    print(f"{'seed':>4} {'config':<11} " + " ".join(f"{c[:9]:>9}" for c in cols) + "     s")
    rows = []
    for seed in a.seeds:
        wild = make_wilderness(seed)
        hikers = wild.frame.to_wgs84(wild.hikers_xy)
        ipp_ll = wild.frame.to_wgs84(wild.ipp_xy.reshape(1, 2))
        with tempfile.TemporaryDirectory() as tmp:
            files = write_wilderness(wild, Path(tmp) / "scene")
            oracle_tif: Path | None = None
            demo_tif: Path | None = None
            for name in a.configs:
                t0 = time.perf_counter()
                params, alt, is_oracle = config_params(name, seed, wild.ipp_latlon, a.time_limit)
                if is_oracle:
                    if oracle_tif is None:
                        oracle_tif = oracle_prior(wild, Path(tmp) / "oracle.tif")
                    outcome = run_plan(files["plan"], "person", params, prior=oracle_tif)
                elif name in REUSE and demo_tif is not None:
                    # the demo's prior (ring x (image + map)) from its heatmap.tif: the same H,
                    # without segmenting the image again; only the lattice / hedge differ
                    base, _, _ = config_params(
                        f"oracle@{alt:g}", seed, wild.ipp_latlon, a.time_limit
                    )
                    base = base.replace("prior", uniform_share=params.prior.uniform_share)
                    outcome = run_plan(files["plan"], "person", base, prior=demo_tif)
                else:
                    outcome = run_plan(
                        files["plan"],
                        "lost hiker",
                        params,
                        imagery=str(files["image"]),
                        context=str(files["map"]),
                    )
                if name == "demo":
                    demo_tif = write_geotiff(Path(tmp) / "demo_heatmap.tif", outcome.heatmap)
                r = breakdown(outcome, hikers, ipp_ll, wild.hiker_feature)
                r.update(seed=seed, config=name, seconds=time.perf_counter() - t0)
                r["clock"] = int(r["mt_s"] >= CLOCK_SHARE * a.time_limit)
                rows.append(r)
                print_row(r, cols, 11)
                if a.json:  # after every row: a long run that is stopped keeps what it measured
                    Path(a.json).write_text(json.dumps(rows, indent=1))
    print_means(rows, a.configs, cols, 11)


if __name__ == "__main__":
    main()
