"""Train the learned context prior (``--segmenter context``) on the real scenes, reproducibly.

Training data: ``image_context.tif`` of the scenes under ``../shared/data/scenes`` (every target
erased), never ``image.tif``; the fit is :func:`lmpath.prior.context_train.train` (a scene- and
class-balanced logistic regression on ~1 m cells labelled "a target within 5 m", its sharpening
power picked on the same training scenes), written as a plain ``.npz``.

Leave one scene out: ``--loso DIR`` writes ``DIR/context-minus-SCENE.npz`` for every scene (a
model that never saw SCENE) and prints each held-out scene's lift, rank score and erased-spot
ratio on the whole image; ``bench/real_scenes.py`` scores the same fold models end to end
(source ``context-loso``). Licences: the scenes are for research use (SDD non-commercial and
share-alike, Minsk share-alike, DOTA and VEDAI without a stated licence), so the model trained on
them is not shipped in the package; this script makes it.

Usage::

    nice python bench/train_context.py --out context.npz [--scenes a,b] [--exclude c]
    nice python bench/train_context.py --loso .cache/context-models [--score-on visible]
    nice python bench/train_context.py --version 2 --out context.npz   # opt-in nested training
    nice python bench/train_context.py --version 3 --loso .cache/context-models  # + geometry
    nice python bench/train_context.py --scenes kit_munich_mos179,kit_munich_munichstreet02_mos90 \
        --images context,visible --out context_car.npz   # the packaged-model candidate
    nice python bench/train_context.py --kit DIR --images context,visible [--score-on visible]

``--images context,visible`` fits on both images of every training scene (``image_context.tif``
and ``image.tif``, same labels, each image weighted as a scene), so the model cannot key on
whether the targets are in the image; ``--kit DIR`` scores such KIT-only models like ``--loso``.

``--version 2`` (:func:`lmpath.prior.context_train.train_nested`) picks the L2 penalty and the
power by inner leave-one-scene-out folds on the training scenes; it scores better held out but
moves the prior more at placebo fills, so version 1 stays the default (``bench/RESULTS.md``).
``bench/hedge_context.py`` measures a hedge of these fold models with the trivial priors.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import spsolve
from scipy.spatial import cKDTree

from lmpath.prior.context_model import ContextModel, context_map, read_context_model
from lmpath.prior.context_train import (
    CAP,
    IMAGES,
    L2,
    L2_GRID,
    POWERS,
    POWERS_V2,
    RADIUS_M,
    prepare,
    scene_cells,
    train,
    train_cells,
    train_nested,
)
from lmpath.simulation.prior_scores import lift, rank_score
from lmpath.simulation.real_scenes import RealScene, load_scene, scene_names

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "scenes"
#: The two CC-BY 3.0 KIT crops, the only scenes a shipped model may be fitted on.
KIT_SCENES = ("kit_munich_mos179", "kit_munich_munichstreet02_mos90")


def model_key(radius_m: float = RADIUS_M, l2: float = L2, version: int = 1) -> str:
    """Hash of the code and settings a fold model depends on (for caching)."""
    h = hashlib.sha256(f"{radius_m}/{l2}/{POWERS}/{L2_GRID}/{POWERS_V2}/{CAP}/{version}".encode())
    prior = ROOT / "src" / "lmpath" / "prior"
    for f in (prior / "context_model.py", prior / "context_train.py", Path(__file__)):
        h.update(f.read_bytes())
    return h.hexdigest()[:12]


def harmonic_fill(img: np.ndarray, hole: np.ndarray) -> np.ndarray:
    """``img`` with the ``hole`` pixels replaced by the harmonic (Laplace) fill of their border."""
    out = img.astype(np.float64).copy()
    idx = -np.ones(hole.shape, np.int64)
    rr, cc = np.nonzero(hole)
    idx[rr, cc] = np.arange(len(rr))
    n = len(rr)
    rows, cols, vals = [np.arange(n)], [np.arange(n)], [np.full(n, 4.0)]
    rhs = np.zeros((n, img.shape[2]))
    for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        r2 = np.clip(rr + dr, 0, hole.shape[0] - 1)
        c2 = np.clip(cc + dc, 0, hole.shape[1] - 1)
        inner = hole[r2, c2]
        rows.append(np.arange(n)[inner])
        cols.append(idx[r2[inner], c2[inner]])
        vals.append(np.full(int(inner.sum()), -1.0))
        rhs[~inner] += out[r2[~inner], c2[~inner]]
    a = sparse.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), (n, n)
    )
    sol = spsolve(a.tocsc(), rhs)
    out[rr, cc] = np.asarray(sol).reshape(n, -1)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def placebo(
    scene: RealScene,
    model: ContextModel | Callable[[np.ndarray], np.ndarray],
    n_spots: int = 40,
    seed: int = 0,
) -> float:
    """Leakage check: the erased-spot ratio at *placebo* spots, filled over their unfilled ratio.

    Up to ``n_spots`` discs of the scene's erasure size are drawn at random in the fence, at
    least 8 m from every target, and filled harmonically from their border (no grain: smoother
    than the scenes' own fill, so a stricter test), a few at a time so that one round fills at
    most 2 % of the fence (the scenes erase 0.5-10 %, the marina 33 %). A model that keys on the
    fill's smoothness puts more prior on them once filled, so the ratio (mean over rounds) rises
    above 1; a context model stays near 1. ``model`` may also be any function of the RGB
    image giving the (H, W) prior (a hedge of the context prior with a pixel mask).
    """
    sys.path.insert(0, str(ROOT / "bench"))
    from lmpath.simulation.prior_scores import _discs
    from real_scenes import spot_ratio

    rng = np.random.default_rng(seed)
    img = np.asarray(scene.images["context"].data)
    r = (0.5 * 1.25 * scene.target_length_m + 0.5) / scene.gsd_m
    tree = cKDTree(scene.targets_rc)
    inside = np.argwhere(scene.mask)
    picks: list[np.ndarray] = []
    for rc in inside[rng.permutation(len(inside))[: 20 * n_spots]]:
        if tree.query(rc)[0] * scene.gsd_m >= 8.0 and all(
            np.hypot(*(rc - q)) > 2 * r + 2.0 / scene.gsd_m for q in picks
        ):
            picks.append(rc)
        if len(picks) == n_spots:
            break
    per_round = max(1, int(0.02 * scene.mask.sum() / (np.pi * r * r)))
    prior = model if callable(model) else (lambda im: context_map(im, scene.gsd_m, model))
    base = prior(img) * scene.mask
    ratios = []
    for i in range(0, len(picks), per_round):
        fake = SimpleNamespace(
            mask=scene.mask, targets_rc=np.array(picks[i : i + per_round]),
            target_length_m=scene.target_length_m, gsd_m=scene.gsd_m,
        )  # fmt: skip
        filled = harmonic_fill(img, _discs(scene.mask.shape, fake.targets_rc, r))
        after = prior(filled) * scene.mask
        ratios.append(spot_ratio(after, fake) / spot_ratio(base, fake))  # type: ignore[arg-type]
        if len(ratios) == 10:
            break
    return float(np.mean(ratios))


def loso_models(data: Path, out: Path, version: int = 1) -> dict[str, Path]:
    """Scene -> the path of a model fitted on every *other* scene (made once, cached by key).

    ``version`` 1 is :func:`train` (the default), 2 :func:`train_nested` (penalty and power by
    inner folds on the nine training scenes), 3 :func:`train` with the geometry features.
    """
    names = scene_names(data)
    key = model_key(version=version)
    tag = "" if version == 1 else f"v{version}-"
    paths = {n: out / f"context-{tag}minus-{n}-{key}.npz" for n in names}
    if all(p.is_file() for p in paths.values()):
        return paths
    scenes = {n: load_scene(data / n) for n in names}
    cells = {n: prepare(s) for n, s in scenes.items()} if version == 2 else {}
    plain = {n: scene_cells(s, version=version) for n, s in scenes.items()} if version != 2 else {}
    out.mkdir(parents=True, exist_ok=True)
    for n, p in paths.items():
        if p.is_file():
            continue
        if version == 2:
            train_nested([c for m, c in cells.items() if m != n]).save(p)
        else:  # the same fit as train(), the features made once for all folds
            keep = tuple(m for m in names if m != n)
            train_cells([plain[m] for m in keep], keep, version=version).save(p)
    return paths


def without(
    data: Path,
    names: tuple[str, ...],
    held_out: str,
    out: Path,
    images: tuple[str, ...] = IMAGES,
) -> Path:
    """A model fitted on ``names`` minus ``held_out`` (cached by key), on ``images`` of each."""
    keep = [n for n in names if n != held_out]
    tag = "" if images == IMAGES else f"{'+'.join(images)}-"
    path = out / f"context-{tag}{'+'.join(keep)}-{model_key()}.npz"
    if not path.is_file():
        out.mkdir(parents=True, exist_ok=True)
        train([load_scene(data / n) for n in keep], images=images).save(path)
    return path


def kit_models(data: Path, out: Path, images: tuple[str, ...] = IMAGES) -> dict[str, Path]:
    """Scene -> a model fitted on the two KIT crops only (on a KIT scene: the other crop)."""
    return {n: without(data, KIT_SCENES, n, out, images) for n in scene_names(data)}


def main(argv: list[str] | None = None) -> int:
    """Train one model (``--out``) or every leave-one-out fold (``--loso``)."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--data", type=Path, default=DATA)
    ap.add_argument("--scenes", default="", help="train on these scenes (default: all)")
    ap.add_argument("--exclude", default="", help="leave these scenes out")
    ap.add_argument("--out", type=Path, default=None, help="write the model here (.npz)")
    ap.add_argument("--loso", type=Path, default=None, help="write and score every fold here")
    ap.add_argument(
        "--kit",
        type=Path,
        default=None,
        help="like --loso, but every fold model is fitted on the KIT crops only (on a KIT "
        "scene, the other crop), with --images",
    )
    ap.add_argument(
        "--images",
        default=",".join(IMAGES),
        help="images of each training scene for --out / --kit, comma-separated: context "
        "(image_context.tif), visible (image.tif), filled (image_context.tif with as many extra "
        "spots inpainted, context_train.filled_copy); version 1 only",
    )
    ap.add_argument(
        "--score-on",
        choices=("context", "visible"),
        default="context",
        help="score the folds on image_context.tif (with the placebo) or on image.tif",
    )
    ap.add_argument(
        "--version",
        type=int,
        default=1,
        choices=(1, 2, 3),
        help="training: 1 (default), 2 (penalty and power by inner folds; opt-in) or 3 "
        "(version 1's fit with the geometry features; opt-in)",
    )
    args = ap.parse_args(argv)
    names = scene_names(args.data)
    if not names:
        print(f"no scenes under {args.data}", file=sys.stderr)
        return 2
    images = tuple(i for i in args.images.split(",") if i)
    if (
        not images
        or set(images) - {"context", "visible", "filled"}
        or len(set(images)) != len(images)
    ):
        print(f"--images: context, visible, filled; got {args.images!r}", file=sys.stderr)
        return 2
    if images != IMAGES and args.version != 1:
        print("--images needs --version 1", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    if args.loso is not None or args.kit is not None:
        if args.kit is not None:
            paths = kit_models(args.data, args.kit, images)
        else:
            paths = loso_models(args.data, args.loso, args.version)
        print(
            "| held-out scene | lift | rank | spot | placebo | placebo at power 1 | power | l2 |\n"
            "|---|---:|---:|---:|---:|---:|---:|---:|"
        )
        rows = []
        for n, p in paths.items():
            s = load_scene(args.data / n)
            image = np.asarray(s.images[args.score_on].data)
            heat = context_map(image, s.gsd_m, read_context_model(p))
            heat = heat * s.mask
            sys.path.insert(0, str(ROOT / "bench"))
            from real_scenes import spot_ratio

            model = read_context_model(p)
            r = (
                lift(heat, s.mask, s.targets_rc, radius_px=3.0 / s.gsd_m),
                rank_score(heat, s.mask, s.targets_rc),
                spot_ratio(heat, s),
                placebo(s, model) if args.score_on == "context" else float("nan"),
                placebo(s, replace(model, power=1.0)) if args.score_on == "context" else np.nan,
            )
            rows.append(r)
            print(
                f"| {n} | {r[0]:.2f} | {r[1]:.3f} | {r[2]:.2f} | {r[3]:.2f} | {r[4]:.2f} "
                f"| {model.power:g} | {model.l2:g} |"
            )
        m = np.mean(rows, axis=0)
        print(f"| **mean** | {m[0]:.2f} | {m[1]:.3f} | {m[2]:.2f} | {m[3]:.2f} | {m[4]:.2f} | | |")
    if args.out is not None:
        keep = [n for n in args.scenes.split(",") if n] or names
        drop = set(n for n in args.exclude.split(",") if n)
        unknown = sorted((set(keep) | drop) - set(names))
        if unknown:
            print(f"unknown scene(s): {', '.join(unknown)}", file=sys.stderr)
            return 2
        scenes = [load_scene(args.data / n) for n in keep if n not in drop]
        model = (
            train_nested(scenes)
            if args.version == 2
            else train(scenes, images=images, version=args.version)
        )
        model.save(args.out)
        print(f"wrote {args.out}: trained on {', '.join(model.trained_on)}")
    print(f"{time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
