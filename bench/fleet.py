"""Search as teams fly it (issue 14): N drones, battery sorties and P < 1 against the split baseline.

For every scene the pipeline runs once with ``coverage-tsp`` (which gives the lattice, the travel
model and the coverage tour); then, on that same problem, for N = 1..4 drones, with and without
battery sorties and for P in {1, 0.8, 0.6}:

- ``lmpath``: :func:`~lmpath.planning.fleet_plan.plan_fleet` planned for that P under the
  horizon-free objective J_inf, given the P-unaware plan (and the split coverage plan) as
  candidates to start from, so it only ever changes that plan where J_inf falls;
- ``unaware``: the plan made for P = 1 (same N and battery), flown with detection P;
- ``split-cov``: the coverage tour cut into N equal-time parts, each split into battery sorties by
  the same optimal split and flown in its better direction
  (:func:`~lmpath.planning.fleet_baseline.split_coverage`).

Figures: ``Jinf`` is the model's horizon-free expected time (the plan flown again every cycle
until the target is found, :func:`~lmpath.planning.detection.expected_time_cyclic`; all drones
and sorties on one clock), ``Jh`` the older E[min(T, end of the plan)]; both are sum p_i t_i when
P = 1. ``sim`` is the simulator's mean time to find over the scene's real targets
(:func:`~lmpath.simulation.fleet_sim.simulate_fleet`, detection draws shared by the three plans),
two ways: *literal* (each plan flown once, a missed target counted at the latest search end of
the three plans compared, one horizon for all) and *continued* (each plan flown again every
cycle, as J_inf assumes, until P(miss) < 1e-4). For P < 1 the continued simulation is also run
on 3000 targets drawn from the prior at the photo points (``simp``; a point per cell: the
one-cell model's world where no footprint overlaps another cell).

Sorties: ``ratio lit`` is the issue's literal J / (J unlimited + swap_s x E[swaps before the
find]); ``ratio split`` (argued) is J / J of the unlimited plan's own routes cut into sorties by
the optimal split, i.e. the unlimited plan plus the swaps *and* the flights home and back that
the battery forces on it.

Scenes: the synthetic towns (their cars) and the real scenes of ``../shared/data/scenes`` (prior
from the default offline segmenter on ``image_context.tif``, the scene's first target word, its
labelled targets). One rule sets every scene's altitude (about 120 photo cells, 10-120 m) and
battery (35 % of one drone's coverage tour, at least 1.2x the farthest round trip): the same for
all methods, not tuned per scene.

P rows (P < 1) also plan the P-aware plan two more ways on the same problem, and print a summary
of losses and wins against the unaware plan under every measure: ``cell``, the same planner priced
by the one-cell look model (the code before the footprint model), and ``after``, the unaware plan
with repeat looks appended after each drone's last photo (``repeats="after"``); ``lmpath`` is
priced by the footprint model (:mod:`lmpath.planning.footprint_looks`). ``simg`` is the continued
simulation on 3000 targets drawn from the prior uniformly within each photo's ground (the
footprint model's world), over ``SIMG_SEEDS`` detection draws; ``Jfp`` / ``Jcell`` are J_inf
under the footprint / one-cell model. ``--uavs 1,2 --ps 0.8`` runs the P rows only.

Usage::

    nice python bench/fleet.py --data ../shared/data [--towns grid:0,suburb:0] [--scenes all]
        [--time-limit 2] [--uavs 1,2,3,4] [--ps 1,0.8,0.6] [--json OUT.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from fleet_bounds import BATTERY_HEADER, N_HEADER, P_HEADER, bound_rows, sortie_ref, split_ref
from fleet_report import PRIOR_TARGETS, SIMG_SEEDS, _line, _p_line, p_summary, summary
from lmpath.params import Params
from lmpath.pipeline import run_plan
from lmpath.planning.fleet_baseline import split_coverage
from lmpath.planning.fleet_plan import FleetPlan, _evaluate, plan_fleet
from lmpath.planning.fleet_route import routes_from_plan
from lmpath.planning.footprint_looks import ground_targets, problem_look_model
from lmpath.simulation.fleet_sim import simulate_fleet
from lmpath.simulation.scenarios import town_scenario, write_scenario
from lmpath.simulation.targets import inside_area, load_target_points
from lmpath.waypoints import footprint, get_camera
from lmpath.waypoints.lattice import lattice_angle

CELLS = 120
PS = (1.0, 0.8, 0.6)
TARGET_SEED = 20261215  # prior targets; must not be a detection seed (0..SIMG_SEEDS - 1)


def _altitude(area_m2: float, camera: str) -> float:
    fp = footprint(get_camera(camera), altitude_m=40.0)
    a = 40.0 * np.sqrt(area_m2 / (CELLS * fp.side_m * fp.front_m))
    return float(np.clip(a, 10.0, 120.0))


def _scenes(args: argparse.Namespace, work: Path) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    for spec in filter(None, args.towns.split(",")):
        layout, _, seed = spec.partition(":")
        s = town_scenario(int(seed or 0), layout=layout)
        f = write_scenario(s, work / s.name)
        out.append({"name": s.name, "plan": f.plan, "imagery": f.image, "targets": f.cars,
                    "word": "car", "altitude": None})  # fmt: skip
    root = Path(args.data) / "scenes"
    if args.scenes and not root.is_dir():
        print(f"{root} absent: real scenes skipped", file=sys.stderr)
        return out
    names = (
        sorted(p.name for p in root.iterdir() if (p / "scene.json").is_file())
        if args.scenes
        else []
    )
    if args.scenes and args.scenes != "all":
        names = [n for n in names if n in args.scenes.split(",")]
    for n in names:
        meta = json.loads((root / n / "scene.json").read_text())
        out.append({"name": n, "plan": root / n / "plan.plan", "imagery": root / n / "image_context.tif",
                    "targets": root / n / "targets.geojson", "word": next(iter(meta["target_words"])),
                    "altitude": "rule"})  # fmt: skip
    return out


def _sim(
    problem: Any,
    outcome: Any,
    fp: FleetPlan,
    targets: np.ndarray,
    p: float,
    cycles: int = 1,
    rng: int = 0,
) -> Any:
    """The plan flown once, or ``cycles`` times, again every (last landing + swap_s)."""
    fr = routes_from_plan(problem, fp, "x")
    f = outcome.footprint
    period = max(m.takeoff_s + m.flight_time_s for m in fr.missions) + fp.swap_s
    return simulate_fleet(
        [(m.route, m.takeoff_s + r * period) for r in range(cycles) for m in fr.missions],
        targets,
        speed_m_s=outcome.params.survey.speed_m_s,
        footprint_m=(f.side_m, f.front_m),
        dwell_s=outcome.params.planner.dwell_s,
        p_detect=p,
        rng=rng,
        line_angle_rad=lattice_angle(outcome.area.area),
    )


def plan_scene(sc: dict[str, Any], time_limit_s: float) -> Any:
    """The bench's lattice and coverage-tsp tour of one scene (``run_plan``'s outcome)."""
    from lmpath.geo.area import build_search_area
    from lmpath.mission import read_plan

    params = Params().replace("planner", name="coverage-tsp", time_limit_s=time_limit_s,
                              restarts=2, tsp_solver="fast-tsp")  # fmt: skip
    if sc["altitude"] == "rule":
        area = build_search_area(read_plan(sc["plan"]))
        params = params.replace(
            "survey", altitude_m=_altitude(area.area.area, params.survey.camera)
        )
    return run_plan(sc["plan"], sc["word"], params, imagery=str(sc["imagery"]))


def run_scene(sc: dict[str, Any], args: argparse.Namespace) -> list[dict[str, Any]]:
    outcome = plan_scene(sc, args.time_limit)
    problem = outcome.problem
    frame = outcome.area.frame
    targets = load_target_points(sc["targets"], frame)
    targets = targets[inside_area(outcome.area, targets)]
    t, w = problem.time_s, problem.weights
    cycle = outcome.route.order + 1
    tour_s = float(np.sum(t[np.r_[0, cycle], np.r_[cycle, 0]]))
    battery = max(0.35 * tour_s, 1.2 * float((t[0] + t[:, 0]).max()))
    if args.launches:
        return _launch_rows(sc["name"], problem, cycle, battery, args)
    if args.bound:
        rows_b, lines = bound_rows(sc["name"], problem, cycle, battery, args)
        args.battery_lines += lines
        return rows_b
    rows = []
    unlimited: dict[int, FleetPlan] = {}
    # targets at the photo points drawn from the prior (seeded)
    # (their own seed: drawn with seed 0, the stream the detection draws of rng=0 also use, a
    # target's cell and its looks-needed were one and the same uniform, i.e. correlated)
    rng = np.random.default_rng(TARGET_SEED)
    pick = rng.choice(problem.m, PRIOR_TARGETS, p=w[1:] / w[1:].sum())
    prior_targets = problem.waypoints.xy[pick]
    # the same prior spread uniformly over each photo's ground (the footprint model's world)
    ground_tg = ground_targets(problem.waypoints.ground, w[1:], PRIOR_TARGETS, rng=TARGET_SEED)
    lm = problem_look_model(problem)
    ps = tuple(float(x) for x in args.ps.split(","))
    for s in (None, battery):
        unaware: dict[int, FleetPlan] = {}
        for n in (int(x) for x in args.uavs.split(",")):
            for p in [x for x in PS if x in ps] if n <= 2 else (1.0,):
                base = split_coverage(t, w, cycle, n, battery_s=s, swap_s=args.swap_s, p_detect=p)
                cands = [list(map(list, base.sorties))]
                if p < 1:  # the P-aware plan starts from the P-unaware one
                    cands.append([list(d) for d in unaware[n].sorties])
                t0 = time.perf_counter()
                fp = plan_fleet(t, w, [0] * n, battery_s=s, swap_s=args.swap_s, p_detect=p,
                                time_limit_s=args.time_limit, seed=0, restarts=2,
                                candidates=cands, looks=lm if p < 1 else None)  # fmt: skip
                secs = time.perf_counter() - t0
                # before: the same P-aware planner under the one-cell look model
                cell = fp if p >= 1 else plan_fleet(
                    t, w, [0] * n, battery_s=s, swap_s=args.swap_s, p_detect=p,
                    time_limit_s=args.time_limit, seed=0, restarts=2, candidates=cands)  # fmt: skip
                if p == 1.0:
                    unaware[n] = fp
                    if s is None:
                        unlimited[n] = fp
                un = unaware[n]

                def jj(x: FleetPlan, obj: str, pd: float = p) -> float:
                    return _value(t, w, x, obj, args.swap_s, pd)

                cyc = 1 if p >= 1 else int(np.ceil(np.log(1e-4) / np.log(1 - p)))
                # repeat looks only after the unaware plan's photos (footprint model)
                after = fp if p >= 1 else plan_fleet(
                    t, w, [0] * n, battery_s=s, swap_s=args.swap_s, p_detect=p,
                    time_limit_s=args.time_limit, seed=0, restarts=2, looks=lm,
                    repeats="after", base=[list(d) for d in un.sorties])  # fmt: skip
                plans = (("lmpath", fp), ("unaware", un), ("split-cov", base), ("cell", cell),
                         ("after", after))  # fmt: skip
                sims = {k: _sim(problem, outcome, x, targets, p) for k, x in plans}
                sims_c = {k: _sim(problem, outcome, x, targets, p, cyc) for k, x in plans}
                horizon = max(r.mission_s for r in sims.values())
                row = {
                    "scene": sc["name"], "m": problem.m, "targets": len(targets), "uavs": n,
                    "battery_s": None if s is None else round(s, 1), "p_detect": p,
                    "J_lmpath": jj(fp, "cyclic"), "J_unaware": jj(un, "cyclic"),
                    "J_split_cov": base.expected_time_s,
                    "Jh_lmpath": jj(fp, "horizon"), "Jh_unaware": jj(un, "horizon"),
                    "sorties": fp.n_missions, "plan_s": round(secs, 2), "source": fp.source,
                    "photos": int(sum(len(o) for d in fp.sorties for o in d)),
                    "max_sortie_s": float(max((d.max() for d in fp.duration_s if len(d)), default=0.0)),
                    "sortie_ref": sortie_ref(fp, w, unlimited[n].expected_time_s, args.swap_s) if s and p == 1 else None,
                    "sortie_split_ref": split_ref(t, w, unlimited[n], s, args.swap_s) if s and p == 1 else None,
                }  # fmt: skip
                for k, r in sims.items():
                    tt = np.where(np.isfinite(r.times_s), r.times_s, horizon)
                    row[f"sim_{k}"] = float(tt.mean())
                    row[f"found_{k}"] = float(np.isfinite(r.times_s).mean())
                for k, r in sims_c.items():
                    tt = np.where(np.isfinite(r.times_s), r.times_s, r.mission_s)
                    row[f"simc_{k}"] = float(tt.mean())
                if p < 1:  # does the simulator agree with J_inf? targets drawn from the prior
                    for k, x in plans[:2] + plans[3:]:  # all but split-cov
                        for key, tg in (("simp", prior_targets), ("simg", ground_tg)):
                            # simg: SIMG_SEEDS detection draws (common to the plans), their mean
                            # and its standard error
                            tts = [
                                np.where(np.isfinite(r.times_s), r.times_s, r.mission_s)
                                for r in (_sim(problem, outcome, x, tg, p, cyc, rng=g)
                                          for g in range(SIMG_SEEDS if key == "simg" else 1))
                            ]  # fmt: skip
                            allt = np.concatenate(tts)
                            row[f"{key}_{k}"] = float(allt.mean())
                            row[f"{key}_se_{k}"] = float(allt.std() / np.sqrt(len(allt)))
                        row[f"Jfp_{k}"] = _value(t, w, x, "cyclic", args.swap_s, p, lm)
                        row[f"Jcell_{k}"] = _value(t, w, x, "cyclic", args.swap_s, p)
                        row[f"Jhfp_{k}"] = _value(t, w, x, "horizon", args.swap_s, p, lm)
                rows.append(row)
                print(_line(row), flush=True)
                if p < 1:
                    print(_p_line(row), flush=True)
    return rows


def _launch_rows(
    name: str, problem: Any, cycle: np.ndarray, battery: float, args: argparse.Namespace
) -> list[dict[str, Any]]:
    """Two drones from the home against one from the home and one from a second launch point.

    The second launch is the photo point farthest (in flight time) from the home, so the rule is
    the same on every scene; the split coverage tour gets the same two launches.
    """
    from lmpath.planning.fleet_launch import with_launches

    far = int(np.argmax(problem.time_s[0, 1:]))
    two = with_launches(problem, problem.waypoints.xy[far : far + 1])
    rows = []
    for s in (None, battery):
        row: dict[str, Any] = {"scene": name, "m": problem.m, "battery_s": s}
        for key, prob, st in (("home", problem, [0, 0]), ("two", two, list(two.launch_nodes))):
            t, w = prob.time_s, prob.weights
            base = split_coverage(t, w, cycle, 2, starts=st, battery_s=s, swap_s=args.swap_s)
            fp = plan_fleet(t, w, st, battery_s=s, swap_s=args.swap_s, time_limit_s=args.time_limit,
                            seed=0, restarts=2, candidates=[list(map(list, base.sorties))])  # fmt: skip
            row[f"J_{key}"], row[f"split_{key}"] = fp.expected_time_s, base.expected_time_s
            row[f"sorties_{key}"] = fp.n_missions
        rows.append(row)
        print(f"| {name} | {problem.m} | {'-' if s is None else f'{s:.0f}'} | {row['J_home']:.0f} | "
              f"{row['split_home']:.0f} | {row['J_two']:.0f} | {row['split_two']:.0f} | "
              f"{row['J_two'] / row['split_two']:.3f} | {row['sorties_home']} | {row['sorties_two']} |",
              flush=True)  # fmt: skip
    return rows


def _value(
    t: np.ndarray,
    w: np.ndarray,
    x: FleetPlan,
    objective: str,
    swap_s: float,
    p_detect: float,
    looks: Any = None,
) -> float:
    """The plan's objective, flown with detection ``p_detect`` within its own battery (under the
    one-cell look model, or the footprint model ``looks``)."""
    return _evaluate(t, w, np.array(x.starts), [list(d) for d in x.sorties], p_detect,
                     x.battery_s, swap_s, objective, looks)  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default="../shared/data")
    ap.add_argument("--towns", default="grid:0,suburb:0")
    ap.add_argument("--scenes", default="all", help="all, none, or scene names (comma-separated)")
    ap.add_argument("--time-limit", type=float, default=2.0)
    ap.add_argument("--swap-s", type=float, default=120.0)
    ap.add_argument("--json", default=None)
    ap.add_argument("--uavs", default="1,2,3,4", help="drone counts (comma-separated)")
    ap.add_argument("--ps", default="1,0.8,0.6", help="detection probabilities (1 is always run)")
    ap.add_argument("--summary-of", default=None, help="print the summary of a --json run only")
    ap.add_argument("--launches", action="store_true",
                    help="only the two-launch rows: 2 drones from the home vs home + far point")  # fmt: skip
    ap.add_argument("--bound", action="store_true",
                    help="only N J(N) / J(1), N = 2..4, against the bounds N LBr / J(1), N LB / J(1)")  # fmt: skip
    args = ap.parse_args()
    if "1" not in args.ps.split(","):  # the P-unaware plan is the P = 1 one
        args.ps = "1," + args.ps
    if args.summary_of:
        rows_of = json.loads(Path(args.summary_of).read_text())
        print("\n".join(summary(rows_of) + p_summary(rows_of)))
        return
    if args.scenes == "none":
        args.scenes = ""
    print(f"# bench/fleet.py on {platform.node()}, python {platform.python_version()}")
    if args.bound:
        print(N_HEADER)
        args.battery_lines = []
        rows = []
        with tempfile.TemporaryDirectory() as tmp:
            for sc in _scenes(args, Path(tmp)):
                rows += run_scene(sc, args)
        print("\nBattery sorties (P = 1) against the bounds:\n" + BATTERY_HEADER)
        print("\n".join(x for x in args.battery_lines if x.count("|") > 12))
        print("\nP < 1 (no battery) against the J_inf bound:\n" + P_HEADER)
        print("\n".join(x for x in args.battery_lines if x.count("|") <= 12))
        if args.json:
            Path(args.json).write_text(json.dumps(rows, indent=1))
        return
    if args.launches:
        print(
            "| scene | m | battery s | J 2 from home | split-cov 2 from home | J home + far | "
            "split-cov home + far | J / split-cov (two launches) | sorties home | sorties two |"
        )
        print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        with tempfile.TemporaryDirectory() as tmp:
            for sc in _scenes(args, Path(tmp)):
                try:
                    run_scene(sc, args)
                except Exception as exc:  # a scene that fails is reported, the others still run
                    print(f"| {sc['name']} | failed: {type(exc).__name__}: {exc} |", flush=True)
        return
    print("| scene | m | N | battery s | P | sorties | lmpath from | Jinf lmpath | Jinf unaware | "
          "Jinf split-cov | Jh lmpath | Jh unaware | photos | lmpath/split | sim lit lmpath | "
          "sim lit unaware | sim lit split-cov | sim cont lmpath | sim cont unaware | found lmpath | "
          "ratio lit | ratio split | longest sortie s |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|---|" + "---:|" * 16)
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for sc in _scenes(args, Path(tmp)):
            try:
                rows += run_scene(sc, args)
            except Exception as exc:  # a scene that fails is reported, the others still run
                print(f"| {sc['name']} | failed: {type(exc).__name__}: {exc} |", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    if rows and args.uavs == "1,2,3,4" and args.ps == "1,0.8,0.6":
        print("\n".join(summary(rows)))
    if rows:
        print("\n".join(p_summary(rows)))


if __name__ == "__main__":
    main()
