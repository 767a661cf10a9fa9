"""Dark (deep, harbour) water for the default segmenter: a rule measured, not adopted (issue 12).

The default segmenter's water is blue-dominant, smooth and *not dark* (HSV value > ~0.2). The
marina of ``dota_p0706`` is dark teal to dark neutral (value 0.19-0.22, b - r 0.06 to -0.03), so
``lmpath prior .../dota_p0706/image.tif --target boat`` finds no water and falls back to a uniform
prior. This script holds the rule written down before any held-out run (constants fixed), applied
to :mod:`lmpath.prior.default` by a patch (:func:`patched`), and measures it:

* ``--dota``: the diagnosis (each factor, old and new, over the water and over the dark pixels
  more than 2 m off it: cast shadows, cars, the erased boats' fill), the share of the boats on the detected water, and the lift / rank of the water mask grown by a band of
  0-20 m (a bound for a "berth" label: boats moor at the water's edge, not on open water);
* ``--synthetic``: a 100 m window at 0.1 and 0.5 m per pixel with a dark teal basin and an
  8 m cast-shadow strip beside a roof (what the default's unit tests would assert if adopted);
* ``--real-scenes ARGS...``: ``bench/real_scenes.py`` with the rule. Its cache is keyed by the
  files of ``lmpath.prior``, which the patch leaves as they are: without ``--cache DIR`` (a folder
  of its own) every row is recomputed (``--no-cache``);
* ``--segmentation ARGS...``: ``bench/segmentation.py`` with the rule (real crops, ``--demo``).

Run the same scripts without this one for the figures before the rule. ``--smooth-m M`` first
(before the mode) runs the post-hoc variant :data:`SMOOTH_M`.

The rule (``deep``): dark but not black, darker than asphalt, smooth, dull, not warm and not
canopy (green without blue); kept where a disk of ``RADIUS_M`` fits (wider than a building's cast
shadow strip); water = max(the default's water, deep); cast shadow (BACKGROUND) also x (1 - water).

Usage::

    nice python bench/deep_water.py --dota
    nice python bench/deep_water.py --synthetic
    nice python bench/deep_water.py --real-scenes --sources default,uniform --cache /tmp/dw
    nice python bench/deep_water.py --segmentation --demo --seeds 0 1
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from scipy import ndimage as ndi

import lmpath.prior.default as default
from lmpath.prior.features import Features, compute_features, px, sigmoid
from lmpath.prior.regions import ScipyOps
from lmpath.vocabulary import SurfaceClass

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT.parent / "shared" / "data" / "scenes"
#: Dark water must hold a disk of this radius (a 12 m wide body); a building's cast shadow strip
#: (a 10 m building under a 45-60 degree sun: 6-10 m) does not.
RADIUS_M = 6.0
#: Post-hoc variant (``--smooth-m M``, found by ``--synthetic``, not part of the registered rule):
#: average ``deep`` over M metres before the 0.5 cut, so that pixel noise on dark water (a few
#: DN are large in chromatic terms) does not punch pinholes that the 6 m opening then spreads.
SMOOTH_M = 0.0


def deep_factors(f: Features, smooth: np.ndarray) -> dict[str, np.ndarray]:
    """The rule's factors before the opening, by name (their product is ``deep``)."""
    return {
        "not black": sigmoid(f.value, 0.08, 0.02),
        "darker than asphalt": sigmoid(f.value, 0.25, -0.02),
        "smooth": smooth,
        "dull": sigmoid(f.saturation, 0.3, -0.05),
        "not warm": sigmoid(f.blue, -0.05, 0.01),
        "not canopy": 1 - sigmoid(f.exg, 0.06, 0.015) * sigmoid(f.blue, 0.0, -0.01),
    }


def deep_water(f: Features, smooth: np.ndarray, gsd_m: float, ops: ScipyOps) -> np.ndarray:
    """Soft membership of dark water, kept where a disk of ``RADIUS_M`` fits in it."""
    deep = np.prod(np.stack(list(deep_factors(f, smooth).values())), axis=0)
    if SMOOTH_M > 0:
        deep = ndi.uniform_filter(deep, size=px(SMOOTH_M, gsd_m), mode="reflect")
    return np.asarray(deep * ops.opening(deep > 0.5, RADIUS_M / gsd_m), dtype=np.float32)


def colour_scores(f: Features, gsd_m: float, ops: ScipyOps) -> dict[SurfaceClass, np.ndarray]:
    """``lmpath.prior.default._colour_scores`` with the deep-water rule (a copy, two lines new)."""
    C = SurfaceClass
    dark = sigmoid(f.value, 0.2, -0.03)
    exg_ref = min(max(0.05, float(np.median(f.exg)) + 0.02), 0.08)
    smooth = sigmoid(f.texture, 0.03, -0.008)
    water = sigmoid(f.blue, 0.06, 0.015) * smooth * (1 - dark)
    water = water * ops.opening(water > 0.5, 1.5 / gsd_m)
    water = np.maximum(water, deep_water(f, smooth, gsd_m, ops))  # new
    veg = sigmoid(f.exg, exg_ref, 0.015) * (1 - water)
    shade = ndi.uniform_filter(f.luma, size=px(2.0, gsd_m), mode="reflect")
    canopy_texture = ndi.uniform_filter(f.texture, size=px(3.0, gsd_m), mode="reflect")
    rough = np.maximum(sigmoid(canopy_texture, 0.04, 0.008), sigmoid(shade, 0.26, -0.03))
    bare = sigmoid(f.warm, 0.09, 0.02) * sigmoid(f.saturation, 0.18, 0.04) * (1 - veg) * (1 - dark)
    grey = sigmoid(f.saturation, 0.22, -0.04) * (1 - veg) * (1 - water) * (1 - bare) * (1 - dark)
    rough = rough * ops.opening(veg * rough > 0.5, 1.0 / gsd_m)
    canopy = dark * sigmoid(f.exg, 0.03, 0.01) * (1 - water)
    return {
        C.TREES: np.maximum(veg * rough, canopy),
        C.GRASS: veg * (1 - rough),
        C.WATER: water,
        C.BARE: bare,
        C.ROAD: grey,
        C.BACKGROUND: dark * (1 - veg) * (1 - canopy) * (1 - water),  # new: * (1 - water)
    }


@contextmanager
def patched() -> Iterator[None]:
    """:mod:`lmpath.prior.default` with the deep-water rule, restored on exit."""
    original = default._colour_scores
    default._colour_scores = colour_scores
    try:
        yield
    finally:
        default._colour_scores = original


def _read_rgb(path: Path) -> np.ndarray:
    from lmpath.prior import as_rgb8
    from lmpath.raster_io import read_geotiff

    return np.asarray(as_rgb8(read_geotiff(path)).data)


def dota(scenes: Path = SCENES) -> None:
    """The diagnosis on the development scene and the berth-band bound."""
    from lmpath.simulation.prior_scores import lift, rank_score
    from lmpath.simulation.real_scenes import load_scene

    scene = load_scene(scenes / "dota_p0706")
    g = scene.gsd_m
    for protocol in ("context", "visible"):
        rgb = _read_rgb(
            scene.folder / ("image_context.tif" if protocol == "context" else "image.tif")
        )
        f = compute_features(rgb, g)
        before = default.class_scores(rgb, g)
        with patched():
            after = default.class_scores(rgb, g)
        water = after[SurfaceClass.WATER] > 0.5
        # Reference regions: the rule's water, and the dark pixels over 2 m off it (cast shadows,
        # cars, the erased boats' fill and water next to it).
        dark_rest = (f.value < 0.25) & ~ndi.binary_dilation(water, iterations=round(2 / g))
        # Cast shadows: dark pixels within 1.5 m of a lit surface (value > 0.55: a roof, a quay,
        # a palm's ground), over 12 m from the rule's water (so not the basin's lit edge).
        lit = ndi.binary_dilation(f.value > 0.55, iterations=px(1.5, g))
        far = ndi.distance_transform_edt(~water) * g > 12.0
        shadow = (f.value < 0.2) & lit & far
        print(f"## {protocol}: cast-shadow pixels {int(shadow.sum())}; water share of the fence {water[scene.mask].mean():.3f} "
              f"(before {(before[SurfaceClass.WATER] > 0.5)[scene.mask].mean():.3f}); "
              f"boats on it {water[tuple(scene.targets_rc.T)].mean():.3f}")  # fmt: skip
        smooth = sigmoid(f.texture, 0.03, -0.008)
        factors = {
            "value": f.value,
            "b - r": f.blue,
            "texture": f.texture,
            "saturation": f.saturation,
        }
        old_blue, old_lit = sigmoid(f.blue, 0.06, 0.015), 1 - sigmoid(f.value, 0.2, -0.03)
        factors |= {"old: blue-dominant": old_blue, "old: 1 - dark": old_lit}
        factors |= {"old: product (> 0.5?)": old_blue * smooth * old_lit}
        factors |= deep_factors(f, smooth)
        print(f"{'median of':22} {'water':>8} {'dark, off it':>12} {'cast shadow':>11}")
        for name, v in factors.items():
            print(
                f"{name:22} {np.median(v[water]):8.3f} {np.median(v[dark_rest]):12.3f} "
                f"{np.median(v[shadow]):11.3f}"
            )
        dist = ndi.distance_transform_edt(~water) * g
        r = 3.0 / g
        print(f"{'band (m)':>8} {'share':>6} {'lift':>6} {'rank':>7} | full boat label set")
        for band in (0, 3, 6, 10, 15, 20):
            near = dist <= band
            alone = near + 1e-9
            # the offline label set: marina 0.9 (the band), lake 0.7, sea 0.7, river 0.6 (water)
            full = 0.9 * near + 2.0 * water + 1e-9
            print(f"{band:8d} {near[scene.mask].mean():6.2f} "
                  f"{lift(alone, scene.mask, scene.targets_rc, radius_px=r):6.2f} "
                  f"{rank_score(alone, scene.mask, scene.targets_rc):7.3f} | "
                  f"{lift(full, scene.mask, scene.targets_rc, radius_px=r):6.2f} "
                  f"{rank_score(full, scene.mask, scene.targets_rc):7.3f}")  # fmt: skip


def synthetic(seed: int = 0) -> None:
    """A 100 m window at 0.1 and 0.5 m: dark water is water, a roof's cast shadow strip is not."""
    for gsd in (0.1, 0.5):
        n = round(100 / gsd)
        rng = np.random.default_rng(seed)
        img = np.empty((n, n, 3), np.float64)
        img[:] = (118, 116, 112)  # pavement
        water = np.zeros((n, n), bool)
        water[round(10 / gsd) : round(50 / gsd), round(10 / gsd) : round(70 / gsd)] = True
        img[water] = (45, 52, 50)  # dark teal harbour water
        roof = np.zeros((n, n), bool)
        roof[round(60 / gsd) : round(90 / gsd), round(20 / gsd) : round(40 / gsd)] = True
        img[roof] = (205, 200, 195)
        shadow = np.zeros((n, n), bool)  # 8 m strip on the roof's east side (a 10 m building)
        shadow[round(60 / gsd) : round(90 / gsd), round(40 / gsd) : round(48 / gsd)] = True
        img[shadow] = (38, 41, 48)  # bluish: lit by the sky
        img += rng.normal(0, 2.0, img.shape)
        rgb = np.clip(img, 0, 255).astype(np.uint8)
        before = default.class_scores(rgb, gsd)[SurfaceClass.WATER] > 0.5
        with patched():
            after = default.class_scores(rgb, gsd)[SurfaceClass.WATER] > 0.5
        print(f"gsd {gsd} m: water called water {before[water].mean():.3f} -> "
              f"{after[water].mean():.3f}; shadow strip called water {before[shadow].mean():.3f} "
              f"-> {after[shadow].mean():.3f}; elsewhere {after[~water & ~shadow].mean():.4f}")  # fmt: skip


def main(argv: list[str]) -> int:
    """Dispatch: ``--dota``, ``--real-scenes ARGS``, ``--segmentation ARGS``."""
    global SMOOTH_M
    sys.path.insert(0, str(ROOT / "bench"))
    if argv[:1] == ["--smooth-m"]:
        SMOOTH_M, argv = float(argv[1]), argv[2:]
    if argv[:1] == ["--dota"]:
        dota()
        return 0
    if argv[:1] == ["--synthetic"]:
        synthetic()
        return 0
    if argv[:1] in (["--real-scenes"], ["--segmentation"]):
        import real_scenes
        import segmentation

        with patched():
            if argv[0] == "--real-scenes":
                args = argv[1:]
                if "--cache" not in args:
                    args.append("--no-cache")  # the cache key cannot see the patch
                return int(real_scenes.main(args))
            sys.argv = ["segmentation.py", *argv[1:]]
            segmentation.main()
            return 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
