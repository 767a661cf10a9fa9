"""Version 3 of the context prior: the geometry features (vegetation half width and edge)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

from lmpath.prior.context_geometry import GEOMETRY_NAMES, edge_energy, half_width
from lmpath.prior.context_model import (
    FEATURE_NAMES,
    FEATURE_NAMES_V3,
    ContextModel,
    context_features,
    context_map,
    feature_names,
)

N, N3 = len(FEATURE_NAMES), len(FEATURE_NAMES_V3)
HW = FEATURE_NAMES_V3.index("vegetation_half_width")
EDGE = FEATURE_NAMES_V3.index("vegetation_edge@27m")
GRASS, ASPHALT = (70, 140, 50), (120, 120, 122)


def _verge(gsd: float, width_m: float, side_m: float = 80.0) -> np.ndarray:
    """A vertical grass strip ``width_m`` wide, centred, on asphalt."""
    n = round(side_m / gsd)
    img = np.empty((n, n, 3), np.uint8)
    img[:] = ASPHALT
    x = (np.arange(n) + 0.5) * gsd
    img[:, np.abs(x - side_m / 2) <= width_m / 2] = GRASS
    return img


def _noisy(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = rng.integers(0, 256, (90, 70, 3), dtype=np.uint8)
    a[:, 20:40] = (110, 112, 115)
    a[50:, :, 1] = 200
    return a


def test_versions_1_and_2_give_the_maps_they_gave_before_version_3() -> None:
    """Bit for bit: the digests were taken with the code before version 3 was added."""
    feats, _ = context_features(_noisy(7), 0.3)
    m = ContextModel(
        np.linspace(-1, 1, N), np.linspace(0.5, 2, N), np.linspace(2, -2, N), 0.3, power=3.0
    )
    p = context_map(_noisy(7), 0.3, m)
    assert hashlib.sha256(feats.tobytes()).hexdigest()[:16] == "7f133388fa6479b6"
    assert hashlib.sha256(p.tobytes()).hexdigest()[:16] == "8d8bc99e59035295"
    m2 = ContextModel(m.mean, m.scale, m.coef, m.intercept, power=3.0, version=2, l2=100.0)
    assert np.array_equal(context_map(_noisy(7), 0.3, m2), p)
    # version 3 appends its features: the first 17 are the same numbers
    f3, _ = context_features(_noisy(7), 0.3, 3)
    assert f3.shape[0] == N3 and np.array_equal(f3[:N], feats)
    assert feature_names(1) == feature_names(2) == FEATURE_NAMES
    assert FEATURE_NAMES_V3[N:] == GEOMETRY_NAMES


def test_a_version_3_model_round_trips_and_needs_its_features(tmp_path: Path) -> None:
    from lmpath.errors import SegmentationError
    from lmpath.prior.context_model import read_context_model

    coef = np.zeros(N3)
    coef[HW] = 1.0
    m = ContextModel(np.zeros(N3), np.ones(N3), coef, 0.0, version=3)
    back = read_context_model(m.save(tmp_path / "v3.npz"))
    assert back.version == 3
    img = _verge(0.25, 10.0)
    assert np.array_equal(context_map(img, 0.25, m), context_map(img, 0.25, back))
    with pytest.raises(SegmentationError, match="must be 19 finite"):
        ContextModel(np.zeros(N), np.ones(N), np.zeros(N), 0.0, version=3)


@pytest.mark.parametrize("width", [6, 7, 8, 15])
@pytest.mark.parametrize("cell_m", [0.5, 1.0, 2.0])
def test_the_half_width_of_a_road_of_known_width(width: int, cell_m: float) -> None:
    """A straight road ``width`` cells wide: every cell of it reads half its width in metres,
    within half a cell (odd widths round up), and 0 off it."""
    road = np.zeros((60, 60), bool)
    road[:, 20 : 20 + width] = True
    hw = half_width(road, cell_m)
    assert np.all(np.abs(hw[5:-5, 20 : 20 + width] - width * cell_m / 2) <= cell_m / 2)
    assert np.all(hw[~road] == 0)
    # a wide plaza next to it reads wider than the road
    road[20:50, 30:60] = True
    hw = half_width(road, cell_m)
    assert hw[35, 45] > width * cell_m / 2 + cell_m


@pytest.mark.parametrize("gsd", [0.03, 0.1, 0.3, 1.0])
def test_geometry_features_are_in_metres_at_any_gsd(gsd: float) -> None:
    """A 10 m grass verge on asphalt at 3 cm .. 1 m: half width 5 m, the edge at the same metres."""
    feats, k = context_features(_verge(gsd, 10.0), gsd, 3)
    cell_m = k * gsd
    row = feats[:, feats.shape[1] // 2]
    x = (np.arange(row.shape[1]) + 0.5) * cell_m
    centre = np.argmin(np.abs(x - 40.0))
    assert np.expm1(row[HW, centre]) == pytest.approx(5.0, abs=1.5 * cell_m)
    assert np.all(row[HW, np.abs(x - 40.0) > 10] == 0)  # asphalt: no vegetation
    # the edge energy: highest near the verge, low far from it, at the same place in metres
    edge = row[EDGE]
    assert edge[centre] > 2 * edge[np.argmin(np.abs(x - 5.0))]
    far = np.full((10, 10, 3), ASPHALT, np.uint8)
    assert context_features(far, 1.0, 3)[0][EDGE].max() == 0.0


def test_geometry_of_an_image_smaller_than_a_cell() -> None:
    img = np.full((5, 4, 3), GRASS, np.uint8)  # 15 x 12 cm at 3 cm: less than one 1 m cell
    feats, _ = context_features(img, 0.03, 3)
    assert feats.shape == (N3, 1, 1) and np.all(np.isfinite(feats))
    assert feats[EDGE, 0, 0] == 0.0 and feats[HW, 0, 0] > 0
    m = ContextModel(np.zeros(N3), np.ones(N3), np.linspace(-1, 1, N3), 0.0, version=3)
    assert context_map(img, 0.03, m).shape == (5, 4)


def test_geometry_ignores_a_car_sized_fill() -> None:
    """The leakage guard: a smooth car-sized patch of the surrounding colour, on grainy grass
    and on grainy asphalt 2 m from the verge, barely moves the geometry features."""
    gsd = 0.1
    rng = np.random.default_rng(0)
    img = _verge(gsd, 20.0).astype(np.float64)
    img = np.clip(img + rng.normal(0, 15, (*img.shape[:2], 1)), 0, 255).astype(np.uint8)
    filled = img.copy()
    filled[380:405, 400:460] = GRASS  # 2.5 x 6 m inside the grass (x 30-50 m), 4 m from its edge
    filled[500:525, 220:280] = ASPHALT  # on the asphalt, 2 m from the verge (x 30 m)
    a, _ = context_features(img, gsd, 3)
    b, _ = context_features(filled, gsd, 3)
    change_hw = np.abs(np.expm1(a[HW]) - np.expm1(b[HW])).max()
    assert change_hw <= 1.0  # metres, of a 10 m half width
    ea, eb = np.expm1(a[EDGE]), np.expm1(b[EDGE])
    assert np.abs(ea - eb).max() < 0.05 * ea.max()


def test_edge_energy_has_units_of_metres() -> None:
    """The same ramp sampled at 1 m and at 2 m cells gives the same energy per square metre."""
    x1 = np.tile(np.clip((np.arange(120) - 40) / 20.0, 0, 1), (40, 1))
    x2 = x1[::2, ::2]
    e1, e2 = edge_energy(x1, 1.0, 9.0), edge_energy(x2, 2.0, 9.0)
    assert e1[20, 50] == pytest.approx(1 / 400, rel=0.05)
    assert e2[10, 25] == pytest.approx(e1[20, 50], rel=0.1)


def test_version_3_trains_with_the_version_1_fit_on_its_19_features() -> None:
    """``train_cells(..., version=3)``: version 1's fit and power pick, over 19 features; a
    model whose targets sit on a verge's edge learns a positive edge weight."""
    from lmpath.prior.context_train import train_cells

    cells = []
    for gsd in (0.1, 0.25):
        f, k = context_features(_verge(gsd, 12.0), gsd, 3)
        x = f.reshape(N3, -1).T.astype(np.float64)
        cols = np.tile((np.arange(f.shape[2]) + 0.5) * k * gsd, f.shape[1])
        d = np.abs(np.abs(cols - 40.0) - 6.0)  # distance to the nearer verge edge (x 34, 46 m)
        cells.append((x, d))
    m = train_cells(cells, ("a", "b"), version=3)
    assert m.version == 3 and m.coef.shape == (N3,) and m.power in (1.0, 2.0, 3.0, 4.0)
    assert m.coef[EDGE] > 0
