"""Fitting the learned context prior: cell scores, the nested choice, model file versions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lmpath.errors import SegmentationError
from lmpath.prior.context_model import (
    FEATURE_NAMES,
    VERSIONS,
    ContextModel,
    context_map,
    read_context_model,
)
from lmpath.prior.context_train import (
    L2_GRID,
    POWERS_V2,
    SceneCells,
    cell_scores,
    choose,
    image_cells,
    train_nested,
)
from lmpath.simulation.prior_scores import rank_score

N = len(FEATURE_NAMES)


def _cells(name: str, seed: int, signal: float = 1.0, n: int = 1500) -> SceneCells:
    """Cells whose targets sit where feature 0 is high (``signal`` 0: nowhere in particular)."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, N))
    near = (signal * x[:, 0] + (1 - signal) * rng.normal(size=n)) > 1.2
    d = np.where(near, rng.uniform(0, 4, n), rng.uniform(6, 40, n))
    at = np.nonzero(d <= 1.0)[0]
    return SceneCells(name, x, d, at, x, d)


def test_cell_scores_rank_is_mapscores_on_the_cells() -> None:
    c = _cells("s", 0)
    p = np.random.default_rng(3).random(len(c.d))
    p[c.at[:3]] = p[c.at[3]]  # ties among the targets' cells
    lift, rank = cell_scores(p, c)
    # the same cells laid out as a one-row image, every target at its own cell
    want = rank_score(p[None], np.ones((1, len(p)), bool), np.column_stack([0 * c.at, c.at]))
    assert rank == pytest.approx(want)
    assert lift == pytest.approx(p[c.d <= 3.0].mean() / p.mean())


def test_inner_folds_choose_a_penalty_and_a_sharper_power_for_a_clean_signal() -> None:
    cells = [_cells(f"s{i}", i) for i in range(4)]
    l2, power, table = choose(cells)
    assert set(table) == set(L2_GRID) and l2 in L2_GRID
    assert power in POWERS_V2 and power > 1.0  # a clean, shared signal is worth sharpening
    assert table[l2][0] == max(v[0] for v in table.values())  # the best inner rank won
    assert table[l2][0] > 0.5


def test_inner_folds_do_not_sharpen_a_signal_the_other_scenes_do_not_share() -> None:
    cells = [_cells(f"s{i}", i, signal=0.0) for i in range(4)]
    _, power, table = choose(cells)
    assert power <= 2.0, table  # no shared signal: little or no sharpening
    assert all(abs(v[0]) < 0.15 for v in table.values())


def test_train_records_version_penalty_and_scenes_and_is_deterministic() -> None:
    cells = [_cells(f"s{i}", i) for i in range(3)]
    a, b = train_nested(cells), train_nested(cells)
    assert a.version == 2 and a.l2 in L2_GRID and a.trained_on == ("s0", "s1", "s2")
    assert np.array_equal(a.coef, b.coef) and a.power == b.power


def test_with_two_scenes_there_are_no_inner_folds_and_version_one_rules_apply() -> None:
    l2, power, table = choose([_cells("a", 0), _cells("b", 1)])
    assert table == {} and l2 == 1.0 and power in (1.0, 2.0, 3.0, 4.0)


def test_a_version_one_file_still_loads_and_maps_the_same(tmp_path: Path) -> None:
    """Files of the third session have no ``version`` or ``l2`` array: read as version 1."""
    coef = np.linspace(-1, 1, N)
    path = tmp_path / "v1.npz"
    np.savez(
        path,
        features=np.array(FEATURE_NAMES),
        mean=np.zeros(N),
        scale=np.ones(N),
        coef=coef,
        intercept=np.array(0.3),
        power=np.array(4.0),
        radius_m=np.array(5.0),
        trained_on=np.array(["a"], dtype=str),
    )
    old = read_context_model(path)
    assert old.version == 1 and old.l2 == 0.0 and old.power == 4.0
    same = ContextModel(np.zeros(N), np.ones(N), coef, 0.3, power=4.0, version=2, l2=30.0)
    img = np.random.default_rng(0).integers(0, 255, (60, 50, 3), dtype=np.uint8)
    assert np.array_equal(context_map(img, 0.5, old), context_map(img, 0.5, same))
    back = read_context_model(same.save(tmp_path / "v2.npz"))
    assert back.version == 2 and back.l2 == 30.0


def test_a_file_of_an_unknown_version_is_a_typed_error_naming_it(tmp_path: Path) -> None:
    m = ContextModel(np.zeros(N), np.ones(N), np.zeros(N), 0.0)
    path = m.save(tmp_path / "future.npz")
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["version"] = np.array(max(VERSIONS) + 1)
    np.savez(path, **arrays)
    with pytest.raises(SegmentationError, match=rf"future\.npz.*version {max(VERSIONS) + 1}"):
        read_context_model(path)


def test_image_cells_are_the_scene_cells_of_any_image_and_targets() -> None:
    from types import SimpleNamespace

    from lmpath.prior.context_train import scene_cells

    rng = np.random.default_rng(5)
    img = rng.integers(0, 256, (90, 70, 3)).astype(np.uint8)
    mask = np.zeros((90, 70), bool)
    mask[5:80, 3:66] = True
    targets = np.array([[10, 10], [40, 33], [79, 65]])
    scene = SimpleNamespace(
        gsd_m=0.25, images={"context": SimpleNamespace(data=img)}, mask=mask, targets_rc=targets
    )
    x, d, at = image_cells(img, 0.25, mask, targets)
    for a, b in zip((x, d, at), scene_cells(scene, with_targets=True), strict=True):  # type: ignore[call-overload]
        np.testing.assert_array_equal(a, b)
    # 4 x 4-pixel cells with more than half their pixels in the mask
    assert len(x) == 19 * 15 and x.shape[1] == N  # cell rows 1-19, cols 1-15
    assert at.tolist() == [16, 142]  # (79, 65) lies in column 16, half outside: not a cell
    assert d.min() < 0.5 and d.max() > 10.0
