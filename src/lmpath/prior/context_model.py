"""A learned context prior: where targets usually stand, from coarse colour context in metres.

The ``context`` segmenter scores every ground cell of about one metre by a logistic model over
coarse features (:func:`context_features`): box means of brightness, saturation, excess green,
warmth and of the grey / vegetation / dark pixel shares over 9 and 27 ground metres, and the
distances to vegetation and to grey and non-grey ground (masks smoothed over 9 m). It predicts "a target within ``radius_m``
of here", not a surface class: every label it is asked for gets the same map, so the labels and
their weights do not change it (the word's context is what the training scenes taught it).

Leakage guard: the training images (``image_context.tif`` of ``../shared/data/scenes``) have
every target erased and inpainted. No feature looks at texture or at a box smaller than 9 m (a
3 m scale was tried and dropped: it moved the prior at placebo fills, see ``bench/train_context.py
--loso``), so a car-sized smooth fill of the surrounding colour barely moves a feature. A fill that
covers much of a 9 m box (a boat, or a car on 25 cm imagery) still shifts the colour means a little.

No model is packaged. ``bench/train_context.py`` trains one reproducibly from the scenes (their
licences: research use; SDD non-commercial share-alike, Minsk share-alike, DOTA and VEDAI with no
stated licence, so a model derived from them is not shipped inside this MIT package); give its
path with ``[prior] model`` (``--model`` for ``lmpath prior``, ``--segmenter-model`` for
``lmpath plan``). The model file records the scenes it saw and how it was trained (``version``:
1, the default fit; 2, penalty and power by inner folds, opt-in; 3, version 1's fit with two
geometry features added, :mod:`lmpath.prior.context_geometry`, opt-in; files without it read as 1). A model fitted on the two CC-BY 3.0
KIT crops alone (the only scenes whose licence allows shipping it) was tried as a packaged model
and rejected: fitted on the erased images it fails on images with the cars present; fitted on
both images of each crop (``context_train.train(images=...)``) it holds there, but its prior moves
at placebo fills more than the limit set before the run (``bench/RESULTS.md``,
``docs/model-provenance.md``).
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage as ndi

from lmpath.atomic import write_bytes
from lmpath.errors import SegmentationError
from lmpath.params import PriorParams
from lmpath.prior.base import check_window, load_model_file, segmenters
from lmpath.prior.context_geometry import GEOMETRY_NAMES, geometry_features

#: Side of a feature cell (ground metres); coarser imagery keeps its own pixel.
CELL_M = 1.0
#: Box sides (ground metres) of the context features.
SCALES_M = (9.0, 27.0)
#: Per-pixel channels averaged into cells.
CHANNELS = ("luma", "saturation", "exg", "warm", "grey", "vegetation", "dark")
#: Distances (ground metres, capped) that enter as log(1 + d).
DISTANCES = ("to_vegetation", "to_grey", "to_not_grey")
DISTANCE_CAP_M = 50.0
FEATURE_NAMES = tuple(f"{c}@{s:g}m" for s in SCALES_M for c in CHANNELS) + DISTANCES
TRAIN_HINT = "train one with `python bench/train_context.py --out MODEL.npz`"
#: Model file versions this code reads (1: the third session's files, which have no
#: ``version`` array; 2: penalty and power chosen by inner folds, see ``context_train``;
#: 3: version 1's fit over :data:`FEATURE_NAMES` plus the geometry features).
VERSIONS = (1, 2, 3)
#: Features of version 3: those of versions 1 and 2, then :data:`GEOMETRY_NAMES`.
FEATURE_NAMES_V3 = FEATURE_NAMES + GEOMETRY_NAMES


def feature_names(version: int = 1) -> tuple[str, ...]:
    """The feature names a model of ``version`` reads (:data:`FEATURE_NAMES_V3` for 3)."""
    return FEATURE_NAMES_V3 if version == 3 else FEATURE_NAMES


def _channels(image: np.ndarray) -> np.ndarray:
    """(7, h, w) float32 per-pixel channels of an RGB uint8 image (see :data:`CHANNELS`)."""
    rgb = image.astype(np.float32) * np.float32(1.0 / 255.0)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    vmax, vmin = rgb.max(axis=2), rgb.min(axis=2)
    sat = (vmax - vmin) / (vmax + np.float32(1e-3))
    total = r + g + b + np.float32(1e-3)
    exg = (2 * g - r - b) / total
    warm = (r - b) / total
    luma = 0.299 * r + 0.587 * g + 0.114 * b
    grey = (sat < 0.2) & (vmax > 0.15) & (vmax < 0.95)
    return np.stack([luma, sat, exg, warm, grey, exg > 0.05, vmax < 0.2]).astype(np.float32)


def cell_factor(gsd_m: float) -> int:
    """Pixels per cell side: about :data:`CELL_M`, one pixel for imagery coarser than that."""
    if not gsd_m > 0:
        raise SegmentationError(f"gsd_m must be positive, got {gsd_m}")
    return max(1, round(CELL_M / gsd_m))


def to_cells(image: np.ndarray, k: int) -> np.ndarray:
    """(7, ceil(h/k), ceil(w/k)) cell means of the channels; the edge is padded by replication."""
    check_window(image)
    h, w = image.shape[:2]
    ph, pw = -h % k, -w % k
    if ph or pw:
        image = np.pad(image, ((0, ph), (0, pw), (0, 0)), mode="edge")
    c = _channels(image)
    n, hh, ww = c.shape
    return c.reshape(n, hh // k, k, ww // k, k).mean(axis=(2, 4), dtype=np.float32)


def _odd(cells: float) -> int:
    """The odd box side nearest ``cells`` (a centred box: no half-cell shift)."""
    return max(1, 2 * round((cells - 1) / 2) + 1)


def _distance(mask: np.ndarray, cell_m: float) -> np.ndarray:
    if not mask.any():
        return np.full(mask.shape, DISTANCE_CAP_M, np.float32)
    d = ndi.distance_transform_edt(~mask) * cell_m
    return np.minimum(d, DISTANCE_CAP_M).astype(np.float32)


def context_features(image: np.ndarray, gsd_m: float, version: int = 1) -> tuple[np.ndarray, int]:
    """(F, hc, wc) float32 cell features of an RGB uint8 image and the cell factor ``k``.

    F = len(:func:`feature_names` (``version``)); a cell is ``k x k`` pixels
    (:func:`cell_factor`). An image smaller than a box is padded by reflection, not skipped.
    Version 3 appends the geometry features of :mod:`lmpath.prior.context_geometry`; the first
    17 are the same numbers for every version.

    Examples
    --------
    >>> f, k = context_features(np.full((40, 30, 3), 120, np.uint8), 0.25)
    >>> f.shape, k
    ((17, 10, 8), 4)
    """
    k = cell_factor(gsd_m)
    cells = to_cells(image, k)
    cell_m = k * gsd_m
    feats = []
    for s in SCALES_M:
        size = _odd(s / cell_m)
        feats.append(ndi.uniform_filter(cells, size=(1, size, size), mode="reflect"))
    near = _odd(SCALES_M[0] / cell_m)
    veg = ndi.uniform_filter(cells[5], size=near, mode="reflect") > 0.5
    grey = ndi.uniform_filter(cells[4], size=near, mode="reflect") > 0.5
    for m in (veg, grey, ~grey):
        feats.append(np.log1p(_distance(m, cell_m))[None])
    if version == 3:  # the 27 m box mean of the vegetation share is feats[1][5]
        feats.append(geometry_features(veg, feats[1][CHANNELS.index("vegetation")], cell_m))
    return np.concatenate(feats).astype(np.float32), k


@dataclass(frozen=True, eq=False)
class ContextModel:
    """Standardise, then a logistic model; the prior is its probability to the power ``power``.

    Attributes
    ----------
    mean, scale, coef
        (F,) float64 feature standardisation and weights; ``intercept`` the bias.
    power
        Sharpening of the probability (1: as fitted).
    radius_m
        What was predicted: a target within this distance.
    trained_on
        The scenes the model was fitted on (so a scored scene can be checked against it).
    version
        How it was trained (:data:`VERSIONS`); the features and the map are the same.
    l2
        The L2 penalty it was fitted with (0: not recorded, a version-1 file).
    """

    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    intercept: float
    power: float = 1.0
    radius_m: float = 5.0
    trained_on: tuple[str, ...] = ()
    version: int = 1
    l2: float = 0.0

    def __post_init__(self) -> None:
        if self.version not in VERSIONS:
            raise SegmentationError(
                f"context model: version {self.version} is not one this lmpath reads {VERSIONS}"
            )
        n = len(feature_names(self.version))
        for name in ("mean", "scale", "coef"):
            a = getattr(self, name)
            if a.shape != (n,) or not np.all(np.isfinite(a)):
                raise SegmentationError(f"context model: {name} must be {n} finite numbers")
        if not np.all(self.scale > 0) or not np.isfinite(self.intercept) or not self.power > 0:
            raise SegmentationError("context model: scale and power must be positive, finite")

    def probability(self, features: np.ndarray) -> np.ndarray:
        """(hc, wc) float32 prior values in (0, 1] of (F, hc, wc) features."""
        z = np.tensordot(self.coef / self.scale, features, axes=1)
        z += self.intercept - float(np.sum(self.coef * self.mean / self.scale))
        p = 1.0 / (1.0 + np.exp(-np.clip(z, -30.0, 30.0)))
        return (p**self.power).astype(np.float32)

    def save(self, path: str | Path) -> Path:
        """Write the model as a plain ``.npz`` (no pickle), atomically."""
        buf = io.BytesIO()
        np.savez(
            buf,
            features=np.array(feature_names(self.version)),
            mean=self.mean,
            scale=self.scale,
            coef=self.coef,
            intercept=np.array(self.intercept),
            power=np.array(self.power),
            radius_m=np.array(self.radius_m),
            trained_on=np.array(self.trained_on, dtype=str),
            version=np.array(self.version),
            l2=np.array(self.l2),
        )
        return write_bytes(path, buf.getvalue())


def read_context_model(path: str | Path) -> ContextModel:
    """Read a model written by :meth:`ContextModel.save`.

    Raises
    ------
    SegmentationError
        The file is missing, not an ``.npz``, or lacks or mangles an array; the message names
        the file.
    """
    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as z:
            names = tuple(str(s) for s in z["features"])
            version = int(z["version"]) if "version" in z.files else 1
            want = feature_names(version)
            if names != want:
                raise SegmentationError(
                    f"context model {p}: its features {names[:3]}... are not this version's "
                    f"(version {version}) {want[:3]}...; {TRAIN_HINT}"
                )
            return ContextModel(
                mean=np.asarray(z["mean"], np.float64),
                scale=np.asarray(z["scale"], np.float64),
                coef=np.asarray(z["coef"], np.float64),
                intercept=float(z["intercept"]),
                power=float(z["power"]),
                radius_m=float(z["radius_m"]),
                trained_on=tuple(str(s) for s in z["trained_on"]),
                version=version,
                l2=float(z["l2"]) if "l2" in z.files else 0.0,
            )
    except FileNotFoundError:
        raise SegmentationError(f"context model {p} does not exist; {TRAIN_HINT}") from None
    except KeyError as exc:
        raise SegmentationError(f"context model {p} lacks array {exc}") from None
    except SegmentationError as exc:
        if str(p) in str(exc):
            raise
        raise SegmentationError(f"context model {p}: {exc}") from None
    except (OSError, ValueError, TypeError) as exc:
        raise SegmentationError(f"cannot read context model {p}: {exc}") from None


def load_context_model(path: str | Path | None) -> ContextModel:
    """The model at ``path`` (read once per process and file version).

    Raises
    ------
    SegmentationError
        ``path`` is None (no model is packaged) or the file cannot be read.
    """
    return load_model_file(path, read_context_model, what="context", hint=TRAIN_HINT)


def context_map(image: np.ndarray, gsd_m: float, model: ContextModel) -> np.ndarray:
    """(h, w) float32 context prior of an RGB uint8 image at ``gsd_m`` (cells upsampled).

    Examples
    --------
    >>> m = ContextModel(np.zeros(17), np.ones(17), np.zeros(17), 0.0)
    >>> context_map(np.zeros((9, 7, 3), np.uint8), 0.5, m).round(2).tolist()[0][:3]
    [0.5, 0.5, 0.5]
    """
    feats, k = context_features(image, gsd_m, model.version)
    p = model.probability(feats)
    h, w = image.shape[:2]
    return np.ascontiguousarray(np.repeat(np.repeat(p, k, axis=0), k, axis=1)[:h, :w])


class ContextSegmenter:
    """The learned context prior behind the segmenter protocol (see the module docstring).

    Examples
    --------
    >>> m = ContextModel(np.zeros(17), np.ones(17), np.zeros(17), 0.0)
    >>> seg = ContextSegmenter(m, gsd_m=0.25)
    >>> seg.supports("road"), seg.segment(np.zeros((8, 8, 3), np.uint8), ["a", "b"]).shape
    (True, (2, 8, 8))
    """

    name = "context"

    def __init__(
        self, model: ContextModel, gsd_m: float | None = None, *, window_m: float = 100.0
    ) -> None:
        if gsd_m is not None and not gsd_m > 0:
            raise SegmentationError(f"gsd_m must be positive, got {gsd_m}")
        self.model = model
        self.gsd_m = gsd_m
        self.window_m = window_m

    def supports(self, label: str) -> bool:
        """Every label: the map does not depend on it."""
        return True

    def segment(self, window: np.ndarray, labels: Sequence[str]) -> np.ndarray:
        """The same context map for each label, (L, h, w) float32 in (0, 1]."""
        check_window(window)
        gsd = self.gsd_m or self.window_m / max(window.shape[:2])
        m = context_map(window, gsd, self.model)
        return np.repeat(m[None], len(labels), axis=0)


@segmenters.register("context")
def _make_context(params: PriorParams, gsd_m: float | None = None) -> ContextSegmenter:
    return ContextSegmenter(load_context_model(params.model), gsd_m, window_m=params.window_m)
