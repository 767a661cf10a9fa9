"""Fit the learned context prior (:mod:`lmpath.prior.context_model`) on real scenes.

Training data is each scene's ``image_context.tif`` (every target erased); with
``images=("context", "visible")`` also its ``image.tif`` (targets present), each image a training
unit of its own weight, with the same labels, so a model cannot key on whether the targets are in
the image (the default, ``("context",)``, reproduces the older files). Each fence cell of about 1 m is labelled 1 when a target of the scene's word lies within
``radius_m`` of its centre. Every scene weighs the same and, within a scene, the positive and the
negative cells weigh half each, so a large scene or a dense marina does not decide alone. The
model is an L2-penalised logistic regression (numpy + scipy L-BFGS). Its sharpening power is then
picked on the *same* training scenes (the best geometric-mean lift within 3 m), so a scene left
out of training takes no part in any choice.

Examples
--------
>>> cells = [(np.array([[0.0], [1.0], [2.0], [3.0]]), np.array([9.0, 9.0, 1.0, 0.0]))]
>>> mean, scale, coef, b = fit([(x, (d <= 5).astype(float)) for x, d in cells], l2=0.1)
>>> bool(coef[0] > 0)
True
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Literal, overload

import numpy as np
from scipy.optimize import minimize
from scipy.spatial import cKDTree

from lmpath.prior.context_model import ContextModel, context_features

if TYPE_CHECKING:
    from lmpath.simulation.real_scenes import RealScene

#: Default label radius: a cell is positive when a target lies within this many metres.
RADIUS_M = 5.0
#: L2 penalty on the standardised weights.
L2 = 1.0
#: Candidate sharpening powers (the prior is the model's probability to this power).
POWERS = (1.0, 2.0, 3.0, 4.0)
#: The lift radius the power is picked by (that of ``bench/real_scenes.py``).
LIFT_M = 3.0
#: Candidate L2 penalties of :func:`train` (chosen by inner folds).
L2_GRID = (1.0, 10.0, 30.0, 100.0, 300.0)
#: Candidate powers of :func:`train` (chosen by inner folds).
POWERS_V2 = (1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0)
#: Most positive (and most negative) cells per scene in one fit of :func:`train`.
CAP = 2000
#: The images of a scene :func:`train` fits on by default (``"context"``: ``image_context.tif``).
IMAGES: tuple[str, ...] = ("context",)

Cells = tuple[np.ndarray, np.ndarray]


@overload
def scene_cells(
    scene: RealScene,
    with_targets: Literal[False] = False,
    image: str = "context",
    version: int = 1,
) -> Cells: ...
@overload
def scene_cells(
    scene: RealScene, with_targets: Literal[True], image: str = "context", version: int = 1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...
def scene_cells(
    scene: RealScene, with_targets: bool = False, image: str = "context", version: int = 1
) -> Cells | tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(features (n, F), distance to the nearest target in metres (n,)) of the fence cells.

    Features (those of model ``version``) come from the erased image (``image_context.tif``)
    unless ``image`` is ``"visible"`` (``image.tif``). ``with_targets`` adds a third array: the
    index (into the n cells) of each target inside the fence's cells.
    """
    if image == "filled":
        img = filled_copy(scene)
    elif image in scene.images:
        img = np.asarray(scene.images[image].data)
    else:
        raise ValueError(f"unknown image {image!r}; have {', '.join(scene.images)}, filled")
    x, dist, at = image_cells(img, scene.gsd_m, scene.mask, scene.targets_rc, version)
    return (x, dist, at) if with_targets else (x, dist)


def image_cells(
    image: np.ndarray,
    gsd_m: float,
    mask: np.ndarray,
    targets_rc: np.ndarray,
    version: int = 1,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(features (n, F), target distance in metres (n,), targets' cell indices) of any image.

    The cells are those of :func:`lmpath.prior.context_model.context_features` with more than
    half their pixels in ``mask``; ``targets_rc`` (m, 2) are target pixels (row, col). This is
    :func:`scene_cells` for an image that is no :class:`RealScene` (a synthetic town).

    Examples
    --------
    >>> img = np.full((40, 40, 3), 120, np.uint8)
    >>> x, d, at = image_cells(img, 0.5, np.ones((40, 40), bool), np.array([[1, 1]]))
    >>> x.shape, round(float(d.min()), 2), at.tolist()
    ((400, 17), 0.35, [0])
    """
    feats, k = context_features(image, gsd_m, version)
    hc, wc = feats.shape[1:]
    h, w = mask.shape
    pad = np.pad(mask, ((0, hc * k - h), (0, wc * k - w)))
    inside = pad.reshape(hc, k, wc, k).mean(axis=(1, 3)) > 0.5
    rows, cols = np.nonzero(inside)
    centres = np.column_stack([(rows + 0.5) * k, (cols + 0.5) * k])  # pixel (row, col)
    d, _ = cKDTree(np.asarray(targets_rc) + 0.5).query(centres)
    x, dist = feats[:, rows, cols].T.astype(np.float64), np.asarray(d) * gsd_m
    index = -np.ones((hc, wc), np.int64)
    index[rows, cols] = np.arange(len(rows))
    tr, tc = (np.asarray(targets_rc) // k).T
    at = index[np.minimum(tr, hc - 1), np.minimum(tc, wc - 1)]
    return x, dist, at[at >= 0]


def filled_copy(scene: RealScene, seed: int = 0, min_m: float = 8.0) -> np.ndarray:
    """``image_context.tif`` with as many extra target-sized spots filled as it has targets.

    The spots are discs of the scene's erasure size at random fence pixels at least ``min_m``
    from every target, filled by OpenCV's Telea inpainting (not the harmonic fill of the
    scenes or of ``bench/train_context.py``'s placebo check): a training copy in which a fill
    does not mean a target. Seeded.
    """
    import cv2

    img = np.ascontiguousarray(np.asarray(scene.images["context"].data)[..., :3])
    r = (0.5 * 1.25 * scene.target_length_m + 0.5) / scene.gsd_m
    rng = np.random.default_rng(seed)
    inside = np.argwhere(scene.mask)
    d, _ = cKDTree(scene.targets_rc).query(inside)
    far = inside[np.asarray(d) * scene.gsd_m >= min_m]
    if len(far) == 0:
        return img.copy()
    picks = far[rng.permutation(len(far))[: len(scene.targets_rc)]]
    hole = np.zeros(scene.mask.shape, np.uint8)
    for rr, cc in picks:
        cv2.circle(hole, (int(cc), int(rr)), max(1, round(r)), 1, -1)
    return np.asarray(cv2.inpaint(img, hole, max(1, round(r / 4)), cv2.INPAINT_TELEA))


def fit(
    cells: Sequence[tuple[np.ndarray, np.ndarray]], l2: float = L2
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(mean, scale, coef, intercept) of the scene- and class-balanced logistic regression.

    ``cells`` holds one (features (n, F), labels (n,) 0/1) pair per scene.
    """
    xs, ys, ws = [], [], []
    for x, y in cells:
        npos = max(1.0, float(y.sum()))
        nneg = max(1.0, float(len(y) - y.sum()))
        xs.append(x)
        ys.append(y)
        ws.append(np.where(y > 0, 0.5 / npos, 0.5 / nneg))
    x, y = np.concatenate(xs), np.concatenate(ys)
    w = np.concatenate(ws) * 1000.0 / len(cells)  # every scene weighs 1000 in all
    mean, scale = x.mean(axis=0), x.std(axis=0) + 1e-6
    z = np.column_stack([(x - mean) / scale, np.ones(len(x))])

    def loss(beta: np.ndarray) -> tuple[float, np.ndarray]:
        t = z @ beta
        p = 1.0 / (1.0 + np.exp(-t))
        val = float(np.sum(w * (np.logaddexp(0.0, t) - y * t)) + 0.5 * l2 * beta[:-1] @ beta[:-1])
        g = z.T @ (w * (p - y))
        g[:-1] += l2 * beta[:-1]
        return val, g

    res = minimize(loss, np.zeros(z.shape[1]), jac=True, method="L-BFGS-B")
    return mean, scale, res.x[:-1], float(res.x[-1])


def pick_power(model: ContextModel, cells: Sequence[Cells]) -> float:
    """The power of :data:`POWERS` with the best geometric-mean lift (cell level) on ``cells``."""
    best, best_score = POWERS[0], -np.inf
    probs = [model.probability(x.T.astype(np.float32)[:, :, None])[:, 0] for x, _ in cells]
    for q in POWERS:
        logs = []
        for p1, (_, d) in zip(probs, cells, strict=True):
            p = p1.astype(np.float64) ** q
            near = d <= LIFT_M
            if near.any():
                logs.append(np.log(p[near].mean() / p.mean()))
        score = float(np.mean(logs)) if logs else 0.0
        if score > best_score + 1e-9:
            best, best_score = q, score
    return best


def train(
    scenes: Sequence[RealScene],
    radius_m: float = RADIUS_M,
    l2: float = L2,
    images: Sequence[str] = IMAGES,
    version: int = 1,
) -> ContextModel:
    """A version-1 context model fitted on ``scenes`` (its power picked on the same scenes).

    ``images`` names the images of each scene fitted on (``"context"``, ``"visible"``): each
    (scene, image) pair weighs the same, the labels are the scene's targets for every image,
    and the model records the scene names once each. ``version`` 3 is the same fit over the
    geometry features too.
    """
    images = tuple(images)
    if not images or len(set(images)) != len(images):
        raise ValueError(f"images must be distinct and not empty, got {images!r}")
    cells = [scene_cells(s, image=i, version=version) for s in scenes for i in images]
    names = tuple(s.name for s in scenes for _ in images)
    model = train_cells(cells, names, radius_m, l2, version)
    return replace(model, trained_on=tuple(s.name for s in scenes))


def train_cells(
    cells: Sequence[Cells],
    names: tuple[str, ...],
    radius_m: float = RADIUS_M,
    l2: float = L2,
    version: int = 1,
) -> ContextModel:
    """:func:`train` on cells already made by :func:`scene_cells` (one pair per scene, ``names``)."""
    mean, scale, coef, b = fit([(x, (d <= radius_m).astype(np.float64)) for x, d in cells], l2)
    model = ContextModel(mean, scale, coef, b, 1.0, radius_m, names, version=version, l2=l2)
    q = pick_power(model, cells)
    return ContextModel(mean, scale, coef, b, q, radius_m, names, version=version, l2=l2)


@dataclass(frozen=True, eq=False)
class SceneCells:
    """One training scene's fence cells: features, target distances and the targets' cells.

    ``fit_x`` / ``fit_d`` are the seeded subsample (at most :data:`CAP` cells of each class
    for ``radius_m``) that fits use; ``x`` / ``d`` every fence cell, for scoring.
    """

    name: str
    x: np.ndarray
    d: np.ndarray
    at: np.ndarray
    fit_x: np.ndarray
    fit_d: np.ndarray


def prepare(scene: RealScene, radius_m: float = RADIUS_M, seed: int = 0) -> SceneCells:
    """The :class:`SceneCells` of ``scene`` (features from ``image_context.tif`` only)."""
    x, d, at = scene_cells(scene, with_targets=True)
    rng = np.random.default_rng(seed)
    pos, neg = np.nonzero(d <= radius_m)[0], np.nonzero(d > radius_m)[0]
    sel = np.sort(np.concatenate([rng.permutation(pos)[:CAP], rng.permutation(neg)[:CAP]]))
    return SceneCells(scene.name, x, d, at, x[sel], d[sel])


def cell_scores(p: np.ndarray, cells: SceneCells) -> tuple[float, float]:
    """(lift within :data:`LIFT_M`, mean rank score of the targets' cells) of cell values ``p``.

    Examples
    --------
    >>> c = SceneCells("s", np.zeros((4, 1)), np.array([0.0, 9, 9, 9]), np.array([0]),
    ...                np.zeros((0, 1)), np.zeros(0))
    >>> cell_scores(np.array([1.0, 0.0, 0.0, 0.0]), c)
    (4.0, 0.75)
    """
    near = cells.d <= LIFT_M
    mean = float(p.mean())
    lift = float(p[near].mean()) / mean if near.any() and mean > 0 else 0.0
    a = np.sort(p)
    at = p[cells.at]
    above = len(a) - np.searchsorted(a, at, "right")
    equal = np.searchsorted(a, at, "right") - np.searchsorted(a, at, "left")
    r = (above + equal / 2.0) / len(a)
    return lift, float(np.mean((0.5 - r) / 0.5)) if len(at) else 0.0


def _fit_model(
    cells: Sequence[SceneCells], l2: float, radius_m: float, power: float = 1.0
) -> ContextModel:
    mean, scale, coef, b = fit(
        [(c.fit_x, (c.fit_d <= radius_m).astype(np.float64)) for c in cells], l2
    )
    names = tuple(c.name for c in cells)
    return ContextModel(mean, scale, coef, b, power, radius_m, names, version=2, l2=l2)


def _probability(model: ContextModel, x: np.ndarray) -> np.ndarray:
    return model.probability(x.T.astype(np.float32)[:, :, None])[:, 0].astype(np.float64)


def choose(
    cells: Sequence[SceneCells], radius_m: float = RADIUS_M
) -> tuple[float, float, dict[float, tuple[float, float, float]]]:
    """(L2 penalty, power, table) chosen by inner leave-one-out folds over ``cells``.

    ``table`` maps each penalty to (mean inner rank score, its best power, that power's mean
    inner log lift). With fewer than three scenes there are no inner folds: :data:`L2` and the
    in-sample power (version 1's rule) are returned.
    """
    if len(cells) < 3:
        model = _fit_model(cells, L2, radius_m)
        return L2, pick_power(model, [(c.x, c.d) for c in cells]), {}
    table: dict[float, tuple[float, float, float]] = {}
    for l2 in L2_GRID:
        ranks: list[float] = []
        logs: dict[float, list[float]] = {q: [] for q in POWERS_V2}
        for i, held in enumerate(cells):
            model = _fit_model([c for j, c in enumerate(cells) if j != i], l2, radius_m)
            p = _probability(model, held.x)
            ranks.append(cell_scores(p, held)[1])
            for q in POWERS_V2:
                lift = cell_scores(p**q, held)[0]
                logs[q].append(float(np.log(max(lift, 1e-6))))
        best_q = max(POWERS_V2, key=lambda q: (float(np.mean(logs[q])), -q))
        table[l2] = (float(np.mean(ranks)), best_q, float(np.mean(logs[best_q])))
    l2 = max(L2_GRID, key=lambda v: (table[v][0], v))
    return l2, table[l2][1], table


def train_nested(
    scenes: Sequence[RealScene | SceneCells], radius_m: float = RADIUS_M
) -> ContextModel:
    """A version-2 context model fitted on ``scenes``, penalty and power by inner folds.

    ``scenes`` may be :class:`SceneCells` already made by :func:`prepare` (to share the
    feature work between folds).
    """
    cells = [c if isinstance(c, SceneCells) else prepare(c, radius_m) for c in scenes]
    l2, power, _ = choose(cells, radius_m)
    return _fit_model(cells, l2, radius_m, power)
