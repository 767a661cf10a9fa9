"""Priors on real scenes with real targets: lift, rank score and search, against trivial priors.

Every scene of ``../shared/data/scenes`` x every prior source x both protocols (``context``: the
prior is built from ``image_context.tif``, every target erased; ``visible``: from ``image.tif``):

* **lift**: mean prior within 3 m of the targets over the mean prior over the fence (1 = uniform);
* **rank**: MapScore rank score (Koester's tie rule), mean over targets (uniform 0, perfect 1);
* **search**: min-time and coverage-tsp planned on the same lattice and flown over the real
  targets (waypoint mode, p_detect 1): min-time's mean time-to-find over coverage-tsp's (``ratio``,
  < 1 is better), its win rate over the targets (ties half) and the share of targets found.

Sources: ``default`` (the offline segmenter as a new user runs it: ``lmpath prior IMAGE --target
WORD``, labels from the offline table), ``learned`` (the same with ``--segmenter learned``, trained
on ``../shared/data/imagery`` only by ``bench/train_segmenter.py``), ``default+ev`` (the default
with ``[prior] target_evidence = 0.5``: the target itself as compact objects of its size),
``default+ev-loso`` (the same with the evidence setting that ``bench/target_evidence.py`` picks on
the *other* scenes, visible protocol), ``context-loso`` (``--segmenter context`` with the model that
``bench/train_context.py`` fits on the *other* nine scenes' erased images; ``context-loso-v2``
the same with the version-2 training, penalty and power by inner folds; ``context-loso-v3`` with
the version-3 features, vegetation half width and edge, :mod:`lmpath.prior.context_geometry`),
``context-kit`` (the
same fitted on the two KIT crops only, the CC-BY ones that could be shipped; on a KIT scene, on the
other KIT crop alone), ``context-towns`` / ``context-towns2`` (the two candidates of
``bench/context_towns.py``, fitted on both images of 18 synthetic demo towns, no real scene), ``context-kit2`` (the same fitted on both images of each KIT crop,
``image_context.tif`` and ``image.tif``; ``context-kit3`` also on a copy of ``image_context.tif``
with as many extra spots inpainted, ``context_train.filled_copy``), the bounds ``oracle-10m`` and ``oracle-20m`` (NOT priors: the
true target density blurred by a Gaussian of 10 or 20 m, an upper reference for what a context
map at that scale could give) and the trivial priors of :mod:`lmpath.prior.trivial` in the same run: ``uniform``, ``grey`` (unsaturated, not dark), ``not-veg`` (excess green < 0.05) and
``threshold``: the single-feature hand threshold with the best mean rank score over the *other*
scenes of the same protocol (leave one scene out; the chosen rule is printed).

Lattice rule (the same for every scene): the dji-mavic-3e preset at the highest altitude, in 0.5 m
steps, whose zero-overlap footprint fits at least 80 times into the fence; lowered by 0.5 m until the
lattice holds >= 60 waypoints. 10 m/s, 1 m safety margin, solver limit ``--time-limit`` s, seed 0.

Results are cached per scene x protocol x source under ``--cache`` (keyed by a hash of the prior
code, the label table and ``BENCH_VERSION``; a row's search figures count only for the same
``--time-limit``), so a rerun only redoes what changed; ``--scenes`` and
``--sources`` filter (the threshold's leave-one-out choice always looks at every scene).

Usage::

    nice python bench/real_scenes.py [--data ../shared/data/scenes] [--scenes a,b] [--sources default,grey]
        [--no-search] [--markdown] [--json OUT.json]
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import platform
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from pyproj import Transformer
from scipy import ndimage as ndi

from lmpath.labels import get_labels
from lmpath.params import LabelParams, Params, PriorParams
from lmpath.prior import build_prior
from lmpath.prior.trivial import PIXEL_FEATURES, grey_mask, not_vegetation, pixel_feature
from lmpath.raster_io import write_geotiff
from lmpath.simulation.evaluate import evaluate_routes
from lmpath.simulation.prior_scores import _discs, lift, rank_score
from lmpath.simulation.real_scenes import RealScene, load_scene, scene_names
from lmpath.simulation.runner import flight_model, plan_all
from lmpath.waypoints.camera import get_camera
from real_scenes_report import PROTOCOLS, TRIVIAL, _f, print_pivot, print_table

ROOT = Path(__file__).resolve().parents[1]
LIFT_RADIUS_M = 3.0
CAMERA = "dji-mavic-3e"
MIN_CELLS = 60
AIM_CELLS = 80
BASELINE = "coverage-tsp"
EVIDENCE = 0.5  # target-evidence weight of the "+ev" rows (a round value, not tuned)

#: Candidate hand thresholds per pixel feature (both directions are tried).
THRESHOLDS: dict[str, tuple[float, ...]] = {
    "saturation": tuple(np.round(np.arange(0.05, 0.55, 0.05), 3)),
    "value": tuple(np.round(np.arange(0.1, 1.0, 0.1), 3)),
    "luma": tuple(np.round(np.arange(0.1, 1.0, 0.1), 3)),
    "exg": tuple(np.round(np.arange(-0.1, 0.225, 0.025), 3)),
    "warm": tuple(np.round(np.arange(-0.15, 0.175, 0.025), 3)),
    "blue": tuple(np.round(np.arange(-0.15, 0.175, 0.025), 3)),
}
assert set(THRESHOLDS) == set(PIXEL_FEATURES)

Rule = tuple[str, float, bool]  # (feature, value, above)


#: Bump when a change to this file changes the figures of cached rows.
BENCH_VERSION = "1"


KIT_SCENES = ("kit_munich_mos179", "kit_munich_munichstreet02_mos90")  # CC-BY 3.0
ORACLE_M = {"oracle-10m": 10.0, "oracle-20m": 20.0}


def fingerprint(source: str) -> str:
    """Hash of the code a cached row of ``source`` depends on (and of BENCH_VERSION).

    Trivial priors depend on :mod:`lmpath.prior.trivial` only; segmenter priors on all of
    ``lmpath.prior``, the vocabulary and the label table.
    """
    src = ROOT / "src" / "lmpath"
    if source in TRIVIAL or source in ORACLE_M:
        files = [src / "prior" / "trivial.py"]
    else:
        files = sorted((src / "prior").rglob("*.py")) + sorted((src / "prior").rglob("*.npz"))
        files += [src / "vocabulary.py", src / "labels" / "table.json"]
        if source == "default+ev-loso":  # the sweep and its pick live there
            files.append(ROOT / "bench" / "target_evidence.py")
        if source.startswith("context-loso") or source.startswith("context-kit"):
            files.append(ROOT / "bench" / "train_context.py")
        if source.startswith("context-towns"):  # the towns, the fit and its choice rule
            files += [ROOT / "bench" / "context_towns.py", ROOT / "bench" / "train_context.py"]
            files += sorted((src / "demo").glob("*.py"))
    h = hashlib.sha256(BENCH_VERSION.encode())
    for f in files:
        if f.is_file():
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


# -- priors -------------------------------------------------------------------------------------


def learned_model() -> Path:
    """The learned segmenter's model file (none is packaged), fitted into ``.cache/`` once."""
    from train_segmenter import ensure_model

    return ensure_model()


def segmenter_prior(
    scene: RealScene,
    protocol: str,
    segmenter: str = "default",
    evidence: float = 0.0,
    model: str | None = None,
) -> np.ndarray:
    """A segmenter's prior as ``lmpath prior IMAGE --target WORD --segmenter S`` makes it."""
    image = scene.images[protocol]
    labels = get_labels(scene.word, LabelParams())
    params = PriorParams(segmenter=segmenter, target_evidence=evidence, model=model)
    prior = build_prior(image, labels, params, mask=scene.mask)
    return np.asarray(prior.heatmap.data, dtype=np.float32)


def binary_scores(candidate: np.ndarray, scene: RealScene, near: np.ndarray) -> tuple[float, float]:
    """(lift, rank score) of a 0/1 map in closed form: rank = hit share - area share.

    A target inside the mask has k more-or-equal pixels (R = 1 - k/N), one outside has k above it
    and N - k equal (R = -k/N); the mean is the share of targets inside minus k/N.
    """
    m = candidate > 0.5
    a = float(m[scene.mask].mean())
    if a <= 0.0:
        return 0.0, 0.0
    rc = scene.targets_rc
    hit = float(m[rc[:, 0], rc[:, 1]].mean())
    return float(m[near].mean()) / a, hit - a


def rule_table(scenes: list[RealScene], protocol: str) -> dict[Rule, dict[str, float]]:
    """Rank score of every candidate hand threshold on every scene, for the leave-one-out choice."""
    table: dict[Rule, dict[str, float]] = {}
    for s in scenes:
        img = np.asarray(s.images[protocol].data)
        near = _near(s)
        for feat, values in THRESHOLDS.items():
            f = pixel_feature(img, feat)
            for v, above in itertools.product(values, (True, False)):
                cand = (f > v) if above else (f < v)
                table.setdefault((feat, float(v), above), {})[s.name] = binary_scores(
                    cand.astype(np.float32), s, near
                )[1]
    return table


def best_rule(table: dict[Rule, dict[str, float]], held_out: str | frozenset[str]) -> Rule:
    """The rule with the best mean rank score over every scene but ``held_out`` (one or a set)."""
    out = frozenset([held_out]) if isinstance(held_out, str) else held_out

    def score(rule: Rule) -> float:
        vals = [v for k, v in table[rule].items() if k not in out]
        return float(np.mean(vals)) if vals else -1.0

    return max(sorted(table), key=score)


def spot_ratio(heat: np.ndarray, scene: RealScene) -> float:
    """Mean prior on the targets' (erased) spots over the mean in a 2 m ring around them.

    The spot is a disc of the erasure's size (the box's long side grown by 25 % and 0.5 m per
    side). On ``image_context.tif`` a ratio well above 1 means the prior keys on the erasure's
    smoothness, not the context; on ``image.tif`` it is what target evidence should raise.
    """
    r = (0.5 * 1.25 * scene.target_length_m + 0.5) / scene.gsd_m
    spot = _discs(scene.mask.shape, scene.targets_rc, r) & scene.mask
    ring = _discs(scene.mask.shape, scene.targets_rc, r + 2.0 / scene.gsd_m) & scene.mask & ~spot
    inner, outer = float(heat[spot].mean()), float(heat[ring].mean()) if ring.any() else 0.0
    return inner / outer if outer > 0 else float("nan")


def _near(scene: RealScene) -> np.ndarray:
    return _discs(scene.mask.shape, scene.targets_rc, LIFT_RADIUS_M / scene.gsd_m) & scene.mask


# -- search -------------------------------------------------------------------------------------


def lattice_altitude(fence_area_m2: float, camera: str = CAMERA) -> float:
    """Highest altitude (0.5 m steps) whose zero-overlap footprint fits AIM_CELLS times in the fence."""
    cam = get_camera(camera)
    per_m2 = (cam.sensor_width_mm / cam.focal_length_mm) * (
        cam.sensor_height_mm / cam.focal_length_mm
    )
    h = np.sqrt(fence_area_m2 / (AIM_CELLS * per_m2))
    return max(0.5, float(np.floor(h * 2) / 2))


def search(
    scene: RealScene, heat: np.ndarray, protocol: str, work: Path, time_limit: float
) -> dict[str, Any]:
    """Plan coverage-tsp and min-time on ``heat`` and fly both over the scene's targets."""
    grid = scene.images[protocol]
    path = write_geotiff(work / f"{scene.name}-prior.tif", grid.with_data(heat.astype(np.float32)))
    alt = lattice_altitude(scene.fence_area_m2)
    while True:
        p = (
            Params()
            .replace("planner", time_limit_s=time_limit, seed=0, safety_margin_m=1.0)
            .replace("survey", camera=CAMERA, altitude_m=alt)
        )
        planned = plan_all(scene.plan, p, [BASELINE, "min-time"], target=scene.word, prior=path)
        m = len(planned.outcome.waypoints)
        if m >= MIN_CELLS or alt <= 0.5:
            break
        alt -= 0.5
    frame = planned.outcome.area.frame
    to_ll = Transformer.from_crs(grid.crs, "EPSG:4326", always_xy=True)
    lon, lat = to_ll.transform(scene.targets_xy[:, 0], scene.targets_xy[:, 1])
    xy = frame.to_local(np.column_stack([lon, lat]))
    flight = flight_model(planned.outcome, mode="waypoint", p_detect=1.0)
    ev = evaluate_routes(planned.routes, xy, flight, baseline=BASELINE, seed=0, n_boot=0)
    rec = ev.to_dict()["planners"]
    mt, base = rec["min-time"], rec[BASELINE]
    return {
        "altitude_m": alt,
        "cells": m,
        "ratio": mt["penalised_mean_time_s"] / base["penalised_mean_time_s"],
        "win_rate": mt["win_rate_vs_baseline"],
        "found": mt["found_fraction"],
        "found_baseline": base["found_fraction"],
    }


# -- driver -------------------------------------------------------------------------------------


def _cache_path(cache: Path, scene: str, protocol: str, source: str) -> Path:
    return cache / f"{scene}--{protocol}--{source}.json"


def score_row(
    scene: RealScene,
    protocol: str,
    source: str,
    make: Callable[[], tuple[np.ndarray, str]],
    args: argparse.Namespace,
    work: Path,
) -> dict[str, Any]:
    """One row (cached): the prior's lift, rank score and, unless ``--no-search``, search figures."""
    fp = fingerprint(source)
    cpath = _cache_path(args.cache, scene.name, protocol, source)
    if not args.no_cache and cpath.is_file():
        row: dict[str, Any] = json.loads(cpath.read_text())
        searched = "ratio" in row and row.get("time_limit_s") == args.time_limit
        if row.get("fingerprint") == fp and (args.no_search or searched):
            return row
    t0 = time.perf_counter()
    heat, note = make()
    t_prior = time.perf_counter() - t0
    row = {
        "scene": scene.name,
        "protocol": protocol,
        "source": source,
        "note": note,
        "lift": lift(heat, scene.mask, scene.targets_rc, radius_px=LIFT_RADIUS_M / scene.gsd_m),
        "rank": rank_score(heat, scene.mask, scene.targets_rc),
        "spot": spot_ratio(heat, scene),
        "prior_s": t_prior,
        "fingerprint": fp,
    }
    if source in TRIVIAL and source != "uniform":  # the closed form that picks thresholds
        closed = binary_scores(heat, scene, _near(scene))
        assert abs(closed[1] - row["rank"]) < 1e-6 and abs(closed[0] - row["lift"]) < 1e-6
    if not args.no_search:
        row.update(search(scene, heat, protocol, work, args.time_limit))
        row["time_limit_s"] = args.time_limit  # a cached search counts only for the same limit
    args.cache.mkdir(parents=True, exist_ok=True)
    cpath.write_text(json.dumps(row, indent=1))
    return row


def sources_for(
    scene: RealScene,
    protocol: str,
    tables: dict[str, dict[Rule, dict[str, float]]],
    cache: Path = ROOT / ".cache" / "real_scenes",
) -> dict[str, Callable[[], tuple[np.ndarray, str]]]:
    """Prior source name -> a function making its (H, W) map and a note."""
    img = np.asarray(scene.images[protocol].data)

    def threshold() -> tuple[np.ndarray, str]:
        feat, v, above = best_rule(tables[protocol], scene.name)
        f = pixel_feature(img, feat)
        cand = (f > v) if above else (f < v)
        return cand.astype(np.float32), f"{feat} {'>' if above else '<'} {v:g}"

    from target_evidence import default_heat, evidence_prior, loso_picks

    def loso() -> tuple[np.ndarray, str]:
        st = loso_picks(scene.folder.parent, cache)[scene.name]
        heat = evidence_prior(scene, protocol, st, default_heat(scene, protocol, cache))
        return heat, "sharpness {:g}, larger {:g}, weight {:g}, floor {:g}".format(*st)

    def context_loso() -> tuple[np.ndarray, str]:
        from train_context import loso_models

        path = loso_models(scene.folder.parent, cache / "context-models")[scene.name]
        heat = segmenter_prior(scene, protocol, "context", model=str(path))
        return heat, f"--segmenter context, a model fitted without {scene.name}"

    def context_loso_v2() -> tuple[np.ndarray, str]:
        from train_context import loso_models

        path = loso_models(scene.folder.parent, cache / "context-models", version=2)[scene.name]
        heat = segmenter_prior(scene, protocol, "context", model=str(path))
        return heat, f"--segmenter context, the version-2 model fitted without {scene.name}"

    def context_loso_v3() -> tuple[np.ndarray, str]:
        from train_context import loso_models

        path = loso_models(scene.folder.parent, cache / "context-models", version=3)[scene.name]
        heat = segmenter_prior(scene, protocol, "context", model=str(path))
        return heat, f"--segmenter context, the version-3 model fitted without {scene.name}"

    def context_kit() -> tuple[np.ndarray, str]:
        from train_context import without

        path = without(scene.folder.parent, KIT_SCENES, scene.name, cache / "context-models")
        heat = segmenter_prior(scene, protocol, "context", model=str(path))
        kept = "+".join(n for n in KIT_SCENES if n != scene.name)
        return heat, f"--segmenter context fitted on {kept}"

    def context_kit2(images: tuple[str, ...] = ("context", "visible")) -> tuple[np.ndarray, str]:
        from train_context import without

        path = without(
            scene.folder.parent, KIT_SCENES, scene.name, cache / "context-models", images
        )
        heat = segmenter_prior(scene, protocol, "context", model=str(path))
        kept = "+".join(n for n in KIT_SCENES if n != scene.name)
        return heat, f"--segmenter context fitted on the {'+'.join(images)} images of {kept}"

    def context_towns(n: int) -> tuple[np.ndarray, str]:
        from context_towns import candidate_path

        path = candidate_path(n)  # fitted on 18 synthetic towns only, under .cache/context-towns
        heat = segmenter_prior(scene, protocol, "context", model=str(path))
        return heat, f"--segmenter context, town candidate {n} (bench/context_towns.py)"

    def oracle(sigma_m: float) -> tuple[np.ndarray, str]:
        dens = np.zeros(scene.mask.shape, np.float64)
        np.add.at(dens, (scene.targets_rc[:, 0], scene.targets_rc[:, 1]), 1.0)
        heat = ndi.gaussian_filter(dens, sigma_m / scene.gsd_m, mode="constant") + 1e-12
        return heat.astype(np.float32), f"bound: target density blurred {sigma_m:g} m"

    return {
        "default+ev-loso": loso,
        "context-loso": context_loso,
        "context-loso-v2": context_loso_v2,
        "context-loso-v3": context_loso_v3,
        "context-kit": context_kit,
        "context-kit2": context_kit2,
        "context-kit3": lambda: context_kit2(("context", "visible", "filled")),
        "context-towns": lambda: context_towns(1),
        "context-towns2": lambda: context_towns(2),
        **{k: (lambda v=v: oracle(v)) for k, v in ORACLE_M.items()},
        "default": lambda: (default_heat(scene, protocol, cache), "offline table labels"),
        "learned": lambda: (
            segmenter_prior(scene, protocol, "learned", model=str(learned_model())),
            "offline table labels",
        ),
        "default+ev": lambda: (
            segmenter_prior(scene, protocol, evidence=EVIDENCE),
            f"target evidence {EVIDENCE:g}",
        ),
        "uniform": lambda: (scene.mask.astype(np.float32), ""),
        "grey": lambda: (grey_mask(img), "sat < 0.2, 0.15 < value < 0.95"),
        "not-veg": lambda: (not_vegetation(img), "exg < 0.05"),
        "threshold": threshold,
    }


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns the exit code."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data" / "scenes")
    ap.add_argument("--scenes", default="", help="comma-separated scene names (default: all)")
    ap.add_argument(
        "--sources",
        default="default,uniform,threshold,grey,not-veg,default+ev,default+ev-loso,learned,"
        "context-loso,context-kit,oracle-10m,oracle-20m",
    )
    ap.add_argument("--protocols", default=",".join(PROTOCOLS))
    ap.add_argument("--time-limit", type=float, default=120.0,
                    help="solver limit per planner (s); at 120 s the search ends on its iterations, so runs repeat")  # fmt: skip
    ap.add_argument("--no-search", action="store_true", help="lift and rank only")
    ap.add_argument("--cache", type=Path, default=ROOT / ".cache" / "real_scenes")
    ap.add_argument("--no-cache", action="store_true", help="recompute every row")
    ap.add_argument("--markdown", action="store_true", help="print the table as markdown")
    ap.add_argument("--json", type=Path, default=None, help="write the rows as JSON here")
    args = ap.parse_args(argv)
    names = scene_names(args.data)
    if not names:
        print(f"no scenes under {args.data}: nothing to do", file=sys.stderr)
        return 2
    wanted = [n for n in args.scenes.split(",") if n] or names
    unknown = sorted(set(wanted) - set(names))
    if unknown:
        print(f"unknown scene(s): {', '.join(unknown)}; have {', '.join(names)}", file=sys.stderr)
        return 2
    sources = [s for s in args.sources.split(",") if s]
    protocols = [p for p in args.protocols.split(",") if p]
    t_all = time.perf_counter()
    scenes = {n: load_scene(args.data / n) for n in names}
    tables = (
        {p: rule_table(list(scenes.values()), p) for p in protocols}
        if "threshold" in sources
        else {}
    )
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="lmpath-real-") as tmp:
        # source by source, so that an interrupted run still has whole columns (rows are cached)
        for source, name, protocol in itertools.product(sources, wanted, protocols):
            scene = scenes[name]
            makers = sources_for(scene, protocol, tables, args.cache)
            if source not in makers:
                print(f"unknown source {source!r}; have {', '.join(makers)}", file=sys.stderr)
                return 2
            row = score_row(scene, protocol, source, makers[source], args, Path(tmp))
            rows.append(row)
            print(
                f"{name} {protocol} {source}: lift {row['lift']:.2f} rank {row['rank']:.3f} "
                f"ratio {_f(row.get('ratio'), '.2f')}",
                file=sys.stderr,
            )
    print(
        f"# real scenes: lift within {LIFT_RADIUS_M:g} m, MapScore rank, min-time / {BASELINE} "
        f"(waypoint mode, p_detect 1, solver {args.time_limit:g} s); {platform.node()} "
        f"{platform.machine()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
        f"{time.perf_counter() - t_all:.0f} s, code {fingerprint('default')}"
    )
    print_table(rows, sources, args.markdown)
    if args.markdown:
        print_pivot(rows, sources)
    if args.json is not None:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
