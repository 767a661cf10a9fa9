"""Geometry features of the context prior's version 3: vegetation patch widths and edges, in metres.

Both work on masks and shares already averaged over boxes of 9 m or more (the leakage guard of
:mod:`lmpath.prior.context_model`: nothing finer than 9 m), on the ~1 m feature cells:

- :func:`half_width` of the vegetation mask (9 m share > 0.5): the radius of the widest disc
  inside the mask that covers a cell (the local thickness), so a 7 m verge reads 3.5 m along its
  whole width and a field or a park reads its own, larger half width; 0 off vegetation;
- :func:`edge_energy` of the 27 m vegetation share, integrated over 27 m: high along the edges
  between vegetation and paved or bare ground (field edges, tree-lined roads, yards), zero inside
  a uniform area.

Tried and dropped in favour of these (``bench/RESULTS.md``): the same on the grey mask (the half
width of paved strips added nothing; the edge energy of the 9 m grey share raised the erased-image
scores but fell on the images with the targets in them: it keys on erased car parks being
uniformly grey), and the half width of the not-vegetation mask.

Examples
--------
>>> verge = np.zeros((30, 30), bool); verge[:, 10:18] = True
>>> float(half_width(verge, 1.0)[5, 12])
4.0
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi

#: Largest half width measured (ground metres); wider areas read as this.
HALF_WIDTH_CAP_M = 25.0
#: Integration scale (ground metres) of :func:`edge_energy`, and of the share it is taken of.
EDGE_SCALE_M = 27.0
#: Names of the features this module adds (version 3), in order.
GEOMETRY_NAMES = ("vegetation_half_width", "vegetation_edge@27m")


def half_width(mask: np.ndarray, cell_m: float, cap_m: float = HALF_WIDTH_CAP_M) -> np.ndarray:
    """(h, w) float32 local half width (metres) of ``mask``; 0 outside it, at most ``cap_m``.

    A cell's half width is the largest ``r`` (whole cells) such that a disc of radius ``r``
    around some cell at least ``r`` from the outside (Euclidean distance transform) reaches
    it: the morphological opening by discs, done with one distance transform per radius.
    """
    out = np.zeros(mask.shape, np.float32)
    if not mask.any():
        return out
    inner = ndi.distance_transform_edt(mask)
    for r in range(1, max(1, int(cap_m / cell_m)) + 1):
        seeds = inner >= r
        if not seeds.any():
            break
        out[(ndi.distance_transform_edt(~seeds) <= r - 1) & mask] = r * cell_m
    return out


def edge_energy(share: np.ndarray, cell_m: float, scale_m: float = EDGE_SCALE_M) -> np.ndarray:
    """(h, w) float32 gradient energy (per square metre) of ``share``, averaged over ``scale_m``.

    Central differences in metres (edges replicated, so an image of one cell gives 0), then a
    Gaussian of sigma ``scale_m / 2``.
    """
    share = share.astype(np.float64)
    gy = ndi.correlate1d(share, [-0.5, 0.0, 0.5], axis=0, mode="nearest") / cell_m
    gx = ndi.correlate1d(share, [-0.5, 0.0, 0.5], axis=1, mode="nearest") / cell_m
    sigma = 0.5 * scale_m / cell_m
    return ndi.gaussian_filter(gx * gx + gy * gy, sigma, mode="reflect").astype(np.float32)


def geometry_features(
    vegetation: np.ndarray, vegetation_27m: np.ndarray, cell_m: float
) -> np.ndarray:
    """(2, h, w) float32 features :data:`GEOMETRY_NAMES`.

    ``vegetation`` is the 9 m vegetation mask (share > 0.5), ``vegetation_27m`` the vegetation
    pixel share averaged over 27 m. The half width enters as log(1 + metres), the edge energy
    as log(1 + 1000 x energy).
    """
    return np.stack(
        [
            np.log1p(half_width(vegetation, cell_m)),
            np.log1p(1000.0 * edge_energy(vegetation_27m, cell_m)),
        ]
    ).astype(np.float32)
