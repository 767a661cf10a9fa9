"""Where the wilderness demo's prior loses to the oracle: one component at a time (issue 16).

For each seed the scene of ``lmpath demo --scene wilderness`` is planned once the demo's way
(ring x (0.5 image prior + 0.5 map prior), both from ISRID's find-location labels under the
``weights`` rule) and then on priors built from its parts, each written as a GeoTIFF on the
image's 2 m grid and planned with ``--prior`` (same lattice, planner, seed and time limit):

``demo``
    the demo's prior as ``lmpath demo`` builds it (old default);
``map-weights``
    ring x the map prior alone, labels weighted by their share per pixel (the old rule, no imagery);
``map-shares-fence``
    ring x the ``shares`` rule (:mod:`lmpath.subjects.find_context`) over the whole fence (one band);
``map-shares``
    ring x the ``shares`` rule per distance ring (the new default with a map);
``img+map-shares``
    ring x (0.5 image prior / its mean + 0.5 ``shares`` context): what the imagery adds;
``exact-shares``
    ring x the ``shares`` rule on the placement's own feature regions (2 m trail buffers, the
    lake's shore...): what the map's geometry (drawn widths, kernels, the lake as an area) costs;
``oracle``
    the hikers' true density sampled from 20,000 draws (``bench/wilderness.py``).

The ring component needs no plan: the placement rule draws each band with its published share and
conditions it on its area in the scene, so the hikers' ring is the prior's ``rings`` ring; the
bench prints each band's hiker share beside the ring's mass there as the check.

    nice python bench/wilderness_ablation.py --seeds 3 4 5 [--configs ...] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import shapely
import shapely.affinity
from rasterio.features import rasterize

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lmpath.context import map_prior
from lmpath.demo.wilderness import (
    ECO,
    TERRAIN,
    WILDERNESS_ORIGIN,
    make_wilderness,
    write_wilderness,
)
from lmpath.params import Params
from lmpath.pipeline import run_plan
from lmpath.raster_io import write_geotiff
from lmpath.subjects import find_labels, fuse_ring, get_profile, ring_density, ring_grid
from lmpath.subjects.find_context import find_share_context, ring_bands
from lmpath.subjects.isrid import FIND_SHARES
from lmpath.types import GeoRaster
from wilderness import ALTITUDE_M, oracle_prior
from wilderness_bound import breakdown, print_means, print_row

CONFIGS = ("demo", "map-weights", "map-shares-fence", "map-shares", "img+map-shares",
           "exact-shares", "oracle")  # fmt: skip


def _base(seed: int) -> Params:
    return (
        Params().replace("survey", altitude_m=ALTITUDE_M).replace("planner", restarts=3, seed=seed)
    )


def component_priors(wild: Any, files: dict[str, Path], demo: Any, tmp: Path) -> dict[str, Path]:
    """The ablation's prior GeoTIFFs on the demo's grid (module docstring)."""
    grid: GeoRaster = demo.map_prior
    mask = np.asarray(demo.mask, bool)
    if grid.crs != wild.image.crs:
        raise SystemExit(f"the plan's frame {grid.crs} is not the scene's {wild.image.crs}")
    ring = get_profile("hiker").ring(TERRAIN, ECO)
    ipp = wild.ipp_xy
    dist = ring_grid((grid.height, grid.width), grid.transform, (ipp[0], ipp[1]))
    dens = ring_density(dist, ring, "rings")
    labels = find_labels(FIND_SHARES, target="hiker")
    mp = map_prior(str(files["map"]), labels, Params().context, grid=grid, mask=mask)
    from lmpath.context.rules import label_rule

    shares = {}
    for lab in labels.labels:
        rule = label_rule(lab.label)
        if rule is not None:
            shares[rule.label] = lab.weight
    masks = {k: np.asarray(v.data, np.float64) for k, v in mp.per_label.items()}
    shares_ctx = find_share_context(masks, shares, dist, ring, mask)
    fence_ctx = find_share_context(masks, shares, np.zeros_like(dist), ring, mask)
    regions = wild.features.regions()
    ox, oy = WILDERNESS_ORIGIN
    exact = {}
    for feat, geom in regions.items():
        if geom.is_empty:
            continue
        g = shapely.affinity.translate(geom, ox, oy)
        exact[feat] = rasterize([g], out_shape=mask.shape, transform=grid.transform).astype(float)
    exact_ctx = find_share_context(exact, dict(FIND_SHARES), dist, ring, mask)
    img = np.asarray(demo.image_prior.data, np.float64)
    img_rel = img / max(float(img[mask].mean()), 1e-30)
    heats = {
        "map-weights": fuse_ring(dens, np.asarray(mp.heatmap.data), mask),
        "map-shares-fence": fuse_ring(dens, fence_ctx, mask),
        "map-shares": fuse_ring(dens, shares_ctx, mask),
        "img+map-shares": fuse_ring(dens, 0.5 * img_rel + 0.5 * shares_ctx, mask),
        "exact-shares": fuse_ring(dens, exact_ctx, mask),
    }
    out = {k: write_geotiff(tmp / f"{k}.tif", grid.with_data(v)) for k, v in heats.items()}
    bands = ring_bands(np.hypot(*(wild.hikers_xy - ipp).T), ring)
    ring_mass = np.array([(dens * mask)[ring_bands(dist, ring) == b].sum() for b in range(5)])
    ring_mass *= grid.pixel_area
    hik = np.bincount(bands, minlength=6)[:5] / len(bands)
    print(f"     ring check, bands 0-4: hikers {np.round(hik, 3).tolist()} "
          f"ring mass in scene (relative) {np.round(ring_mass / ring_mass.sum(), 3).tolist()}")  # fmt: skip
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[3, 4, 5])
    ap.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=CONFIGS)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    cols = ("n", "cells", "ratio", "win", "ties", "beatable")
    print(f"{'seed':>4} {'config':<17} " + " ".join(f"{c[:9]:>9}" for c in cols) + "     s")
    rows = []
    for seed in a.seeds:
        wild = make_wilderness(seed)
        hikers = wild.frame.to_wgs84(wild.hikers_xy)
        ipp_ll = wild.frame.to_wgs84(wild.ipp_xy.reshape(1, 2))
        with tempfile.TemporaryDirectory() as tmpd:
            tmp = Path(tmpd)
            files = write_wilderness(wild, tmp / "scene")
            t0 = time.perf_counter()
            demo_params = (
                _base(seed)
                .replace("prior", fusion="weighted")
                .replace("subject", name="hiker", terrain=TERRAIN, eco=ECO, ipp=wild.ipp_latlon)
                .replace("subject", context_rule="weights")
            )
            demo = run_plan(
                files["plan"],
                "lost hiker",
                demo_params,
                imagery=str(files["image"]),
                context=str(files["map"]),
            )
            outcomes: dict[str, Any] = {"demo": (demo, time.perf_counter() - t0)}
            priors = component_priors(wild, files, demo, tmp)
            for name in a.configs:
                t0 = time.perf_counter()
                if name == "demo":
                    outcome, sec = outcomes["demo"]
                else:
                    tif = (
                        oracle_prior(wild, tmp / "oracle.tif") if name == "oracle" else priors[name]
                    )
                    outcome = run_plan(files["plan"], "person", _base(seed), prior=tif)
                    sec = time.perf_counter() - t0
                r = breakdown(outcome, hikers, ipp_ll)
                r.update(seed=seed, config=name, seconds=sec)
                rows.append(r)
                print_row(r, cols, 17)
    print_means(rows, a.configs, cols, 17)
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
