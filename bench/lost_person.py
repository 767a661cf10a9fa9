"""The distance-ring prior scored on real lost-person cases, as MapScore scored it.

For each case (IPP and find location, ISRID subject category, eco-region, terrain) the bench draws
the subject's prior on a square box around the IPP (MapScore: 25 km, 5 m cells; IPP at the centre
cell) and takes MapScore's rank score R of the find cell (:func:`lmpath.simulation.prior_scores.
rank_scores`: r = (n + m / 2) / N, R = (0.5 - r) / 0.5). Models: ``ring`` (MapScore's Euclidean
distance rings from the ISRID 25/50/75/95 % distances, :mod:`lmpath.subjects.ring` ``rings``),
``lognormal`` (a log-normal fitted to the same four distances) and ``uniform`` (0 by construction:
the check). Cases whose find lies outside the box are listed and left out of the means.

Category names are mapped with :data:`lmpath.subjects.isrid.ISRID_NAMES`; a name without a table
(``Child`` without an age band, ``Vehicle``, ``Vehicle-4wd``, blank) gets the ``other`` row, as
MapScore's own lookup (``gettif``) does. No map context is available offline for these cases, so
ring x context is not scored here.

Run: ``nice python bench/lost_person.py --cases ../shared/data/lostperson/arizona_cases.csv
--model ring --json out.json [--cell-m 5] [--box-km 25] [--expected] [--by-ring]``; one record per case (``case``,
``subject_category``, ``R``) and the mean, per category/terrain, go to ``--json``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
from pyproj import Geod

from lmpath.simulation.prior_scores import rank_scores
from lmpath.subjects import get_profile, ring_density
from lmpath.subjects.isrid import ISRID_NAMES

MODELS = ("ring", "lognormal", "uniform")
_GEOD = Geod(ellps="WGS84")
PUBLISHED_R = 0.78  # MapScore, distance rings, 376 ISRID cases (95 % CI 0.74-0.82)


def read_cases(path: Path) -> list[dict[str, Any]]:
    """The cases of a CSV with MapScore's columns (see ../shared/data/lostperson/README.md)."""
    need = {"case", "ipp_lat", "ipp_lon", "find_lat", "find_lon", "subject_category"}
    with path.open(newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    if not rows or not need <= set(rows[0]):
        sys.exit(f"{path}: needs the columns {sorted(need)}")
    cases = []
    for row in rows:
        cat = row["subject_category"].strip()
        eco = (row.get("eco_region") or "temperate").strip().lower()
        terrain = (row.get("terrain") or "flat").strip().lower()
        lon0, lat0 = float(row["ipp_lon"]), float(row["ipp_lat"])
        az, _, dist = _GEOD.inv(lon0, lat0, float(row["find_lon"]), float(row["find_lat"]))
        cases.append(
            {
                "case": row["case"],
                "subject_category": cat,
                "profile": ISRID_NAMES.get(cat.lower(), "other"),
                "eco": eco,
                "terrain": terrain,
                "dx_m": dist * math.sin(math.radians(az)),
                "dy_m": dist * math.cos(math.radians(az)),
                "distance_m": dist,
            }
        )
    return cases


def expected_r(prior: np.ndarray) -> float:
    """Mean R of finds drawn from ``prior`` itself inside the box: what R the model scores where
    the published table holds exactly (MapScore's tie rule, so rings cap it below 1)."""
    flat = prior.ravel().astype(np.float64)
    v = np.sort(flat)
    hi = np.searchsorted(v, flat, side="right")
    lo = np.searchsorted(v, flat, side="left")
    r = ((len(v) - hi) + (hi - lo) / 2.0) / len(v)
    return float(((0.5 - r) / 0.5 * flat).sum() / flat.sum())


def score_cases(
    cases: list[dict[str, Any]],
    model: str,
    *,
    cell_m: float,
    box_km: float,
    expected: bool = False,
) -> list[dict[str, Any]]:
    """R per case: cases sharing one table row share one prior grid (one sort per group)."""
    half = round(box_km * 500.0 / cell_m)
    n = 2 * half + 1
    axis = (np.arange(n, dtype=np.float32) - half) * np.float32(cell_m)
    dist = np.hypot(axis[None, :], axis[:, None])  # row 0 is the south edge here
    mask = np.ones((n, n), bool)
    groups: dict[str, list[dict[str, Any]]] = defaultdict(list)
    records = []
    for c in cases:
        ring = get_profile(c["profile"]).ring(c["terrain"], c["eco"])
        band = int(np.searchsorted(ring.edges_m, c["distance_m"], side="right"))  # 1-5; 6: beyond
        c = {**c, "row": ring.source, "ring_km": list(ring.quartiles_km), "ring": band}
        col = half + round(c["dx_m"] / cell_m)
        row = half + round(c["dy_m"] / cell_m)
        if not (0 <= row < n and 0 <= col < n):
            records.append({**c, "R": None, "note": "find outside the box"})
            continue
        groups[ring.source].append({**c, "rc": (row, col), "_ring": ring})
    for items in groups.values():
        if model == "uniform":
            prior = np.ones((n, n), np.float32)
        else:
            name = "rings" if model == "ring" else "lognormal"
            prior = ring_density(dist, items[0]["_ring"], name, r_min_m=cell_m / 2).astype(
                np.float32
            )
        rc = np.array([it["rc"] for it in items])
        r_values = rank_scores(prior, mask, rc)
        extra = {"R_if_table_holds": round(expected_r(prior), 4)} if expected else {}
        for it, r in zip(items, r_values, strict=True):
            records.append({**it, "R": round(float(r), 4), **extra})
    for rec in records:
        rec.pop("_ring", None)
        rec.pop("rc", None)
    order = {c["case"]: i for i, c in enumerate(cases)}
    return sorted(records, key=lambda r: order[r["case"]])


def summarise(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean R overall and by category/terrain (scored cases only)."""
    scored = [r for r in records if r["R"] is not None]
    by: dict[str, list[float]] = defaultdict(list)
    for r in scored:
        by[f"{r['subject_category'] or '(blank)'} / {r['terrain']}"].append(r["R"])
    rs = np.array([r["R"] for r in scored])
    table = [r["R_if_table_holds"] for r in scored if "R_if_table_holds" in r]
    bands = np.bincount([min(r["ring"], 6) for r in records], minlength=7)[1:]
    se = float(rs.std(ddof=1) / math.sqrt(len(rs))) if len(rs) > 1 else float("nan")
    return {
        "n_cases": len(records),
        "n_scored": len(scored),
        "mean_R": round(float(rs.mean()), 4),
        # the same cases' mean R if their finds followed the published table (--expected)
        "mean_R_if_table_holds": round(float(np.mean(table)), 4) if table else None,
        "ci95": [round(float(rs.mean() - 1.96 * se), 4), round(float(rs.mean() + 1.96 * se), 4)],
        # share of all cases whose find lies in ring 1-5 (0-25-50-75-95-190 %) and beyond
        "find_ring_shares": [round(float(b) / len(records), 3) for b in bands],
        "by_category_terrain": {
            k: {"n": len(v), "mean_R": round(float(np.mean(v)), 4)}
            for k, v in sorted(by.items(), key=lambda kv: -len(kv[1]))
        },
    }


def ring_decomposition(cases: list[dict[str, Any]], *, cell_m: float, box_km: float) -> dict:
    """The ring model's R split by the ring each find lies in (``--by-ring``).

    With MapScore's tie rule every cell of one ring has the same R, so a case's R is R_k of its
    find's ring k (inside the box): the mean R over the cases is exactly sum_k share_k R_k, and
    "the table held" is the same sum with the prior's own in-box ring masses as the shares. The
    difference between the two is then the per-ring sum of (share found - share expected) x R_k:
    nothing else enters.
    """
    half = round(box_km * 500.0 / cell_m)
    n = 2 * half + 1
    axis = (np.arange(n, dtype=np.float64) - half) * cell_m
    dist = np.hypot(axis[None, :], axis[:, None])
    rows: dict[str, dict[str, Any]] = {}
    for c in cases:
        ring = get_profile(c["profile"]).ring(c["terrain"], c["eco"])
        col = half + round(c["dx_m"] / cell_m)
        row = half + round(c["dy_m"] / cell_m)
        if not (0 <= row < n and 0 <= col < n):
            continue
        rec = rows.setdefault(ring.source, {"ring": ring, "bands": []})
        rec["bands"].append(int(np.searchsorted(ring.edges_m, dist[row, col], side="right")))
    out: dict[str, Any] = {"rows": {}}
    tot_actual = tot_table = 0.0
    n_all = 0
    gap_by_band = np.zeros(6)
    for source, rec in sorted(rows.items(), key=lambda kv: -len(kv[1]["bands"])):
        prior = ring_density(dist, rec["ring"], "rings").ravel()
        band = np.searchsorted(rec["ring"].edges_m, dist.ravel(), side="right")  # 1..6
        v = np.sort(prior)
        hi = np.searchsorted(v, prior, side="right")
        lo = np.searchsorted(v, prior, side="left")
        r_cell = (0.5 - ((len(v) - hi) + (hi - lo) / 2.0) / len(v)) / 0.5
        r_k = np.array([r_cell[band == k].mean() if (band == k).any() else np.nan
                        for k in range(1, 7)])  # fmt: skip
        mass = np.array([prior[band == k].sum() for k in range(1, 7)]) / prior.sum()
        found = np.bincount(rec["bands"], minlength=7)[1:7] / len(rec["bands"])
        r_act = float(np.nansum(found * r_k))
        r_tab = float(np.nansum(mass * r_k))
        m = len(rec["bands"])
        n_all += m
        tot_actual += m * r_act
        tot_table += m * r_tab
        gap_by_band += m * np.nan_to_num((found - mass) * r_k)
        out["rows"][source] = {
            "n": m,
            "R_by_ring": [round(float(x), 4) for x in r_k],
            "table_in_box_share": [round(float(x), 4) for x in mass],
            "found_share": [round(float(x), 4) for x in found],
            "R_found": round(r_act, 4),
            "R_if_table_holds": round(r_tab, 4),
        }
    out["n_scored"] = n_all
    out["mean_R_found"] = round(tot_actual / n_all, 4)
    out["mean_R_if_table_holds"] = round(tot_table / n_all, 4)
    out["gap_by_ring"] = [round(float(x / n_all), 4) for x in gap_by_band]
    return out


def print_decomposition(d: dict[str, Any]) -> None:
    """The ``--by-ring`` table."""
    print("\nring model, R by the ring the find lies in (0-25-50-75-95-190 %, beyond the rings):")
    for source, r in d["rows"].items():
        rk = " ".join(f"{x:>6.3f}" for x in r["R_by_ring"])
        fs = " ".join(f"{100 * x:>3.0f}" for x in r["found_share"])
        ts = " ".join(f"{100 * x:>3.0f}" for x in r["table_in_box_share"])
        print(f"  {source:<26} n={r['n']:>2}  R_k {rk}  found % {fs}  table % {ts}  "
              f"R found {r['R_found']:.3f}  if table {r['R_if_table_holds']:.3f}")  # fmt: skip
    gap = " ".join(f"{x:+.3f}" for x in d["gap_by_ring"])
    print(f"  all {d['n_scored']} scored: R found {d['mean_R_found']:.3f}, if the table held "
          f"{d['mean_R_if_table_holds']:.3f}; (found - table) x R_k by ring: {gap}")  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=Path, required=True, help="CSV of cases (MapScore columns)")
    ap.add_argument("--model", choices=MODELS, action="append", help="repeatable; default all")
    ap.add_argument("--json", type=Path, default=None, help="write records and means here")
    ap.add_argument("--cell-m", type=float, default=5.0, help="cell size (MapScore: 5 m)")
    ap.add_argument("--box-km", type=float, default=25.0, help="box side (MapScore: 25 km)")
    ap.add_argument(
        "--expected", action="store_true", help="also the R each model scores if the table holds"
    )
    ap.add_argument(
        "--by-ring", action="store_true", help="also the ring model's R split by the find's ring"
    )
    args = ap.parse_args(argv)
    if not args.cases.exists():
        sys.exit(f"{args.cases}: not found (../shared/data/lostperson holds the Arizona cases)")
    cases = read_cases(args.cases)
    out: dict[str, Any] = {
        "cases": str(args.cases),
        "cell_m": args.cell_m,
        "box_km": args.box_km,
        "published_mean_R_ring": PUBLISHED_R,
        "models": {},
    }
    print(f"{len(cases)} cases, {args.box_km:g} km box, {args.cell_m:g} m cells")
    print(f"{'model':<10} {'scored':>6} {'mean R':>7} {'95 % CI':>15} {'seconds':>8}")
    for model in args.model or list(MODELS):
        t0 = time.perf_counter()
        records = score_cases(
            cases, model, cell_m=args.cell_m, box_km=args.box_km, expected=args.expected
        )
        s = summarise(records)
        sec = time.perf_counter() - t0
        out["models"][model] = {**s, "records": records, "seconds": round(sec, 1)}
        ci = f"{s['ci95'][0]:.3f}-{s['ci95'][1]:.3f}"
        tab = s["mean_R_if_table_holds"]
        tab_s = "" if tab is None else f"   (R if the table held: {tab:.3f})"
        print(f"{model:<10} {s['n_scored']:>6} {s['mean_R']:>7.3f} {ci:>15} {sec:>8.1f}{tab_s}")
    print(f"published (MapScore, 376 ISRID cases, distance rings): {PUBLISHED_R}")
    first = next(iter(out["models"].values()))
    print("\nper category / terrain (" + ", ".join(out["models"]) + "):")
    for key, v in first["by_category_terrain"].items():
        vals = " ".join(
            f"{m['by_category_terrain'][key]['mean_R']:>7.3f}" for m in out["models"].values()
        )
        print(f"  {key:<32} n={v['n']:>2} {vals}")
    shares = " / ".join(f"{100 * v:.0f}" for v in first["find_ring_shares"])
    print(f"finds per ring (0-25-50-75-95-190 %, beyond), % of cases: {shares}")
    print("  (the ring model expects 25 / 25 / 25 / 20 / 5 / 0)")
    skipped = [r["case"] for r in first["records"] if r["R"] is None]
    if skipped:
        print(f"left out (find outside the box): {', '.join(skipped)}")
    if args.by_ring:
        out["ring_decomposition"] = ring_decomposition(
            cases, cell_m=args.cell_m, box_km=args.box_km
        )
        print_decomposition(out["ring_decomposition"])
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
