"""Target evidence on the real scenes (visible protocol): a sweep, then a leave-one-scene-out pick.

The detector (:func:`lmpath.prior.objects.object_evidence`) and its fusion with the default
segmenter's prior (:func:`lmpath.prior.objects.fuse_evidence`) have four settings: ``sharpness``
(2, 3, 4), ``larger`` (0, 0.5), the fusion ``weight`` (0.5, 0.8, 0.95) and its on-context
``floor`` (0.25, 1). Every combination is scored on every scene of ``../shared/data/scenes``
built from ``image.tif`` (lift within 3 m and MapScore rank, as in ``bench/real_scenes.py``).

For each scene the setting is then picked on the *other* scenes only: the one with the best
geometric-mean lift over them (a ratio, so its log is averaged; the arithmetic mean would follow
the one scene with two targets). The held-out scene's figures under that pick are the honest ones;
``bench/real_scenes.py`` scores its ``default+ev-loso`` rows with these picks.

Sharpness above 4 is not in the sweep: it raises the lift further (a sharper map puts more of
its mass on the strongest blobs) while the fused map's rank score falls (at 6: mean lift 9.6,
rank 0.40 in the first sweep, 2026-12-15), so past 4 the gain is concentration, not detection.

Usage::

    nice python bench/target_evidence.py [--data ../shared/data/scenes] [--json OUT.json]
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from lmpath.prior.objects import fuse_evidence, object_evidence
from lmpath.simulation.prior_scores import lift, rank_score
from lmpath.simulation.real_scenes import RealScene, load_scene, scene_names
from lmpath.vocabulary import target_size
from real_scenes import LIFT_RADIUS_M, ROOT, fingerprint, segmenter_prior

SHARPNESS = (2.0, 3.0, 4.0)
LARGER = (0.0, 0.5)
WEIGHT = (0.5, 0.8, 0.95)
FLOOR = (0.25, 1.0)

Setting = tuple[float, float, float, float]  # (sharpness, larger, weight, floor)
SETTINGS: list[Setting] = list(itertools.product(SHARPNESS, LARGER, WEIGHT, FLOOR))


def heat_key() -> str:
    """Hash of the code the default prior *without* evidence depends on (objects.py left out)."""
    src = ROOT / "src" / "lmpath"
    files = [f for f in sorted((src / "prior").rglob("*.py")) if f.name != "objects.py"]
    files += sorted((src / "prior").rglob("*.npz"))
    h = hashlib.sha256()
    for f in [*files, src / "vocabulary.py", src / "labels" / "table.json"]:
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def default_heat(scene: RealScene, protocol: str, cache: Path) -> np.ndarray:
    """The default segmenter's prior of ``scene`` (cached as .npy, keyed by :func:`heat_key`)."""
    path = cache / f"{scene.name}--{protocol}--default-{heat_key()}.npy"
    if path.is_file():
        return np.load(path)
    heat = segmenter_prior(scene, protocol)
    cache.mkdir(parents=True, exist_ok=True)
    np.save(path, heat)
    return heat


def evidence_prior(
    scene: RealScene, protocol: str, setting: Setting, heat: np.ndarray
) -> np.ndarray:
    """The default prior ``heat`` fused with the scene's target evidence under ``setting``."""
    sharpness, larger, weight, floor = setting
    size = target_size(scene.word)
    assert size is not None, scene.word
    img = np.asarray(scene.images[protocol].data)
    ev, _ = object_evidence(img, scene.gsd_m, size, sharpness=sharpness, larger=larger)
    return fuse_evidence(heat, ev, scene.mask, weight, floor)


def _scores(heat: np.ndarray, scene: RealScene) -> tuple[float, float]:
    r = LIFT_RADIUS_M / scene.gsd_m
    return (
        lift(heat, scene.mask, scene.targets_rc, radius_px=r),
        rank_score(heat, scene.mask, scene.targets_rc),
    )


def sweep(scenes: list[RealScene], cache: Path) -> dict[tuple[str, Setting], tuple[float, float]]:
    """(scene, setting) -> (lift, rank) of the fused prior, visible protocol (cached as JSON)."""
    key = fingerprint("default")
    path = cache / f"evidence-sweep-{key}.json"
    done: dict[str, list[float]] = json.loads(path.read_text()) if path.is_file() else {}
    out: dict[tuple[str, Setting], tuple[float, float]] = {}
    for s in scenes:
        heat = None
        img = np.asarray(s.images["visible"].data)
        size = target_size(s.word)
        assert size is not None, s.word
        evs: dict[tuple[float, float], np.ndarray] = {}
        for st in SETTINGS:
            k = f"{s.name}|{st}"
            if k not in done:
                heat = default_heat(s, "visible", cache) if heat is None else heat
                if st[:2] not in evs:
                    evs[st[:2]] = object_evidence(
                        img, s.gsd_m, size, sharpness=st[0], larger=st[1]
                    )[0]
                done[k] = list(_scores(fuse_evidence(heat, evs[st[:2]], s.mask, st[2], st[3]), s))
            out[(s.name, st)] = (done[k][0], done[k][1])
        print(f"{s.name}: swept", file=sys.stderr)
        cache.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(done))
    return out


def pick(table: dict[tuple[str, Setting], tuple[float, float]], held_out: str) -> Setting:
    """The setting with the best geometric-mean lift over every scene but ``held_out``."""
    names = sorted({n for n, _ in table if n != held_out})

    def crit(st: Setting) -> float:
        return float(np.mean([np.log(max(table[(n, st)][0], 1e-6)) for n in names]))

    return max(SETTINGS, key=crit)


def loso_picks(data: Path, cache: Path) -> dict[str, Setting]:
    """Scene -> the setting picked on the other scenes (runs or reads the sweep)."""
    scenes = [load_scene(data / n) for n in scene_names(data)]
    table = sweep(scenes, cache)
    return {s.name: pick(table, s.name) for s in scenes}


def main(argv: list[str] | None = None) -> int:
    """Print the sweep's means and the per-scene leave-one-out figures; returns the exit code."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data" / "scenes")
    ap.add_argument("--cache", type=Path, default=ROOT / ".cache" / "real_scenes")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    names = scene_names(args.data)
    if not names:
        print(f"no scenes under {args.data}: nothing to do", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    scenes = [load_scene(args.data / n) for n in names]
    table = sweep(scenes, args.cache)
    print(f"# target evidence sweep, visible protocol, {len(names)} scenes, code "
          f"{fingerprint('default')}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
          f"{time.perf_counter() - t0:.0f} s")  # fmt: skip
    print("\n| sharpness | larger | weight | floor | mean lift | geo-mean lift | mean rank |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for st in SETTINGS:
        lifts = np.array([table[(n, st)][0] for n in names])
        ranks = np.array([table[(n, st)][1] for n in names])
        print(f"| {st[0]:g} | {st[1]:g} | {st[2]:g} | {st[3]:g} | {lifts.mean():.2f} | "
              f"{np.exp(np.log(np.maximum(lifts, 1e-6)).mean()):.2f} | {ranks.mean():.3f} |")  # fmt: skip
    print("\nleave one scene out (setting picked on the other scenes)")
    print("| scene | sharpness | larger | weight | floor | lift | rank |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    rows: list[dict[str, Any]] = []
    for n in names:
        st = pick(table, n)
        li, ra = table[(n, st)]
        rows.append({"scene": n, "setting": list(st), "lift": li, "rank": ra})
        print(f"| {n} | {st[0]:g} | {st[1]:g} | {st[2]:g} | {st[3]:g} | {li:.2f} | {ra:.2f} |")
    lifts = [r["lift"] for r in rows]
    print(f"| **mean** | | | | | {np.mean(lifts):.2f} | {np.mean([r['rank'] for r in rows]):.2f} |")
    print(f"| median | | | | | {np.median(lifts):.2f} | |")
    if args.json is not None:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
