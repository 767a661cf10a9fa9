from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import ConfigError, SegmentationError
from lmpath.params import PriorParams
from lmpath.prior import build_prior
from lmpath.prior.objects import fuse_evidence, object_evidence

from .helpers import labelset, utm_image


def _lot(gsd: float) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """40 x 40 m of grey asphalt with three 4.5 x 1.8 m cars and one 30 m long white kerb line."""
    n = round(40 / gsd)
    rng = np.random.default_rng(0)
    img = np.clip(rng.normal(110, 4, (n, n, 3)), 0, 255).astype(np.uint8)
    centres = [(8.0, 8.0), (20.0, 30.0), (32.0, 14.0)]
    colours = [(200, 30, 30), (20, 30, 160), (235, 235, 235)]
    for (y, x), c in zip(centres, colours, strict=True):
        r0, r1 = round((y - 0.9) / gsd), round((y + 0.9) / gsd)
        c0, c1 = round((x - 2.25) / gsd), round((x + 2.25) / gsd)
        img[r0:r1, c0:c1] = c
    img[round(26 / gsd) : round(26.3 / gsd) + 1, round(5 / gsd) : round(35 / gsd)] = 240
    return img, [(round(y / gsd), round(x / gsd)) for y, x in centres]


@pytest.mark.parametrize("gsd", [0.05, 0.25, 0.5])
def test_cars_are_found_and_a_long_line_is_not_at_any_gsd(gsd: float) -> None:
    img, centres = _lot(gsd)
    ev, n = object_evidence(img, gsd, (4.5, 1.8))
    assert n == 3
    line = ev[round(26.1 / gsd), round(10 / gsd) : round(16 / gsd)]
    for r, c in centres:
        assert ev[r, c] > 0.1 and ev[r, c] > 5 * float(line.max())  # the kerb is 30 m long
    assert float(ev[round(2 / gsd), round(36 / gsd)]) < 1e-6
    soft, _ = object_evidence(img, gsd, (4.5, 1.8), sharpness=1.0)
    for r, c in centres:
        assert soft[r, c] > 0.5  # unsharpened, every car is at least half the strongest


def test_a_larger_object_weighs_less_with_larger() -> None:
    """A 1.5 m crate beside a 0.6 m person: plain, its corners outscore the person; with
    ``larger`` (its score at 2.5 x the person's size subtracted) the person wins."""
    gsd = 0.05
    img = np.full((300, 300, 3), 110, np.uint8)
    img[50:62, 50:62] = 30  # a person, 0.6 m
    img[185:215, 185:215] = 30  # a 1.5 m crate
    person, crate = (slice(45, 68), slice(45, 68)), (slice(175, 225), slice(175, 225))
    plain, _ = object_evidence(img, gsd, (0.6, 0.6), sharpness=1.0, larger=0.0)
    pen, _ = object_evidence(img, gsd, (0.6, 0.6), sharpness=1.0, larger=1.0)
    assert float(plain[crate].max()) > float(plain[person].max()) + 0.2
    assert float(pen[person].max()) > float(pen[crate].max()) + 0.3


def test_a_plain_image_has_no_objects() -> None:
    ev, n = object_evidence(np.full((50, 50, 3), 90, np.uint8), 0.3, (4.5, 1.8))
    assert n == 0 and not ev.any()


def test_fusion_keeps_a_distribution_and_favours_objects_on_context() -> None:
    mask = np.ones((2, 3), bool)
    ctx = np.array([[0.3, 0.3, 0.0], [0.2, 0.2, 0.0]], np.float32)
    ev = np.array([[1.0, 0.0, 1.0], [0.0, 0.0, 0.0]], np.float32)
    out = fuse_evidence(ctx, ev, mask, 0.5)
    assert abs(float(out.sum()) - 1.0) < 1e-6
    assert out[0, 0] > out[0, 1] and out[0, 0] > out[0, 2] > 0  # off-context evidence weighs less
    np.testing.assert_allclose(fuse_evidence(ctx, ev, mask, 0.0), ctx)
    with pytest.raises(SegmentationError, match="weight"):
        fuse_evidence(ctx, ev, mask, 1.5)


def test_build_prior_records_the_evidence_and_raises_mass_on_the_cars() -> None:
    gsd = 0.25
    data, centres = _lot(gsd)
    image = utm_image(*data.shape[:2], gsd=gsd).with_data(data)
    labels = labelset("parking lot", "road")
    labels = type(labels)("car", labels.labels, "test")
    plain = build_prior(image, labels, PriorParams())
    with_ev = build_prior(image, labels, PriorParams(target_evidence=0.5))
    assert plain.evidence == {}
    assert with_ev.evidence["source"] == "objects" and with_ev.evidence["objects"] == 3
    assert with_ev.evidence["size_m"] == [4.5, 1.8] and with_ev.evidence["weight"] == 0.5
    at = [(r, c) for r, c in centres]
    p0 = np.mean([plain.heatmap.data[r, c] for r, c in at])
    p1 = np.mean([with_ev.heatmap.data[r, c] for r, c in at])
    assert p1 > 3 * p0
    assert abs(float(with_ev.heatmap.data.sum(dtype=np.float64)) - 1.0) < 1e-4


def test_an_unknown_target_size_is_a_warning_not_an_error() -> None:
    image = utm_image(40, 40, gsd=0.5)
    labels = type(labelset("road"))("volcano", labelset("road").labels, "test")
    prior = build_prior(image, labels, PriorParams(target_evidence=0.3))
    assert prior.evidence["source"] is None
    assert any("no known size" in w for w in prior.warnings)


def test_the_weight_is_checked() -> None:
    with pytest.raises(ConfigError, match="target_evidence"):
        PriorParams(target_evidence=2.0)
