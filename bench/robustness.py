"""Real sites: does every fence plan at every altitude with every planner? (issue 11 item 5)

Cases: the QGroundControl plans in ``../shared/data/plans``, the scene plans in
``../shared/data/scenes/*/plan.plan``, the site of ``tests/sites.py`` and generated fences
(``tests/fences.py``; the same seed scaled to each altitude's footprint), at 15, 20, 30, 40, 60 and
90 m, with a random block prior. Each case builds the waypoints and the travel model as the
pipeline does (safety margin 5 m for the plans, the generator's 0/2/5 m for generated fences),
then runs every planner that needs no optional module and checks the route (``check_route``:
coverage planners must photograph every waypoint; every leg clear of the margin).

Per group and altitude it prints the share of cases where every planner planned, the cells moved
off their centre, the cells and the probability mass left out (mean and max), split into mass no
point of the free space sees (margin slivers) and mass seen only from free space not joined to the
launch (pockets, fence islands); the mass no photo sees (left out, plus the unseen part of the
kept cells, taking the prior as even within a cell); the lowest share, over the cases, of 2,000
uniform targets in reachable cells that coverage-tsp and lawnmower find (simulated, photos only,
p_detect 1); and the seconds per case. Then the travel-model timing: 2,000 waypoints
among 15 no-fly zones, against the same waypoints with no zone (the Euclidean floor).

Run: ``PYTHONPATH=src nice .venv/bin/python bench/robustness.py --generated 30`` (~10 min on the
2-core VM).
"""

from __future__ import annotations

import argparse
import dataclasses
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
from lmpath.waypoints import footprint, get_camera, place_photo_points  # noqa: E402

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


def unseen_split(site: Site, ws: object) -> tuple[float, float]:
    """Mass left out that no free-space point sees, and mass seen only from unjoined free space."""
    lost = np.setdiff1d(np.arange(len(ws.cells)), ws.cell_index)  # type: ignore[attr-defined]
    if not len(lost):
        return 0.0, 0.0
    graph = TravelGraph(site.area, site.margin_m)
    free = graph._fence_soft
    if graph._soft_zones.parts:
        free = free.difference(shapely.union_all(list(graph._soft_zones.parts)))
    fp = footprint(get_camera(CAMERA), altitude_m=site.altitude_m)
    cells = ws.cells  # type: ignore[attr-defined]
    sub = dataclasses.replace(
        cells,
        centres=cells.centres[lost],
        pieces=cells.pieces[lost],
        index=cells.index[lost],
    )
    seen = place_photo_points(sub, free, (fp.side_m, fp.front_m)).reachable
    mass = ws.mass[lost]  # type: ignore[attr-defined]
    return float(mass[~seen].sum()), float(mass[seen].sum())


def found_share(site: Site, ws: object, route: object, n: int = 2000) -> float:
    """Share of uniform targets in reachable cells that the route finds (p_detect 1, photos)."""
    from lmpath.simulation import simulate

    rng = np.random.default_rng(site.seed)
    area = site.area.area
    x0, y0, x1, y1 = area.bounds
    pts = rng.uniform([x0, y0], [x1, y1], (4 * n, 2))
    pts = pts[shapely.contains_xy(area, pts[:, 0], pts[:, 1])][:n]
    cells = ws.cells  # type: ignore[attr-defined]
    ti, ci = shapely.STRtree(cells.pieces).query(shapely.points(pts), predicate="within")
    reach = np.zeros(len(pts), bool)
    reach[ti] = np.isin(ci, ws.cell_index)  # type: ignore[attr-defined]
    if not reach.any():
        return float("nan")
    fp = footprint(get_camera(CAMERA), altitude_m=site.altitude_m)
    res = simulate(
        route,  # type: ignore[arg-type]
        pts[reach],
        speed_m_s=10.0,
        footprint_m=(fp.side_m, fp.front_m),
        line_angle_rad=cells.angle,
    )
    return float(res.found.mean())


def run_case(site: Site) -> dict[str, object]:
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
            time_limit_s=1.0,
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
            row[f"found {name}"] = found_share(site, ws, route)
    sliver, pocket = unseen_split(site, ws)
    pl = ws.placement
    kept = ws.cell_index
    row.update(
        unseen=float(np.sum(ws.mass[kept] * (1.0 - pl.seen_share[kept]))) + ws.unreachable_mass,
        cells=len(ws.cells),
        moved=ws.moved_cells,
        dropped=ws.unreachable_cells,
        mass=ws.unreachable_mass,
        sliver=sliver,
        pocket=pocket,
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--generated", type=int, default=30, help="generated fences (seeds 0..N-1)")
    ap.add_argument("--altitudes", type=float, nargs="*", default=list(ALTITUDES))
    ap.add_argument("--no-timing", action="store_true")
    args = ap.parse_args()
    logging.getLogger("lmpath").setLevel(logging.ERROR)
    rows: dict[tuple[str, float], list[dict[str, object]]] = defaultdict(list)
    failures: list[str] = []
    no_fence: list[str] = []
    worst: tuple[float, str] = (0.0, "")
    t_all = time.perf_counter()
    cases = plan_cases() if SHARED.exists() else []
    if not SHARED.exists():
        print(f"{SHARED} is absent: the shared and scene plans are skipped")
    for alt in args.altitudes:
        for group, name, area in cases:
            if isinstance(area, str):
                if alt == args.altitudes[0]:
                    no_fence.append(f"{name}: {area}")
                continue
            site = Site(seed=0, area=area, altitude_m=alt, margin_m=5.0)  # type: ignore[arg-type]
            r = run_case(site)
            rows[(group, alt)].append(r)
            if not r["ok"]:
                failures.append(f"{group} {name} {alt:g} m: {r['error']}")
            elif float(r["mass"]) > worst[0]:  # type: ignore[arg-type]
                worst = (float(r["mass"]), f"{group} {name} {alt:g} m")  # type: ignore[arg-type]
        for seed in range(args.generated):
            site = random_site(seed, alt)
            r = run_case(site)
            rows[("generated", alt)].append(r)
            if not r["ok"]:
                failures.append(f"generated seed {seed} {alt:g} m: {r['error']}")
        print(f"... {alt:g} m done, {time.perf_counter() - t_all:.0f} s", flush=True)
    hdr = (
        f"{'group':<12} {'alt':>4} {'cases':>5} {'planned':>8} {'cells':>6} {'moved':>6} "
        f"{'dropped':>7} {'mass %':>7} {'max %':>6} {'sliver %':>8} {'pocket %':>8} "
        f"{'unseen %':>8} {'found tsp':>9} {'found lm':>8} {'s/case':>6}"
    )
    print(hdr)
    print("-" * len(hdr))
    for (group, alt), rs in sorted(rows.items(), key=lambda kv: (kv[0][0], kv[0][1])):
        ok = [r for r in rs if r["ok"]]
        cells = sum(int(r.get("cells", 0)) for r in ok)  # type: ignore[call-overload]
        mass = [float(r["mass"]) for r in ok]  # type: ignore[arg-type]
        print(
            f"{group:<12} {alt:>4g} {len(rs):>5} {100 * len(ok) / max(len(rs), 1):>7.0f}% "
            f"{cells:>6} {sum(int(r['moved']) for r in ok):>6} "  # type: ignore[call-overload]
            f"{sum(int(r['dropped']) for r in ok):>7} "  # type: ignore[call-overload]
            f"{100 * float(np.mean(mass)) if mass else 0:>7.2f} "
            f"{100 * max(mass, default=0):>6.2f} "
            f"{100 * float(np.mean([r['sliver'] for r in ok])) if ok else 0:>8.2f} "
            f"{100 * float(np.mean([r['pocket'] for r in ok])) if ok else 0:>8.2f} "
            f"{100 * float(np.mean([r['unseen'] for r in ok])) if ok else 0:>8.2f} "
            f"{_min(ok, 'found coverage-tsp'):>9.4f} {_min(ok, 'found lawnmower'):>8.4f} "
            f"{float(np.mean([r['seconds'] for r in rs])):>6.2f}"
        )
    print(f"\nworst mass left out on a plan: {100 * worst[0]:.2f} % ({worst[1]})")
    print(f"plans without an inclusion fence (documented error, not planned): {len(no_fence)}")
    for line in no_fence:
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
