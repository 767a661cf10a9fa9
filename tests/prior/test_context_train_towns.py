"""The context prior fitted on synthetic demo towns (``bench/context_towns.py``, issue 12).

Both images of a town (``make_town(..., context_image=True)``: with and without its cars, same
noise) go through :func:`lmpath.prior.context_train.image_cells` and the version-1 fit; a town
the fit never saw must then get a prior that puts its cars above uniform, with the cars erased
and with them shown.
"""

from __future__ import annotations

import numpy as np

from lmpath.demo.scene import Town, make_town
from lmpath.prior.context_model import ContextModel
from lmpath.prior.context_train import SceneCells, cell_scores, fit, image_cells

GSD = 0.5


def _cells(town: Town, image: np.ndarray) -> SceneCells:
    rc = np.column_stack(town.image.xy_to_rowcol(town.cars_xy))
    x, d, at = image_cells(image, GSD, np.ones(image.shape[:2], bool), rc)
    return SceneCells("t", x, d, at, x, d)


def _both(seed: int, layout: str) -> list[SceneCells]:
    t = make_town(seed, layout=layout, size_m=(300.0, 240.0), gsd_m=GSD, context_image=True)
    assert t.context_image is not None
    return [_cells(t, t.context_image.data), _cells(t, t.image.data)]


def test_a_town_fitted_model_finds_the_cars_of_an_unseen_town() -> None:
    train = _both(100, "grid") + _both(101, "suburb") + _both(102, "industrial")
    mean, scale, coef, b = fit([(c.x, (c.d <= 3.0).astype(float)) for c in train], 1.0)
    model = ContextModel(mean, scale, coef, b, 1.0, 3.0, ("towns",))
    for held in _both(200, "grid"):  # erased, then visible
        p = model.probability(held.x.T.astype(np.float32)[:, :, None])[:, 0]
        lift, rank = cell_scores(p.astype(np.float64), held)
        assert lift > 1.2 and rank > 0.3, (lift, rank)
    # both images of a town differ only at the cars, so the fit cannot key on their presence:
    # the box means (27 m squares) of cells over 25 m from every car are the same numbers
    ctx, vis = train[0], train[1]
    far = ctx.d > 25.0
    assert far.mean() > 0.2
    np.testing.assert_allclose(ctx.x[far, :14], vis.x[far, :14], rtol=0, atol=1e-6)
    assert not np.allclose(ctx.x[~far, :14], vis.x[~far, :14], rtol=0, atol=1e-6)
