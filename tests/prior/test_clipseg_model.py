from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from lmpath.errors import SegmentationError
from lmpath.params import PriorParams

torch = pytest.importorskip("torch", reason="the CLIPSeg backend needs torch")
pytest.importorskip("transformers", reason="the CLIPSeg backend needs transformers")

from lmpath.prior import segmenters  # noqa: E402
from lmpath.prior.clipseg_model import ClipSegSegmenter, load_clipseg  # noqa: E402
from lmpath.prior.preprocess import pixel_batch  # noqa: E402

from .helpers import assert_segmenter_contract  # noqa: E402
from .tiny_sam3 import VOCAB, tiny_tokenizer  # noqa: E402


def tiny_clipseg(seed: int = 0) -> Any:
    from transformers import CLIPSegConfig, CLIPSegForImageSegmentation

    text = {
        "vocab_size": len(VOCAB), "hidden_size": 32, "intermediate_size": 64, "num_hidden_layers": 2,
        "num_attention_heads": 2, "max_position_embeddings": 16,
        "bos_token_id": 0, "eos_token_id": 0, "pad_token_id": 0,
    }  # fmt: skip
    vision = {"image_size": 32, "patch_size": 8, "hidden_size": 32, "intermediate_size": 64,
              "num_hidden_layers": 3, "num_attention_heads": 2}  # fmt: skip
    cfg = CLIPSegConfig(
        text_config=text, vision_config=vision, projection_dim=16, extract_layers=[1, 2],
        reduce_dim=16, decoder_num_attention_heads=2, decoder_intermediate_size=32,
    )  # fmt: skip
    torch.manual_seed(seed)
    return CLIPSegForImageSegmentation(cfg).eval()


@pytest.fixture(scope="module")
def seg() -> ClipSegSegmenter:
    return ClipSegSegmenter(tiny_clipseg(), tiny_tokenizer(), batch_size=2, device="cpu")


def test_contract_soft_masks_and_one_encoding_per_window(seg: ClipSegSegmenter) -> None:
    rng = np.random.default_rng(0)
    win = rng.integers(0, 256, (24, 40, 3), dtype=np.uint8)
    before = seg.vision_encodings
    masks = assert_segmenter_contract(seg, win, ["road", "grass", "parking lot"])
    assert seg.vision_encodings - before == 3  # three calls, one encoding each
    assert len(np.unique(masks)) > 2  # soft, not binary
    wins = [win, win[::-1].copy(), win[:, ::-1].copy()]
    before = seg.vision_encodings
    out = seg.segment_batch(wins, ["road", "grass"])
    assert seg.vision_encodings - before == 3 and [m.shape for m in out] == [(2, 24, 40)] * 3


def test_shared_encoding_gives_the_models_own_answer(seg: ClipSegSegmenter) -> None:
    win = np.random.default_rng(1).integers(0, 256, (32, 32, 3), dtype=np.uint8)
    mine = seg.segment(win, ["grass"])[0]
    px = pixel_batch(torch, [win], 32, (0.485, 0.456, 0.406), (0.229, 0.224, 0.225))
    tok = seg.tokenizer(["grass"], padding=True, return_tensors="pt")
    with torch.no_grad():
        ref = seg.model(pixel_values=px, **tok).logits.sigmoid().reshape(32, 32).numpy()
    np.testing.assert_allclose(mine, ref, atol=1e-5)


def test_saved_folder_loads_offline(tmp_path: Path) -> None:
    tiny_clipseg(seed=2).save_pretrained(tmp_path)
    tiny_tokenizer().save_pretrained(tmp_path)
    loaded = segmenters.create(
        "clipseg", PriorParams(segmenter="clipseg", model=str(tmp_path), device="cpu")
    )
    assert isinstance(loaded, ClipSegSegmenter)
    assert loaded.segment(np.zeros((10, 12, 3), np.uint8), ["road"]).shape == (1, 10, 12)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(SegmentationError, match="cannot load CLIPSeg"):
        load_clipseg(empty, device="cpu")  # a folder: local files only, nothing downloads
