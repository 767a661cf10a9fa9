"""How hard is the demo town for a colour/texture segmenter? A nearest-centroid probe per layout.

Usage: ``python bench/demo_separability.py [--train-seed 0] [--test-seed 1]``

Per layout, class centroids are fitted on one town's pixels and tested on another seed's town:
on RGB alone, and on RGB plus the 5x5 local mean and standard deviation of each band (all features
standardised). Baseline, in the same run: always answering the most common class. A probe far above
the baseline but well short of 100 % is what the demo wants: the classes can be told apart from the
pixels, but not by one colour threshold.
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy import ndimage

from lmpath.demo import Town, make_town
from lmpath.demo.layouts import LAYOUTS
from lmpath.vocabulary import SurfaceClass

CLASSES = [c for c in SurfaceClass if c != SurfaceClass.BACKGROUND]


def features(town: Town, texture: bool) -> np.ndarray:
    """(H * W, k) per-pixel features."""
    img = town.image.data.astype(np.float32)
    cols = [img[..., c] for c in range(3)]
    if texture:
        for c in range(3):
            m = ndimage.uniform_filter(img[..., c], 5)
            m2 = ndimage.uniform_filter(img[..., c] ** 2, 5)
            cols += [m, np.sqrt(np.maximum(m2 - m * m, 0.0))]
    return np.stack(cols, -1).reshape(-1, len(cols))


def probe(train: Town, test: Town, texture: bool) -> tuple[float, dict[str, float]]:
    """Overall accuracy and per-class recall of nearest-centroid classification."""
    x, y = features(train, texture), train.classes.data.ravel()
    xt, yt = features(test, texture), test.classes.data.ravel()
    present = [c for c in CLASSES if (y == c).any()]
    mu = np.stack([x[y == c].mean(0) for c in present])
    sd = x.std(0) + 1e-6
    d = np.stack([(((xt - m) / sd) ** 2).sum(1) for m in mu], axis=1)
    pred = np.asarray(present)[d.argmin(1)]
    recall = {
        c.name.lower(): float((pred[yt == c] == c).mean()) for c in present if (yt == c).any()
    }
    return float((pred == yt).mean()), recall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--train-seed", type=int, default=0)
    ap.add_argument("--test-seed", type=int, default=1)
    args = ap.parse_args()
    names = [c.name.lower() for c in CLASSES]
    print(f"nearest-centroid probe, fit on seed {args.train_seed}, tested on seed {args.test_seed}")
    print(
        "| layout | majority (baseline) | RGB | RGB + 5x5 texture | RGB recall: "
        + " / ".join(names)
        + " |"
    )
    print("|---|---|---|---|---|")
    for layout in LAYOUTS.names():
        train = make_town(args.train_seed, layout=layout)
        test = make_town(args.test_seed, layout=layout)
        counts = np.bincount(test.classes.data.ravel(), minlength=8)
        majority = counts.max() / counts.sum()
        acc_rgb, rec = probe(train, test, texture=False)
        acc_tex, _ = probe(train, test, texture=True)
        recall = " / ".join(f"{rec.get(n, float('nan')):.2f}" for n in names)
        print(f"| {layout} | {majority:.2f} | {acc_rgb:.2f} | {acc_tex:.2f} | {recall} |")


if __name__ == "__main__":
    main()
