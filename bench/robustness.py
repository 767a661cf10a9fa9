"""Real sites: does every fence plan at every altitude with every planner? (issue 11 item 5)

Cases: the QGroundControl plans in ``../shared/data/plans``, the scene plans in
``../shared/data/scenes/*/plan.plan``, the site of ``tests/sites.py`` and generated fences
(``tests/fences.py``; the same seed scaled to each altitude's footprint), at 15, 20, 30, 40, 60 and
90 m, with a random block prior. Each case builds the waypoints and the travel model as the
pipeline does (safety margin 5 m for the plans, the generator's 0/2/5 m for generated fences),
then runs every planner that needs no optional module and checks the route (``check_route``:
coverage planners must cover every waypoint's ground by area; every leg clear of the margin).
The planners get ``--time-limit`` seconds (0.2 by default: this bench asks whether they plan and
what they cover, not how good the order is).

Per group and altitude it prints the share of cases where every planner planned, the cells, those
whose first photo point moved off the centre, the extra photo points, the cells and the
probability mass left out (mean and max over the cases; the mass is everything no photo sees),
split by where it lies (prior integrated by area over each region): ``never`` no point of the free
space sees it at all (slivers behind zones and margins), ``pocket`` seen only from free space not
joined to the launch (fence islands, pockets behind corridors narrower than twice the margin),
``missed`` seen from a reachable point but in no photo: the placement's own loss, the slack strip
included (``lmpath.waypoints.cover``; the max over the cases is printed). Then the lowest share,
over the cases, of 2,000 uniform targets that coverage-tsp and lawnmower find (simulated photos,
p_detect 1) among the *seeable* targets (some reachable photo sees them with the slack), and the
mean share among all the targets; and the median seconds per case. Then the travel-model timing: 2,000
waypoints among 15 no-fly zones, against the same waypoints with no zone (the Euclidean floor).

Run: ``PYTHONPATH=src nice .venv/bin/python bench/robustness.py --generated 200``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import shapely

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.fences import CAMERA, Site, random_site, site_problem  # noqa: E402

from lmpath.errors import LmpathError  # noqa: E402
from lmpath.geo.area import build_search_area  # noqa: E402
from lmpath.mission import read_plan  # noqa: E402
from lmpath.params import PlannerParams  # noqa: E402
from lmpath.planning import TravelGraph, build_problem, check_route, plan_route  # noqa: E402
from lmpath.waypoints import footprint, get_camera  # noqa: E402
from lmpath.waypoints.cover import GRID_M, difference, intersection, seeable_region  # noqa: E402
from lmpath.waypoints.placement import INSET_M  # noqa: E402

SHARED = ROOT.parent / "shared" / "data"
ALTITUDES = (15.0, 20.0, 30.0, 40.0, 60.0, 90.0)
PLANNERS: dict[str, dict[str, object]] = {
    "min-time": {},
    "greedy": {},
    "coverage-tsp": {},
    "lawnmower": {},
    "threshold": {"keep_mass": 0.8},
    "budget": {},
}


def plan_cases() -> list[tuple[str, str, object]]:
    """(group, name, SearchArea or error text) for the shared and scene plans and the test site."""
    from tests.sites import site_area

    out: list[tuple[str, str, object]] = []
    for group, paths in (
        ("qgc plans", sorted((SHARED / "plans").glob("*.plan"))),
        ("scene plans", sorted((SHARED / "scenes").glob("*/plan.plan"))),
    ):
        for p in paths:
            name = p.parent.name if group == "scene plans" else p.stem
            try:
                out.append((group, name, build_search_area(read_plan(p))))
            except LmpathError as exc:
                out.append((group, name, str(exc).split(": ", 1)[-1]))
    out.append(("test site", "tests/sites.py", site_area()))
    return out


def region_mass(site: Site, regions: list[object]) -> list[float]:
    """Prior mass (share of the searchable area's) in each region, integrated by area."""
    from tests.fences import uniform_prior

    heat, mask = uniform_prior(site.area, site.seed)
    t = heat.transform
    rows, cols = np.nonzero(mask)
    x0, y1 = t.c + t.a * cols, t.f + t.e * rows
    boxes = shapely.box(x0, y1 + t.e, x0 + t.a, y1)
    w = np.asarray(heat.data, dtype=float)[rows, cols]
    tree = shapely.STRtree(boxes)
    total = float(w.sum())
    out = []
    for g in regions:
        if g is None or g.is_empty:  # type: ignore[attr-defined]
            out.append(0.0)
            continue
        _, j = tree.query(np.array([g]), predicate="intersects")
        inter = shapely.area(intersection(boxes[j], g))
        out.append(float(np.sum(w[j] * inter / abs(t.a * t.e))) / total)
    return out


def mass_split(site: Site, ws: object, problem: object) -> dict[str, float]:
    """The mass left out split into ``never``, ``pocket`` and ``missed`` (module docstring)."""
    graph = problem.graph  # type: ignore[attr-defined]
    cells = ws.cells  # type: ignore[attr-defined]
    fp = footprint(get_camera(CAMERA), altitude_m=site.altitude_m)
    fpm = (fp.side_m, fp.front_m)
    area = site.area.area
    inner_free = graph.free_space().buffer(-INSET_M)
    inner = graph.reachable_region().buffer(-INSET_M)
    see_free = intersection(seeable_region(inner_free, cells.angle, fpm, slack_m=0.0), area)
    see = intersection(seeable_region(inner, cells.angle, fpm, slack_m=0.0), area)
    ground = problem.waypoints.ground  # type: ignore[attr-defined]
    covered = shapely.union_all(ground, grid_size=GRID_M)  # snapped: GEOS is robust so
    whole, never, out_reach, seen_missed = (
        m
        for m in region_mass(
            site,
            [area, difference(area, see_free), difference(area, see), difference(see, covered)],
        )
    )
    return {
        "never": never / whole,
        "pocket": max(out_reach - never, 0.0) / whole,
        "missed": seen_missed / whole,
    }


def found_share(site: Site, ws: object, problem: object, route: object, n: int = 2000) -> tuple:
    """(share of the seeable targets found, share of all targets found): uniform targets over
    the searchable area, p_detect 1, photos only."""
    from lmpath.simulation import simulate

    rng = np.random.default_rng(site.seed)
    area = site.area.area
    x0, y0, x1, y1 = area.bounds
    pts = rng.uniform([x0, y0], [x1, y1], (40 * n, 2))
    pts = pts[shapely.contains_xy(area, pts[:, 0], pts[:, 1])][:n]
    cells = ws.cells  # type: ignore[attr-defined]
    fp = footprint(get_camera(CAMERA), altitude_m=site.altitude_m)
    fpm = (fp.side_m, fp.front_m)
    inner = problem.graph.reachable_region().buffer(-INSET_M)  # type: ignore[attr-defined]
    see = intersection(seeable_region(inner, cells.angle, fpm), area)
    seeable = shapely.contains_xy(see, pts[:, 0], pts[:, 1])
    res = simulate(
        route,  # type: ignore[arg-type]
        pts,
        speed_m_s=10.0,
        footprint_m=fpm,
        line_angle_rad=cells.angle,
    )
    return (
        float(res.found[seeable].mean()) if seeable.any() else float("nan"),
        float(res.found.mean()),
    )


def run_case(site: Site, time_limit_s: float) -> dict[str, object]:
    """Plan one site with every planner; the row of figures."""
    t0 = time.perf_counter()
    row: dict[str, object] = {"ok": True, "error": ""}
    try:
        ws, problem = site_problem(site)
    except LmpathError as exc:
        return {"ok": False, "error": f"waypoints: {exc}", "seconds": time.perf_counter() - t0}
    tour_len = None
    for name, extra in PLANNERS.items():
        params = PlannerParams(
            name=name,
            safety_margin_m=site.margin_m,
            time_limit_s=time_limit_s,
            restarts=1,
            seed=site.seed % 1000,
            **extra,  # type: ignore[arg-type]
        )
        if name == "budget":
            params = dataclasses.replace(params, budget_m=max((tour_len or 2.0) / 2, 1.0))
        try:
            route = plan_route(problem, params)
            check_route(route, problem, budget_m=params.budget_m if name == "budget" else None)
            legs = problem.graph.clear(route.path_xy[:-1], route.path_xy[1:])
            if not legs.all():
                raise AssertionError(f"leg {int(np.flatnonzero(~legs)[0])} not clear")
        except (LmpathError, AssertionError) as exc:
            row["ok"] = False
            row["error"] = f"{name}: {exc}"
            continue
        if name == "coverage-tsp":
            tour_len = route.path_length_m
        if name in ("coverage-tsp", "lawnmower"):
            seeable, every = found_share(site, ws, problem, route)
            row[f"found {name}"] = seeable
            row[f"all {name}"] = every
    row.update(mass_split(site, ws, problem))
    row.update(
        cells=len(ws.cells),
        moved=ws.moved_cells,
        extra=ws.extra_photos,
        dropped=ws.unreachable_cells,
        mass=ws.unreachable_mass,
        margin=site.margin_m,
        seconds=time.perf_counter() - t0,
    )
    return row


def travel_model_timing(seed: int = 7) -> list[tuple[str, int, float]]:
    """Seconds to build the travel model for ~2,000 waypoints among 15 zones and with none."""
    from shapely.geometry import Point, box
    from tests.fences import FRAME, uniform_prior

    from lmpath.types import SearchArea
    from lmpath.waypoints import search_waypoints

    rng = np.random.default_rng(seed)
    fp = footprint(get_camera(CAMERA), altitude_m=40.0)
    side = float(np.sqrt(2000 * fp.trigger_distance_m * fp.line_spacing_m))
    fence = box(0, 0, side, side)
    zones = []
    for k in range(15):
        c = rng.uniform(0.1 * side, 0.9 * side, 2)
        r = float(rng.uniform(15, 60))
        zones.append(
            Point(c).buffer(r) if k % 2 else box(c[0] - r, c[1] - r / 2, c[0] + r, c[1] + r / 2)
        )
    out = []
    for label, zs in (("15 no-fly zones", tuple(zones)), ("no zone (Euclidean)", ())):
        area = fence.difference(shapely.union_all(list(zs))) if zs else fence
        sa = SearchArea(FRAME, fence, zs, area, np.array([5.0, 5.0]))
        heat, mask = uniform_prior(sa)
        t0 = time.perf_counter()
        graph = TravelGraph(sa, 5.0)
        ws = search_waypoints(area, graph.reachable_region(), fp, heat, mask)
        t1 = time.perf_counter()
        pr = build_problem(
            ws.waypoints,
            sa,
            PlannerParams(),
            speed_m_s=10.0,
            line_spacing_m=fp.line_spacing_m,
            footprint_m=(fp.side_m, fp.front_m),
            graph=graph,
        )
        _ = pr.time_s  # the matrices are built on first use: include them
        t2 = time.perf_counter()
        out.append((f"{label}: waypoints", pr.m, t1 - t0))
        out.append((f"{label}: travel model", pr.m, t2 - t1))
    return out


def _min(rows: list[dict[str, object]], key: str) -> float:
    vals = [float(r[key]) for r in rows if key in r and np.isfinite(float(r[key]))]  # type: ignore[arg-type]
    return min(vals) if vals else float("nan")


def _mean(rows: list[dict[str, object]], key: str) -> float:
    vals = [float(r[key]) for r in rows if key in r and np.isfinite(float(r[key]))]  # type: ignore[arg-type]
    return float(np.mean(vals)) if vals else float("nan")


COLUMNS = (
    "group", "alt", "cases", "planned", "cells", "moved", "extra", "dropped", "mass %", "max %",
    "never %", "pocket %", "missed %", "max missed %", "seeable tsp", "seeable lm", "all tsp",
    "all lm", "median s",
)  # fmt: skip


def table_row(group: str, alt: float, rs: list[dict[str, object]]) -> list[str]:
    """One row of the table (``COLUMNS``)."""
    ok = [r for r in rs if r["ok"]]
    mass = [float(r["mass"]) for r in ok]  # type: ignore[arg-type]
    total = {k: sum(int(r[k]) for r in ok) for k in ("cells", "moved", "extra", "dropped")}  # type: ignore[call-overload]
    return [
        group,
        f"{alt:g}",
        str(len(rs)),
        f"{100 * len(ok) / max(len(rs), 1):.0f}%",
        *(str(total[k]) for k in ("cells", "moved", "extra", "dropped")),
        f"{100 * float(np.mean(mass)) if mass else 0:.2f}",
        f"{100 * max(mass, default=0):.2f}",
        *(f"{100 * _mean(ok, k):.2f}" for k in ("never", "pocket")),
        f"{100 * _mean(ok, 'missed'):.3f}",
        f"{100 * max((float(r['missed']) for r in ok), default=0):.3f}",  # type: ignore[arg-type]
        f"{_min(ok, 'found coverage-tsp'):.4f}",
        f"{_min(ok, 'found lawnmower'):.4f}",
        f"{_mean(ok, 'all coverage-tsp'):.4f}",
        f"{_mean(ok, 'all lawnmower'):.4f}",
        f"{float(np.median([r['seconds'] for r in rs])):.2f}",
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--generated", type=int, default=30, help="generated fences (seeds 0..N-1)")
    ap.add_argument(
        "--first-seed", type=int, default=0, help="start the generated seeds here (resume a run)"
    )
    ap.add_argument("--altitudes", type=float, nargs="*", default=list(ALTITUDES))
    ap.add_argument("--time-limit", type=float, default=0.2, help="seconds per planner")
    ap.add_argument("--no-plans", action="store_true", help="generated fences only")
    ap.add_argument("--no-timing", action="store_true")
    ap.add_argument("--jsonl", type=Path, help="append each case's row to this file")
    args = ap.parse_args()
    logging.getLogger("lmpath").setLevel(logging.ERROR)
    rows: dict[tuple[str, float], list[dict[str, object]]] = defaultdict(list)
    failures: list[str] = []
    no_fence: list[str] = []
    no_reach: list[str] = []  # documented errors: nothing reachable, a budget below any trip
    worst: dict[str, tuple[float, str, dict[str, object]]] = {}
    t_all = time.perf_counter()
    cases = plan_cases() if SHARED.exists() and not args.no_plans else []
    if not SHARED.exists():
        print(f"{SHARED} is absent: the shared and scene plans are skipped")

    def record(group: str, name: str, alt: float, site: Site) -> None:
        r = run_case(site, args.time_limit)
        r.update(group=group, name=name, alt=alt)
        rows[(group, alt)].append(r)
        if args.jsonl is not None:
            with args.jsonl.open("a") as fh:
                fh.write(json.dumps(r, default=float) + "\n")
        if not r["ok"]:
            err = str(r["error"])
            documented = "no part of the searchable area can be photographed" in err or (
                err.startswith("budget:") and "cannot reach any waypoint" in err
            )  # nothing reachable; a budget (half the tour) below the shortest round trip
            (no_reach if documented else failures).append(f"{group} {name} {alt:g} m")
            return
        for key in ("mass", "missed"):
            kind = f"{key} ({'generated' if group == 'generated' else 'plans'})"
            if float(r[key]) >= worst.get(kind, (-1.0, "", {}))[0]:  # type: ignore[arg-type]
                worst[kind] = (float(r[key]), f"{group} {name} {alt:g} m", r)  # type: ignore[arg-type]

    for alt in args.altitudes:
        for group, name, area in cases:
            if isinstance(area, str):
                if alt == args.altitudes[0]:
                    no_fence.append(f"{name}: {area}")
                continue
            record(group, name, alt, Site(seed=0, area=area, altitude_m=alt, margin_m=5.0))  # type: ignore[arg-type]
        if cases:
            print(f"... plans at {alt:g} m done, {time.perf_counter() - t_all:.0f} s", flush=True)
    for seed in range(
        args.first_seed, args.generated
    ):  # seed by seed: a run cut short still has every altitude
        for alt in args.altitudes:
            record("generated", f"seed {seed}", alt, random_site(seed, alt))
        if seed % 10 == 9:
            print(f"... {seed + 1} fences done, {time.perf_counter() - t_all:.0f} s", flush=True)
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for (group, alt), rs in sorted(rows.items(), key=lambda kv: (kv[0][0], kv[0][1])):
        print("| " + " | ".join(table_row(group, alt, rs)) + " |")
    print()
    for kind, (v, where, r) in sorted(worst.items()):
        split = ", ".join(f"{k} {100 * float(r[k]):.2f} %" for k in ("never", "pocket", "missed"))  # type: ignore[arg-type]
        print(f"worst {kind}: {100 * v:.3f} % ({where}; {split}; margin {r.get('margin', '')})")
    print(f"plans without an inclusion fence (documented error, not planned): {len(no_fence)}")
    for line in no_fence:
        print(f"  {line}")
    print(f"documented errors (nothing reachable; budget below any round trip): {len(no_reach)}")
    for line in no_reach:
        print(f"  {line}")
    print(f"failures: {len(failures)}")
    for line in failures[:30]:
        print(f"  {line}")
    print(f"total {time.perf_counter() - t_all:.0f} s")
    if not args.no_timing:
        print("\ntravel model, 40 m, margin 5 m:")
        for label, m, s in travel_model_timing():
            print(f"  {label:<40} {m:>5} waypoints {s:>7.2f} s")


if __name__ == "__main__":
    main()
