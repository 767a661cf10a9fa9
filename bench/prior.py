"""Speed of the prior: windows per second of the default segmenter, and SAM 3 encoding reuse.

Run: ``.venv/bin/python bench/prior.py [--image IMAGE.tif] [--workers 2]``

1. ``build_prior`` with the default segmenter over an image (a synthetic 0.5 m scene unless
   ``--image`` is given): windows per second, serial against a process pool, same run.
2. SAM 3 with randomly initialised weights of the real ``Sam3Model`` class on the CPU (a tiny and a
   small configuration; no checkpoint is needed and none is downloaded): one vision encoding per
   window for all labels (what the backend does) against one encoding per label (the baseline).
   Random weights do not change the cost of a forward pass, only what it outputs.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np
from affine import Affine

from lmpath.params import PriorParams
from lmpath.prior import ProcessPoolWindowExecutor, SerialExecutor, as_rgb8, build_prior
from lmpath.raster_io import read_geotiff
from lmpath.types import GeoRaster, Label, LabelSet

LABELS = ("parking lot", "road", "building", "grass")


def synthetic_scene(size: int = 1000, seed: int = 0) -> GeoRaster:
    """A noisy 0.5 m scene with grey blocks, green and roads (for timing only)."""
    rng = np.random.default_rng(seed)
    img = np.empty((size, size, 3), np.float32)
    img[:] = (90, 125, 60)
    for _ in range(60):
        r, c = rng.integers(0, size - 60, 2)
        h, w = rng.integers(15, 60, 2)
        img[r : r + h, c : c + w] = rng.integers(60, 200, 3)
    img[size // 2 - 10 : size // 2 + 10] = (90, 90, 92)
    img[:, size // 3 - 8 : size // 3 + 8] = (90, 90, 92)
    img += rng.normal(0, 8, img.shape)
    data = np.clip(img, 0, 255).astype(np.uint8)
    return GeoRaster(data, Affine(0.5, 0, 500_000, 0, -0.5, 5_000_000), "EPSG:32632")


def bench_windows(image: GeoRaster, workers: int) -> None:
    labels = LabelSet("bench", tuple(Label(x) for x in LABELS), "bench")
    params = PriorParams()
    rows = []
    for name, ex in (
        ("serial", SerialExecutor()),
        (f"process pool x{workers}", ProcessPoolWindowExecutor(workers)),
    ):
        t0 = time.perf_counter()
        prior = build_prior(image, labels, params, executor=ex)
        dt = time.perf_counter() - t0
        rows.append((name, prior.n_windows, dt))
    base = rows[0][1] / rows[0][2]
    print(
        f"default segmenter, {image.width}x{image.height} px, {len(LABELS)} labels, 100 m windows, 75 % overlap"
    )
    print(f"{'executor':20} {'windows':>8} {'seconds':>8} {'win/s':>8} {'vs serial':>9}")
    for name, n, dt in rows:
        print(f"{name:20} {n:8d} {dt:8.2f} {n / dt:8.2f} {n / dt / base:8.2f}x")


def _sam3(kind: str) -> tuple[Any, Any]:
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from tests.prior.tiny_sam3 import random_sam3, tiny_tokenizer

    if kind == "tiny":
        return random_sam3(), tiny_tokenizer()
    # ViT 256 x 6 layers at 336 px, DETR 256 x 2, 50 queries
    model = random_sam3(
        image_size=336, hidden=256, vit_layers=6, heads=4, detr_layers=2, queries=50
    )
    return model, tiny_tokenizer()


def bench_encoding(n_windows: int, repeats: int) -> None:
    from lmpath.prior.sam3_model import Sam3Segmenter

    rng = np.random.default_rng(0)
    wins = [rng.integers(0, 256, (200, 200, 3), dtype=np.uint8) for _ in range(n_windows)]
    print(
        f"\nSAM 3 on CPU, random weights, {n_windows} windows of 200 px, {len(LABELS)} labels, batch 4"
    )
    print(
        f"{'model':6} {'params':>8} {'one/all s':>10} {'one/label s':>12} {'speed-up':>9} {'encodings':>10}"
    )
    for kind in ("tiny", "small"):
        model, tok = _sam3(kind)
        seg = Sam3Segmenter(model, tok, score_threshold=0.0, device="cpu", batch_size=4)
        seg.segment_batch(wins[:1], LABELS)  # warm up, fills the text cache for both variants
        best_all = best_each = float("inf")
        for _ in range(repeats):
            v0 = seg.vision_encodings
            t0 = time.perf_counter()
            seg.segment_batch(wins, LABELS)
            best_all = min(best_all, time.perf_counter() - t0)
            enc_all = seg.vision_encodings - v0
            v0 = seg.vision_encodings
            t0 = time.perf_counter()
            for lab in LABELS:
                seg.segment_batch(wins, [lab])
            best_each = min(best_each, time.perf_counter() - t0)
            enc_each = seg.vision_encodings - v0
        n_params = sum(p.numel() for p in model.parameters())
        print(
            f"{kind:6} {n_params / 1e6:7.1f}M {best_all:10.2f} {best_each:12.2f} {best_each / best_all:8.2f}x {enc_all:4d}/{enc_each:<4d}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--image", type=Path, help="a GeoTIFF to time on (default: synthetic 500 m scene)"
    )
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--sam3-windows", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--skip-sam3", action="store_true")
    args = ap.parse_args()
    image = as_rgb8(read_geotiff(args.image)) if args.image else synthetic_scene()
    bench_windows(image, args.workers)
    if not args.skip_sam3:
        bench_encoding(args.sam3_windows, args.repeats)


if __name__ == "__main__":
    main()
