"""Distance-ring densities: they integrate to 1, hold the published shares, and fuse with context."""

from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import ConfigError
from lmpath.subjects.ring import (
    RING_SHARES,
    DistanceRing,
    fence_mass,
    fuse_ring,
    ring_density,
    ring_grid,
)

RING = DistanceRing((0.6, 1.8, 3.2, 9.9), source="test")


def _radial_mass(model: str, r_max_m: float, step: float = 1.0) -> float:
    r = np.arange(step / 2, r_max_m, step)
    return float((ring_density(r, RING, model) * 2 * np.pi * r).sum() * step)


@pytest.mark.parametrize("model", ["rings", "lognormal"])
def test_density_integrates_to_one(model: str) -> None:
    assert _radial_mass(model, 400_000.0, 2.0) == pytest.approx(1.0, abs=0.01)


def test_rings_hold_the_published_shares() -> None:
    edges = RING.edges_m
    for k, share in enumerate(RING_SHARES):
        r = np.arange(edges[k] + 0.25, edges[k + 1], 0.5)
        mass = float((ring_density(r, RING, "rings") * 2 * np.pi * r).sum() * 0.5)
        assert mass == pytest.approx(share, rel=1e-3)
    assert ring_density(np.array([2 * 9900.0 + 1]), RING, "rings")[0] == 0


def test_lognormal_fit_puts_half_the_mass_near_the_median() -> None:
    mu, sigma = RING.lognormal()
    assert 1000.0 < np.exp(mu) < 2500.0 and 0.5 < sigma < 2.0
    assert _radial_mass("lognormal", 1800.0) == pytest.approx(0.5, abs=0.08)


def test_bad_rings_and_models_are_config_errors() -> None:
    with pytest.raises(ConfigError, match="increase"):
        DistanceRing((1.0, 0.5, 2.0, 3.0))
    with pytest.raises(ConfigError, match="four positive"):
        DistanceRing((0.0, 0.5, 2.0, 3.0))
    with pytest.raises(ConfigError, match="rings, lognormal"):
        ring_density(np.ones(2), RING, "gaussian")


def test_ring_grid_distances_and_fence_mass() -> None:
    from affine import Affine

    t = Affine(10.0, 0, 0.0, 0, -10.0, 1000.0)  # 100 x 100 cells of 10 m
    d = ring_grid((100, 100), t, (500.0, 500.0))
    assert d.min() == pytest.approx(np.hypot(5, 5))
    dens = ring_density(d, RING, "rings")
    # a 1 km square around the IPP holds between the disc of 500 m and the disc of 707 m
    held = fence_mass(dens, np.ones((100, 100), bool), 100.0)
    inner = 0.25 * (500.0 / 600.0) ** 2
    assert inner < held < 0.25 + 0.25 * (707 - 600) / 1200 * 2


def test_fusion_multiplies_hedges_and_falls_back() -> None:
    mask = np.array([[True, True, True, False]])
    ring = np.array([[4.0, 2.0, 2.0, 9.0]])
    ctx = np.array([[0.0, 3.0, 1.0, 5.0]])
    full = fuse_ring(ring, ctx, mask)
    assert full.ravel().tolist() == pytest.approx([0.0, 0.75, 0.25, 0.0])
    half = fuse_ring(ring, ctx, mask, context_weight=0.5)
    assert half[0, 0] > 0 and half.sum() == pytest.approx(1.0)
    # context zero wherever the ring is not: the ring alone
    alone = fuse_ring(np.array([[1.0, 0.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 1.0, 1.0]]), mask)
    assert alone.ravel().tolist() == pytest.approx([1.0, 0.0, 0.0, 0.0])
    # no ring mass inside the area: uniform over it
    flat = fuse_ring(np.array([[0.0, 0.0, 0.0, 1.0]]), None, mask)
    assert flat.ravel().tolist() == pytest.approx([1 / 3, 1 / 3, 1 / 3, 0.0])
    with pytest.raises(ConfigError):
        fuse_ring(ring, ctx, mask, context_weight=1.5)
