from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from lmpath.errors import SegmentationError
from lmpath.params import PriorParams

torch = pytest.importorskip("torch", reason="the SAM 3 backend needs torch (lmpath[sam3])")
pytest.importorskip("transformers", reason="the SAM 3 backend needs transformers (lmpath[sam3])")

from lmpath.prior import build_prior, segmenters  # noqa: E402
from lmpath.prior.sam3_model import Sam3Segmenter, load_sam3  # noqa: E402

from .helpers import (  # noqa: E402
    assert_prior_invariants,
    assert_segmenter_contract,
    labelset,
    utm_image,
)
from .tiny_sam3 import tiny_sam3, tiny_tokenizer  # noqa: E402

CHANNEL = {"red": 0, "green": 1, "blue": 2}
TOKEN = {"red": 6, "green": 7, "blue": 8}


class FakeSam3:
    """Stands in for Sam3Model with known answers: the mask of label C is 'channel C is bright'.

    Query 0 carries that mask with a high score; query 1 covers everything but scores 0.2, so the
    score threshold must drop it. Masks come at 16 x 16, a quarter of the 64 px input.
    """

    def __init__(self) -> None:
        self.config = SimpleNamespace(vision_config=SimpleNamespace(image_size=64))
        self.vision_calls: list[int] = []

    def to(self, **kwargs: Any) -> FakeSam3:
        return self

    def eval(self) -> FakeSam3:
        return self

    def get_vision_features(self, pixel_values: Any) -> Any:
        self.vision_calls.append(int(pixel_values.shape[0]))
        return SimpleNamespace(pixels=pixel_values)

    def get_text_features(self, input_ids: Any, attention_mask: Any) -> Any:
        return SimpleNamespace(
            last_hidden_state=input_ids[:, :, None].float(),
            pooler_output=input_ids[:, :, None].float(),
        )

    def __call__(self, vision_embeds: Any, text_embeds: Any, attention_mask: Any) -> Any:
        px = vision_embeds.pixels  # (B, 3, 64, 64), normalised to [-1, 1]
        b = px.shape[0]
        token = int(text_embeds.pooler_output[0, 0, 0])
        channel = {v: CHANNEL[k] for k, v in TOKEN.items()}[token]
        small = torch.nn.functional.avg_pool2d(px[:, channel : channel + 1], 4)[:, 0]  # (B, 16, 16)
        masks = torch.stack([torch.where(small > 0, 10.0, -10.0), torch.full_like(small, 10.0)], 1)
        logits = torch.tensor([[4.0, -1.386]]).expand(b, -1)  # sigmoid: 0.98 and 0.2
        return SimpleNamespace(
            pred_masks=masks, pred_logits=logits, presence_logits=torch.full((b, 1), 6.0)
        )


def _fake_tokenizer(texts: list[str], **kwargs: Any) -> dict[str, Any]:
    ids = torch.tensor([[TOKEN[t]] + [0] * 31 for t in texts])
    return {"input_ids": ids, "attention_mask": (ids > 0).long()}


def _square_window(h: int, w: int, box: tuple[int, int, int, int], channel: int) -> np.ndarray:
    win = np.zeros((h, w, 3), np.uint8)
    r0, r1, c0, c1 = box
    win[r0:r1, c0:c1, channel] = 255
    return win


def test_masks_are_mapped_back_to_each_windows_pixels() -> None:
    fake = FakeSam3()
    seg = Sam3Segmenter(fake, _fake_tokenizer, batch_size=2, device="cpu")
    boxes = [(0, 20, 0, 30), (20, 40, 30, 60), (8, 32, 12, 48)]
    wins = [_square_window(40, 60, b, 0) for b in boxes]  # non-square: 40 x 60 px
    wins[2][..., 1] = 255  # window 2 is all green as well
    out = seg.segment_batch(wins, ["red", "green"])
    assert fake.vision_calls == [2, 1]  # batches of two, each window encoded once
    for (r0, r1, c0, c1), m in zip(boxes, out, strict=True):
        truth = np.zeros((40, 60), bool)
        truth[r0:r1, c0:c1] = True
        red = m[0] > 0.5
        assert (red & truth).sum() / (red | truth).sum() > 0.85
        assert set(np.unique(m)) <= {0.0, 1.0}
    assert out[2][1].all() and not out[0][1].any()


def test_score_threshold_drops_instances_and_mask_threshold_applies() -> None:
    win = _square_window(32, 32, (0, 16, 0, 16), 2)
    loose = Sam3Segmenter(FakeSam3(), _fake_tokenizer, score_threshold=0.1, device="cpu")
    assert loose.segment(win, ["blue"]).all()  # the low-score everything-query is kept
    strict = Sam3Segmenter(FakeSam3(), _fake_tokenizer, score_threshold=0.99, device="cpu")
    assert not strict.segment(win, ["blue"]).any()
    with pytest.raises(SegmentationError, match="threshold"):
        Sam3Segmenter(FakeSam3(), _fake_tokenizer, mask_threshold=1.5, device="cpu")


def test_build_prior_with_batched_sam3_puts_mass_on_the_right_pixels() -> None:
    img = utm_image(60, 80)
    data = np.zeros_like(img.data)
    data[10:30, 40:70, 0] = 255
    img = img.with_data(data)
    seg = Sam3Segmenter(FakeSam3(), _fake_tokenizer, batch_size=3, device="cpu")
    prior = build_prior(img, labelset("red"), PriorParams(window_m=30.0), segmenter=seg)
    inside = prior.heatmap.data[10:30, 40:70].sum(dtype=np.float64)
    assert inside > 0.9
    assert seg.vision_encodings == prior.n_windows
    assert_prior_invariants(prior, np.ones((60, 80), bool), 1)


@pytest.fixture(scope="module")
def tiny() -> Sam3Segmenter:
    return Sam3Segmenter(tiny_sam3(), tiny_tokenizer(), score_threshold=0.0, device="cpu")


def test_tiny_model_forward_shapes_and_one_encoding_per_window(tiny: Sam3Segmenter) -> None:
    rng = np.random.default_rng(0)
    win = rng.integers(0, 256, (50, 70, 3), dtype=np.uint8)
    before_v, before_t = tiny.vision_encodings, tiny.text_encodings
    masks = assert_segmenter_contract(tiny, win, ["road", "parking lot", "grass"])
    assert set(np.unique(masks)) <= {0.0, 1.0}
    # contract: 3 calls on one window (3 vision encodings); each label's text encoded once only
    assert tiny.vision_encodings - before_v == 3
    assert tiny.text_encodings - before_t == 3
    assert tiny.pixel_values([win]).shape == (1, 3, 56, 56)


def test_tiny_model_saved_folder_loads_offline(tmp_path: Path) -> None:
    tiny_sam3(seed=1).save_pretrained(tmp_path)
    tiny_tokenizer().save_pretrained(tmp_path)
    (tmp_path / "preprocessor_config.json").write_text(
        '{"image_mean": [0.4, 0.5, 0.6], "image_std": [0.2, 0.25, 0.3]}', encoding="utf-8"
    )
    seg = load_sam3(tmp_path, score_threshold=0.2, device="cpu")
    assert seg.score_threshold == 0.2 and seg.image_size == 56
    assert seg.image_mean == pytest.approx((0.4, 0.5, 0.6))
    out = seg.segment(np.zeros((20, 20, 3), np.uint8), ["road"])
    assert out.shape == (1, 20, 20)
    via_registry = segmenters.create(
        "sam3", PriorParams(segmenter="sam3", model=str(tmp_path), device="cpu")
    )
    assert isinstance(via_registry, Sam3Segmenter)


def test_a_folder_without_weights_is_a_typed_error(tmp_path: Path) -> None:
    with pytest.raises(SegmentationError, match="cannot load SAM 3"):
        load_sam3(tmp_path, device="cpu")


@pytest.mark.gpu
def test_tiny_model_on_cuda_in_half_precision() -> None:
    if not torch.cuda.is_available():
        pytest.skip("no CUDA device")
    seg = Sam3Segmenter(tiny_sam3(), tiny_tokenizer(), score_threshold=0.0)
    assert seg.device == "cuda" and seg.half
    out = seg.segment_batch([np.zeros((30, 40, 3), np.uint8)] * 3, ["road", "grass"])
    assert [m.shape for m in out] == [(2, 30, 40)] * 3


def test_workers_are_ignored_for_an_in_process_model(caplog: pytest.LogCaptureFixture) -> None:
    img = utm_image(30, 30)
    seg = Sam3Segmenter(FakeSam3(), _fake_tokenizer, device="cpu")
    with caplog.at_level("WARNING", logger="lmpath"):
        prior = build_prior(
            img, labelset("red"), PriorParams(window_m=20.0, workers=2), segmenter=seg
        )
    assert "ignoring workers = 2" in caplog.text
    assert seg.vision_encodings == prior.n_windows  # ran here, not in a pool
