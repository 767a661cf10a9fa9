"""Memory and seconds per stage of ``lmpath plan`` on square fences of 1, 4, 25, 45 and 100 km^2.

Each case is a square fence (UTM 32N, no no-fly zones, launch at a corner) and a uniform prior
GeoTIFF (10 m pixels), written by :func:`make_case`. Every case runs in its own child process
(``run_plan`` with ``--prior``), once on this tree's sources ("new") and once on the sources of
``--old-rev`` exported with ``git archive`` ("old"), so both are measured in the same run on the
same machine. The child samples its resident set size every 20 ms and attributes each sample to
the stage the pipeline's ``stage NAME ...`` log line last announced; it also caps its address space
(``--max-gb``) so that a run that would take the machine's memory fails with a MemoryError instead.

    python bench/scale.py [--cases 1 4 25 45 100 10k@60] [--time-limit 10] [--old-rev REV]
        [--no-old] [--max-gb 8] [--json OUT]

45 km^2 is issue 17's 6.7 km fence (a MemoryError before); ``10k@60`` is issue 16's case: a
5.2 x 5.2 km fence flown at the altitude whose line spacing is 60 m (about 10,000 cells).

The ``limit`` column says whether the route stage kept to ``--time-limit`` plus the documented
slack (:data:`SLACK`, 10 %); ``valid`` whether the route visits every waypoint once, starts and
ends at the launch and its expected time agrees with its own path (``check.path_times``: no
dense matrix is built for the check).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
#: main before the on-demand leg times (dense float32 time matrix above 2,000 waypoints); the
#: first part of issue 17 item 4 (lazy row blocks, memory refusal) was measured against 95fa2c4
OLD_REV = "b7ac8dd"
#: Share of ``--time-limit`` the route stage may run over and still count as within it.
SLACK = 0.10
CASES = ("1", "4", "25", "45", "100", "10k@60")
ORIGIN = (465000.0, 5247000.0)  # EPSG:32632, near Zurich
CRS = "EPSG:32632"


def case_geometry(case: str) -> tuple[float, float | None]:
    """(side of the square fence in metres, line spacing wanted or None for the default altitude)."""
    if case == "10k@60":  # 60 m lines, photos 45 m apart along them (4:3): 10,000 cells
        return 5200.0, 60.0
    return 1000.0 * float(case) ** 0.5, None


def square_plan(
    folder: Path, side_m: float, home_xy: tuple[float, float]
) -> tuple[Path, tuple[float, float]]:
    """Write ``square.plan``: a ``side_m`` square fence at ``ORIGIN``, the launch at ``home_xy``
    (metres from the square's corner); return its path and the launch's (lat, lon)."""
    import numpy as np

    from lmpath.geo.frame import LocalFrame

    frame = LocalFrame(CRS)
    x0, y0 = ORIGIN

    def ll(pts: list[tuple[float, float]]) -> list[list[float]]:
        out = frame.to_wgs84(np.array([[x0 + x, y0 + y] for x, y in pts]))
        return [[float(lat), float(lon)] for lon, lat in out]

    s = side_m
    fence = ll([(0, 0), (s, 0), (s, s), (0, s)])
    home = ll([home_xy])[0]
    plan = {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "geoFence": {
            "version": 2,
            "polygons": [{"inclusion": True, "polygon": fence, "version": 1}],
            "circles": [],
        },
        "mission": {
            "version": 2,
            "firmwareType": 12,
            "vehicleType": 2,
            "cruiseSpeed": 15,
            "hoverSpeed": 5,
            "globalPlanAltitudeMode": 1,
            "items": [],
            "plannedHomePosition": [home[0], home[1], 400.0],
        },
        "rallyPoints": {"version": 2, "points": []},
    }
    folder.mkdir(parents=True, exist_ok=True)
    plan_path = folder / "square.plan"
    plan_path.write_text(json.dumps(plan))
    return plan_path, (home[0], home[1])


def make_case(folder: Path, side_m: float) -> tuple[Path, Path]:
    """Write ``square.plan`` (a ``side_m`` square fence) and ``uniform.tif`` into ``folder``."""
    import numpy as np
    from affine import Affine

    from lmpath.raster_io import write_geotiff
    from lmpath.types import GeoRaster

    plan_path, _ = square_plan(folder, side_m, (5.0, 5.0))
    x0, y0 = ORIGIN
    s = side_m
    px = 10.0
    n = int(np.ceil((s + 40) / px))
    data = np.ones((n, n), np.float32)
    raster = GeoRaster(data, Affine(px, 0, x0 - 20, 0, -px, y0 - 20 + n * px), CRS)
    prior = write_geotiff(folder / "uniform.tif", raster)
    return plan_path, prior


def _rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def child(folder: Path, side_m: float, spacing_m: float | None, time_limit: float) -> None:
    """Run one case in this process and print one JSON line (the parent reads it)."""
    import logging

    from lmpath.params import Params
    from lmpath.pipeline import run_plan
    from lmpath.waypoints import footprint, get_camera

    stage = ["start"]
    peak: dict[str, int] = {}
    done = threading.Event()

    def sample() -> None:
        while not done.is_set():
            r = _rss_bytes()
            peak[stage[0]] = max(peak.get(stage[0], 0), r)
            time.sleep(0.02)

    class Marks(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            msg = record.getMessage()
            if msg.startswith("stage ") and msg.endswith(" ..."):
                r = _rss_bytes()
                peak[stage[0]] = max(peak.get(stage[0], 0), r)
                stage[0] = msg[6:-4]

    log = logging.getLogger("lmpath")
    log.setLevel(logging.INFO)
    log.addHandler(Marks())
    threading.Thread(target=sample, daemon=True).start()
    plan, prior = make_case(folder, side_m)
    params = Params().replace("planner", time_limit_s=time_limit)
    if spacing_m is not None:
        cam = get_camera(params.survey.camera)
        unit = footprint(cam, altitude_m=1.0).line_spacing_m
        params = params.replace("survey", altitude_m=round(spacing_m / unit, 3))
    rec: dict[str, Any] = {"altitude_m": params.survey.altitude_m}
    base = _rss_bytes()
    t0 = time.perf_counter()
    try:
        out = run_plan(plan, "person", params, prior=prior)
        rec.update(
            ok=True,
            n_waypoints=len(out.waypoints),
            stage_seconds=out.stage_seconds,
            expected_time_s=out.route.expected_time_s,
            solver_seconds=out.route.solver_seconds,
        )
        rec["peak_rss_before_check"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        rec["valid"] = _valid(out)
    except MemoryError:
        rec.update(ok=False, error="MemoryError (traceback in the old code)")
    except Exception as exc:  # the typed refusals: LmpathError subclasses
        rec.update(ok=False, error=f"{type(exc).__name__}: {exc}")
    rec["seconds"] = time.perf_counter() - t0
    done.set()
    peak[stage[0]] = max(peak.get(stage[0], 0), _rss_bytes())
    rec["base_rss"] = base
    rec["stage_peak_rss"] = peak
    rec["peak_rss"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    print("RESULT " + json.dumps(rec))


def _valid(out: Any) -> bool:
    """Every waypoint once, launch to launch, expected time consistent with the flown path."""
    import numpy as np

    from lmpath.planning.check import path_times

    r, pr = out.route, out.problem
    if sorted(np.asarray(r.order).tolist()) != list(range(pr.m)):
        return False
    launch = pr.area.launch_xy
    if not (np.allclose(r.path_xy[0], launch) and np.allclose(r.path_xy[-1], launch)):
        return False
    t = path_times(r, pr)[np.flatnonzero(r.path_is_waypoint)]
    expected = float(np.dot(pr.waypoints.p[r.order], t))
    return bool(np.isclose(expected, r.expected_time_s, rtol=1e-4))


def export_old(rev: str, dest: Path) -> Path:
    """``src/`` of ``rev`` under ``dest`` (via ``git archive``)."""
    arch = subprocess.run(
        ["git", "-C", str(ROOT), "archive", rev, "src"], check=True, capture_output=True
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=arch, check=True)
    return dest / "src"


def run_child(
    src: Path, folder: Path, case: str, time_limit: float, max_gb: float
) -> dict[str, Any]:
    """One case in a fresh interpreter on the sources ``src``."""
    side, spacing = case_geometry(case)
    cmd = [
        sys.executable,
        __file__,
        "--child",
        str(folder),
        str(side),
        "" if spacing is None else str(spacing),
        str(time_limit),
        str(max_gb),
    ]
    env = {**os.environ, "PYTHONPATH": str(src), "PYTHONWARNINGS": "ignore"}
    t0 = time.perf_counter()
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")]
    if not lines:
        tail = (p.stderr.strip().splitlines() or ["no output"])[-1]
        return {"ok": False, "error": f"exit {p.returncode}: {tail}", "wall_s": wall}
    rec: dict[str, Any] = json.loads(lines[-1][7:])
    rec["wall_s"] = wall
    return rec


def _gib(b: int | None) -> str:
    return "-" if not b else f"{b / 2**30:.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=CASES)
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--old-rev", default=OLD_REV)
    ap.add_argument("--no-old", action="store_true", help="measure this tree only")
    ap.add_argument("--max-gb", type=float, default=8.0, help="address-space cap of a child")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    print(f"# {platform.node()}, {os.cpu_count()} cores, {time.strftime('%Y-%m-%d %H:%M')} UTC")
    print(f"# --time-limit {a.time_limit}, old = {a.old_rev}, address-space cap {a.max_gb} GB")
    head = (
        f"{'case':>7} {'code':>4} {'m':>6} {'plan+prior s':>12} {'waypts s':>8} {'route s':>8} "
        f"{'total s':>8} {'peak GiB':>8} {'route GiB':>9} {'limit':>5} {'valid':>5}  outcome"
    )
    print(head)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        srcs = [("new", ROOT / "src")]
        if not a.no_old:
            srcs.append(("old", export_old(a.old_rev, Path(tmp))))
        for case in a.cases:
            for code, src in srcs:
                folder = Path(tmp) / f"case-{case.replace('@', '-')}"
                rec = run_child(src, folder, case, a.time_limit, a.max_gb)
                rec.update(case=case, code=code)
                rows.append(rec)
                st = rec.get("stage_seconds", {})
                pk = rec.get("stage_peak_rss", {})
                route_s = st.get("route")
                within = (
                    "-" if route_s is None else str(route_s <= a.time_limit * (1 + SLACK)).lower()
                )
                valid = "-" if "valid" not in rec else str(rec["valid"]).lower()
                outcome = (
                    f"E[T] {rec['expected_time_s']:.0f} s"
                    if rec.get("ok")
                    else str(rec.get("error"))[:110]
                )
                print(
                    f"{case:>7} {code:>4} {rec.get('n_waypoints', '-'):>6} "
                    f"{st.get('plan', 0) + st.get('prior', 0):>12.1f} "
                    f"{st.get('waypoints', 0):>8.1f} {st.get('route', 0):>8.1f} "
                    f"{rec['wall_s']:>8.1f} {_gib(rec.get('peak_rss')):>8} "
                    f"{_gib(pk.get('route')):>9} {within:>5} {valid:>5}  {outcome}",
                    flush=True,
                )
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        folder, side, spacing, limit, max_gb = sys.argv[2:7]
        cap = int(float(max_gb) * 2**30)
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
        child(Path(folder), float(side), float(spacing) if spacing else None, float(limit))
    else:
        main()
