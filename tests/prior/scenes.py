"""A hand-made overhead scene at 0.5 m per pixel with its ground-truth class raster."""

from __future__ import annotations

import numpy as np

from lmpath.vocabulary import SurfaceClass as C

GSD_M = 0.5


def mini_town(seed: int = 0, size: int = 240) -> tuple[np.ndarray, np.ndarray]:
    """(RGB uint8 (size, size, 3), class ids (size, size)) of a small scene.

    A 10 m road crosses the scene with dashed lane markings; a parking lot with white stall lines and
    cars, a grey-roofed and a red-roofed building with a shadow on their south-east side, a lawn, a
    tree blob, a pond and a patch of bare soil.
    """
    rng = np.random.default_rng(seed)
    img = np.zeros((size, size, 3), np.float32)
    cls = np.zeros((size, size), np.uint8)

    def put(sl: tuple[slice, slice], rgb: tuple[int, int, int], c: C, noise: float) -> None:
        shape = img[sl].shape[:2]
        img[sl] = (
            np.array(rgb, np.float32)
            + rng.normal(0, noise, (*shape, 1))
            + rng.normal(0, noise / 3, (*shape, 3))
        )
        cls[sl] = c

    put(np.s_[:, :], (92, 128, 62), C.GRASS, 6)  # lawn everywhere first
    put(np.s_[100:120, :], (88, 88, 90), C.ROAD, 4)  # road, 10 m wide
    for x in range(0, size, 16):
        img[109:111, x : x + 8] = 235  # dashed centre line
    put(np.s_[130:200, 20:110], (128, 127, 124), C.PARKING, 4)  # parking lot 35 m x 45 m
    for x in range(24, 108, 6):
        img[132:150, x] = 240  # stall lines (3 m apart)
        img[180:198, x] = 240
    for x in range(26, 100, 18):  # parked cars
        img[136:146, x : x + 4] = rng.integers(20, 230, 3)
    put(np.s_[20:70, 20:80], (160, 158, 150), C.BUILDING, 3)  # grey flat roof
    img[70:76, 26:86] = (40, 42, 45)  # its shadow, south-east
    img[26:76, 80:86] = (40, 42, 45)
    put(np.s_[30:70, 120:160], (170, 80, 60), C.BUILDING, 4)  # red tile roof
    img[70:75, 125:165] = (38, 40, 40)
    img[35:75, 160:165] = (38, 40, 40)
    yy, xx = np.mgrid[:size, :size]
    tree = (yy - 50) ** 2 + (xx - 205) ** 2 < 22**2
    img[tree] = np.array((38, 70, 34)) + rng.normal(0, 18, (int(tree.sum()), 1))
    cls[tree] = C.TREES
    pond = ((yy - 165) / 28.0) ** 2 + ((xx - 185) / 40.0) ** 2 < 1
    img[pond] = np.array((45, 95, 105)) + rng.normal(0, 3, (int(pond.sum()), 1))
    cls[pond] = C.WATER
    put(np.s_[205:235, 130:230], (176, 146, 108), C.BARE, 10)
    return np.clip(img, 0, 255).astype(np.uint8), cls
