"""Fit the context prior (``--segmenter context``) on lmpath's own synthetic towns, reproducibly.

The real scenes are research-use only, so no model fitted on them can ship; the demo towns
(:func:`lmpath.demo.scene.make_town`, cars placed by the fixed rule of :mod:`lmpath.demo.cars`)
are this package's (MIT). Each town is rendered twice from the same random numbers: with its cars
(``visible``) and without them (``context``, ``make_town(..., context_image=True)``: no
inpainting, the exact ground). The fit is version 1's (:func:`lmpath.prior.context_train.fit`:
17 colour-context features on ~1 m cells, labels "a car within ``radius_m``", every (town, image)
one unit of equal weight, positives and negatives half each) on both images of every training
town, so the model cannot key on whether the cars are in the image.

Towns, fixed before the first scoring run (300 m x 300 m each; GSD inside ``make_town``'s range,
which starts at 0.1 m, the real scenes run 2.6-27 cm):

* **training** (18): layouts grid, suburb, industrial x seeds 100-105, GSD 0.1 / 0.2 / 0.3 m by
  seed (seed 100 and 103 at 0.1 m, 101 and 104 at 0.2 m, 102 and 105 at 0.3 m);
* **validation** (6, for every choice): the three layouts x seeds 200 (GSD 0.15 m) and 201
  (0.25 m);
* **held-out towns for search** (never fitted on, never chosen by): the standard towns of
  ``bench/search_effectiveness.py`` (grid 0, 1, 2, suburb 0, industrial 0; 600 x 400 m, 0.5 m).

Choice rule (towns only, fixed before any run): (radius, L2) in {3, 5, 8} m x {1, 10, 100}
with the best mean rank score (MapScore, at the cars' cells) over the 12 validation units
(6 towns x 2 images), ties to the larger L2; then the power in {1, 2, 3, 4} with the best
geometric-mean lift within 3 m over the same units among the powers whose mean placebo over the
6 validation towns' context images (``bench/train_context.py``'s ``placebo``, the real scenes'
check) is <= 1.15; power 1 if none is.

Candidates on the real scenes (at most two, both declared here before any real-scene run):
``1`` the model of the rule above; ``2`` the same fit at power 1 if candidate 1's power is above
1, else the same rule over version 3's features. Sources ``context-towns`` and
``context-towns2`` of ``bench/real_scenes.py``. The towns are generated into ``--cache`` (not
the repository), keyed by a hash of ``lmpath.demo``; the same code gives the same model, bit for
bit.

Usage::

    nice python bench/context_towns.py --select                  # the validation table, the choice
    nice python bench/context_towns.py --out MODEL.npz [--candidate 2]
    nice python bench/context_towns.py --placebo [--candidate 2]  # on the ten real scenes
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import sys
import time
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from lmpath.demo.render import CAR_LENGTH_M
from lmpath.demo.scene import make_town
from lmpath.prior.context_model import ContextModel
from lmpath.prior.context_train import SceneCells, cell_scores, fit, image_cells

ROOT = Path(__file__).resolve().parents[1]
CACHE = ROOT / ".cache" / "context-towns"
LAYOUTS = ("grid", "suburb", "industrial")
SIZE_M = (300.0, 300.0)
TRAIN = tuple(
    (lay, seed, (0.1, 0.2, 0.3)[(seed - 100) % 3]) for lay in LAYOUTS for seed in range(100, 106)
)
VALID = tuple((lay, seed, g) for lay in LAYOUTS for seed, g in ((200, 0.15), (201, 0.25)))
RADII = (3.0, 5.0, 8.0)
L2S = (1.0, 10.0, 100.0)
POWERS = (1.0, 2.0, 3.0, 4.0)
PLACEBO_MAX = 1.15
LIFT_M = 3.0
#: Most cells of each class per training unit (seeded subsample; the fit weighs classes anyway).
CAP = 4000
IMAGES = ("context", "visible")

Town = tuple[str, int, float]


def demo_key() -> str:
    """Hash of ``lmpath.demo``, this file and the fit's code (a cached town or model is reused
    only while they are unchanged)."""
    h = hashlib.sha256()
    src = ROOT / "src" / "lmpath"
    files = sorted((src / "demo").glob("*.py"))
    files += [src / "prior" / "context_model.py", src / "prior" / "context_train.py"]
    for f in files:
        h.update(f.read_bytes())
    return h.hexdigest()[:12]


def town_scene(town: Town, cache: Path = CACHE) -> SimpleNamespace:
    """A town as the real scenes look to the fit and the placebo (both images, car pixels)."""
    layout, seed, gsd = town
    path = cache / f"{layout}-{seed}-{gsd:g}-{demo_key()}.npz"
    if not path.is_file():
        t = make_town(seed, layout=layout, size_m=SIZE_M, gsd_m=gsd, context_image=True)
        assert t.context_image is not None
        rc = np.column_stack(t.image.xy_to_rowcol(t.cars_xy))
        cache.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.npz")
        np.savez_compressed(tmp, context=t.context_image.data, visible=t.image.data, targets=rc)
        tmp.replace(path)
    with np.load(path) as z:
        ctx, vis, rc = z["context"], z["visible"], z["targets"].astype(np.int64)
    return SimpleNamespace(
        name=f"{layout}:{seed}@{gsd:g}",
        gsd_m=gsd,
        images={"context": SimpleNamespace(data=ctx), "visible": SimpleNamespace(data=vis)},
        mask=np.ones(ctx.shape[:2], bool),
        targets_rc=rc,
        target_length_m=CAR_LENGTH_M,
    )


def units(towns: tuple[Town, ...], version: int, cache: Path) -> list[SceneCells]:
    """One :class:`SceneCells` per (town, image), every cell in ``x``/``d`` (fit_* unused)."""
    out = []
    for t in towns:
        s = town_scene(t, cache)
        for image in IMAGES:
            x, d, at = image_cells(s.images[image].data, s.gsd_m, s.mask, s.targets_rc, version)
            out.append(SceneCells(f"{s.name}/{image}", x, d, at, x[:0], d[:0]))
    return out


def _subsample(u: SceneCells, radius_m: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    pos, neg = np.nonzero(u.d <= radius_m)[0], np.nonzero(u.d > radius_m)[0]
    sel = np.sort(np.concatenate([rng.permutation(pos)[:CAP], rng.permutation(neg)[:CAP]]))
    return u.x[sel], (u.d[sel] <= radius_m).astype(np.float64)


def fit_towns(
    train: list[SceneCells], radius_m: float, l2: float, power: float, version: int
) -> ContextModel:
    """The model fitted on the training units (each unit's subsample seeded by its index)."""
    mean, scale, coef, b = fit([_subsample(u, radius_m, i) for i, u in enumerate(train)], l2)
    names = tuple(dict.fromkeys(u.name.rsplit("/", 1)[0] for u in train))
    return ContextModel(mean, scale, coef, b, power, radius_m, names, version=version, l2=l2)


def _p(model: ContextModel, x: np.ndarray) -> np.ndarray:
    return model.probability(x.T.astype(np.float32)[:, :, None])[:, 0].astype(np.float64)


def town_placebos(model: ContextModel, towns: tuple[Town, ...], cache: Path) -> dict[float, float]:
    """Power -> mean placebo (``bench/train_context.py``) over the towns' context images.

    The map at power 1 is made once per image (memoised on its bytes) and raised to each power,
    the same numbers :meth:`ContextModel.probability` gives at that power up to float32 rounding.
    """
    sys.path.insert(0, str(ROOT / "bench"))
    from lmpath.prior.context_model import context_map
    from train_context import placebo

    out: dict[float, list[float]] = {q: [] for q in POWERS}
    flat = replace(model, power=1.0)
    memo: dict[tuple[float, bytes], np.ndarray] = {}

    def p1(im: np.ndarray, gsd: float) -> np.ndarray:
        key = (gsd, hashlib.sha256(im.tobytes()).digest())
        if key not in memo:
            memo[key] = context_map(im, gsd, flat).astype(np.float64)
        return memo[key]

    for t in towns:
        s = town_scene(t, cache)
        for q in POWERS:
            out[q].append(placebo(s, lambda im, q=q, g=s.gsd_m: p1(im, g) ** q))  # type: ignore[arg-type]
        memo.clear()
    return {q: float(np.mean(v)) for q, v in out.items()}


def select(version: int = 1, cache: Path = CACHE, verbose: bool = True) -> dict[str, Any]:
    """Apply the choice rule (module docstring); returns the choice and its table."""
    train, valid = units(TRAIN, version, cache), units(VALID, version, cache)
    table: dict[tuple[float, float], tuple[float, dict[float, float]]] = {}
    for radius, l2 in itertools.product(RADII, L2S):
        model = fit_towns(train, radius, l2, 1.0, version)
        ps = [_p(model, u.x) for u in valid]
        rank = float(np.mean([cell_scores(p, u)[1] for p, u in zip(ps, valid, strict=True)]))
        lifts = {
            q: float(
                np.exp(
                    np.mean(
                        [np.log(cell_scores(p**q, u)[0]) for p, u in zip(ps, valid, strict=True)]
                    )
                )
            )
            for q in POWERS
        }
        table[(radius, l2)] = (rank, lifts)
        if verbose:
            lift_s = " | ".join(f"{lifts[q]:.2f}" for q in POWERS)
            print(f"| {radius:g} | {l2:g} | {rank:.3f} | {lift_s} |", flush=True)
    radius, l2 = max(table, key=lambda k: (table[k][0], k[1]))
    best = fit_towns(train, radius, l2, 1.0, version)
    placebos = town_placebos(best, VALID, cache)
    ok = [q for q in POWERS if placebos[q] <= PLACEBO_MAX]
    power = max(ok, key=lambda q: (table[(radius, l2)][1][q], -q)) if ok else 1.0
    return {
        "radius_m": radius, "l2": l2, "power": power, "table": table, "placebo": placebos,
    }  # fmt: skip


def _choice_path(version: int, cache: Path) -> Path:
    return cache / f"choice-v{version}-{demo_key()}.json"


def save_choice(pick: dict[str, Any], version: int, cache: Path = CACHE) -> Path:
    """Write :func:`select`'s radius, L2, power and placebos as JSON under ``cache``."""
    keep = {k: pick[k] for k in ("radius_m", "l2", "power")}
    keep["placebo"] = {str(q): v for q, v in pick["placebo"].items()}
    cache.mkdir(parents=True, exist_ok=True)
    path = _choice_path(version, cache)
    path.write_text(json.dumps(keep, indent=1))
    return path


def choice(version: int, cache: Path = CACHE) -> dict[str, Any]:
    """:func:`select`'s choice for ``version``, made once per code key (see :func:`save_choice`)."""
    path = _choice_path(version, cache)
    if not path.is_file():
        save_choice(select(version, cache, verbose=False), version, cache)
    return dict(json.loads(path.read_text()))


def candidate(n: int, cache: Path = CACHE) -> ContextModel:
    """Candidate ``n`` (1 or 2) of the module docstring, fitted on the training towns."""
    first = choice(1, cache)
    if n == 2 and first["power"] > 1.0:
        version, power = 1, 1.0
        pick = first
    else:
        pick = first if n == 1 else choice(3, cache)
        version, power = (1 if n == 1 else 3), pick["power"]
    train = units(TRAIN, version, cache)
    return fit_towns(train, pick["radius_m"], pick["l2"], power, version)


def candidate_path(n: int, cache: Path = CACHE) -> Path:
    """The file of candidate ``n`` under ``cache`` (fitted once per code key)."""
    path = cache / f"context-towns{'' if n == 1 else n}-{demo_key()}.npz"
    if not path.is_file():
        candidate(n, cache).save(path)
    return path


def main(argv: list[str] | None = None) -> int:
    """``--select``, ``--out`` or ``--placebo`` (module docstring)."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--cache", type=Path, default=CACHE, help="the towns and models (not the repo)")
    ap.add_argument("--select", action="store_true", help="print the validation table and choice")
    ap.add_argument("--version", type=int, choices=(1, 3), default=1, help="features of --select")
    ap.add_argument("--candidate", type=int, choices=(1, 2), default=1)
    ap.add_argument("--out", type=Path, default=None, help="write the candidate's model here")
    ap.add_argument("--placebo", action="store_true", help="the candidate's real-scene placebo")
    ap.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data" / "scenes")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    if args.select:
        print(
            "| radius m | L2 | valid rank | lift p1 | p2 | p3 | p4 |\n|---:|---:|---:|---:|---:|---:|---:|"
        )
        pick = select(args.version, args.cache)
        pl = ", ".join(f"power {q:g}: {v:.3f}" for q, v in pick["placebo"].items())
        print(f"validation-town placebo of radius {pick['radius_m']:g}, L2 {pick['l2']:g}: {pl}")
        print(f"choice: radius {pick['radius_m']:g} m, L2 {pick['l2']:g}, power {pick['power']:g}")
        print(f"wrote {save_choice(pick, args.version, args.cache)}")
    if args.out is not None:
        model = candidate(args.candidate, args.cache)
        model.save(args.out)
        print(
            f"wrote {args.out}: candidate {args.candidate}, version {model.version}, radius "
            f"{model.radius_m:g} m, L2 {model.l2:g}, power {model.power:g}, {len(model.trained_on)} towns"
        )
    if args.placebo:
        sys.path.insert(0, str(ROOT / "bench"))
        from lmpath.prior.context_model import read_context_model
        from lmpath.simulation.real_scenes import load_scene, scene_names
        from train_context import placebo

        model = read_context_model(candidate_path(args.candidate, args.cache))
        print("| scene | placebo | at power 1 |\n|---|---:|---:|")
        rows = []
        for n in scene_names(args.data):
            s = load_scene(args.data / n)
            rows.append((placebo(s, model), placebo(s, replace(model, power=1.0))))
            print(f"| {n} | {rows[-1][0]:.2f} | {rows[-1][1]:.2f} |", flush=True)
        m = np.mean(rows, axis=0)
        print(f"| **mean, all {len(rows)}** | {m[0]:.3f} | {m[1]:.3f} |")
    print(f"{time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
