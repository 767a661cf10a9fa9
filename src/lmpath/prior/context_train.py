"""Fit the learned context prior (:mod:`lmpath.prior.context_model`) on real scenes.

Training data is each scene's ``image_context.tif`` (every target erased), never ``image.tif``.
Each fence cell of about 1 m is labelled 1 when a target of the scene's word lies within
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
from typing import TYPE_CHECKING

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

Cells = tuple[np.ndarray, np.ndarray]


def scene_cells(scene: RealScene) -> Cells:
    """(features (n, F), distance to the nearest target in metres (n,)) of the fence cells.

    Features come from the erased image (``image_context.tif``) only.
    """
    img = np.asarray(scene.images["context"].data)
    feats, k = context_features(img, scene.gsd_m)
    hc, wc = feats.shape[1:]
    h, w = scene.mask.shape
    pad = np.pad(scene.mask, ((0, hc * k - h), (0, wc * k - w)))
    inside = pad.reshape(hc, k, wc, k).mean(axis=(1, 3)) > 0.5
    rows, cols = np.nonzero(inside)
    centres = np.column_stack([(rows + 0.5) * k, (cols + 0.5) * k])  # pixel (row, col)
    d, _ = cKDTree(scene.targets_rc + 0.5).query(centres)
    return feats[:, rows, cols].T.astype(np.float64), np.asarray(d) * scene.gsd_m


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


def train(scenes: Sequence[RealScene], radius_m: float = RADIUS_M, l2: float = L2) -> ContextModel:
    """A context model fitted on ``scenes`` (its power picked on the same scenes)."""
    cells = [scene_cells(s) for s in scenes]
    mean, scale, coef, b = fit([(x, (d <= radius_m).astype(np.float64)) for x, d in cells], l2)
    names = tuple(s.name for s in scenes)
    model = ContextModel(mean, scale, coef, b, power=1.0, radius_m=radius_m, trained_on=names)
    q = pick_power(model, cells)
    return ContextModel(mean, scale, coef, b, power=q, radius_m=radius_m, trained_on=names)
