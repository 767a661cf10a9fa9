"""SAM 3 (Hugging Face transformers) as a segmenter; this module holds the model-weight I/O.

Each window is encoded once (``get_vision_features``) and the encoding serves every label; each
label's text is encoded once per segmenter (``get_text_features``) and reused for every window.
Windows go through the model in batches, in half precision on a GPU. Preprocessing is done here
with torch (the transformers processor would need torchvision): resize to the model's input size,
scale to [0, 1], normalise with the processor's mean and std.

A label's mask is the union of the instances whose score ``sigmoid(logit) * sigmoid(presence)``
exceeds ``score_threshold``, each binarised at ``mask_threshold`` after resizing back to the
window's pixels: a binary mask per window, which the window averaging turns soft.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from lmpath.errors import SegmentationError, require
from lmpath.params import PriorParams
from lmpath.prior.base import PromptedBackend, blank_masks, segmenters
from lmpath.prior.preprocess import pixel_batch, resize_probs

log = logging.getLogger("lmpath")

DEFAULT_MODEL = "facebook/sam3"
TEXT_LENGTH = 32  # what Sam3Processor pads prompts to


class Sam3Segmenter(PromptedBackend):
    """Text-prompted SAM 3 segmentation of windows.

    Parameters
    ----------
    model
        A ``transformers.Sam3Model`` (any size; tests use a tiny random one).
    tokenizer
        The matching tokenizer (called with a list of prompts, returns ``input_ids`` and
        ``attention_mask`` tensors).
    score_threshold, mask_threshold
        Instance score and mask-probability cut-offs.
    batch_size
        Windows per forward pass.
    device
        ``"cuda"``, ``"cpu"``...; None picks CUDA when present.
    half
        fp16 weights and inputs; None means "on CUDA only".
    image_mean, image_std
        Per-channel normalisation of [0, 1] pixels.
    """

    name = "sam3"

    def __init__(
        self,
        model: Any,
        tokenizer: Any,
        *,
        score_threshold: float = 0.3,
        mask_threshold: float = 0.5,
        batch_size: int = 4,
        device: str | None = None,
        half: bool | None = None,
        image_mean: Sequence[float] = (0.5, 0.5, 0.5),
        image_std: Sequence[float] = (0.5, 0.5, 0.5),
    ) -> None:
        torch: Any = require("torch", extra="sam3")
        if not 0 <= score_threshold <= 1 or not 0 <= mask_threshold <= 1:
            raise SegmentationError("score_threshold and mask_threshold must be in [0, 1]")
        if batch_size < 1:
            raise SegmentationError(f"batch_size must be >= 1, got {batch_size}")
        self._torch = torch
        self.device = device or ("cuda" if torch.cuda.is_available() else "cpu")
        self.half = self.device.startswith("cuda") if half is None else half
        self.dtype = torch.float16 if self.half else torch.float32
        self.model = model.to(device=self.device, dtype=self.dtype).eval()
        self.tokenizer = tokenizer
        self.score_threshold = score_threshold
        self.mask_threshold = mask_threshold
        self.batch_size = batch_size
        self.image_size = _input_size(model.config)
        self.image_mean = tuple(image_mean)
        self.image_std = tuple(image_std)
        self._text_cache: dict[str, tuple[Any, Any, Any]] = {}
        self.vision_encodings = 0  # windows encoded so far (for tests and benchmarks)
        self.text_encodings = 0

    def segment_batch(
        self, windows: Sequence[np.ndarray], labels: Sequence[str]
    ) -> list[np.ndarray]:
        """Masks for several windows, each encoded once for all labels."""
        torch = self._torch
        out = blank_masks(windows, labels)
        if not windows or not labels:
            return out
        with torch.inference_mode():
            for start in range(0, len(windows), self.batch_size):
                chunk = windows[start : start + self.batch_size]
                vision = self.model.get_vision_features(pixel_values=self.pixel_values(chunk))
                self.vision_encodings += len(chunk)
                for li, label in enumerate(labels):
                    result = self._decode(vision, label, len(chunk))
                    for bi, w in enumerate(chunk):
                        out[start + bi][li] = self.window_mask(result, bi, w.shape[:2])
        return out

    def pixel_values(self, windows: Sequence[np.ndarray]) -> Any:
        """(B, 3, S, S) normalised model input on the device."""
        x = pixel_batch(self._torch, windows, self.image_size, self.image_mean, self.image_std)
        return x.to(device=self.device, dtype=self.dtype)

    def _text(self, label: str) -> tuple[Any, Any, Any]:
        if label not in self._text_cache:
            tok = self.tokenizer(
                [label], padding="max_length", max_length=TEXT_LENGTH, truncation=True,
                return_tensors="pt",
            )  # fmt: skip
            ids = tok["input_ids"].to(self.device)
            mask = tok["attention_mask"].to(self.device)
            feats = self.model.get_text_features(input_ids=ids, attention_mask=mask)
            self.text_encodings += 1
            self._text_cache[label] = (feats.last_hidden_state, feats.pooler_output, mask)
        return self._text_cache[label]

    def _decode(self, vision: Any, label: str, batch: int) -> Any:
        from transformers.modeling_outputs import BaseModelOutputWithPooling

        hidden, pooled, mask = self._text(label)
        text = BaseModelOutputWithPooling(
            last_hidden_state=hidden.expand(batch, -1, -1),
            pooler_output=pooled.expand(batch, -1, -1),
        )
        return self.model(
            vision_embeds=vision, text_embeds=text, attention_mask=mask.expand(batch, -1)
        )

    def window_mask(self, outputs: Any, row: int, shape: tuple[int, int]) -> np.ndarray:
        """Union of the kept instances of batch row ``row``, resized to ``shape``, binarised."""
        torch = self._torch
        scores = outputs.pred_logits[row].float().sigmoid()
        if getattr(outputs, "presence_logits", None) is not None:
            scores = scores * outputs.presence_logits[row].float().sigmoid()
        keep = scores > self.score_threshold
        if not bool(keep.any()):
            return np.zeros(shape, np.float32)
        probs = resize_probs(torch, outputs.pred_masks[row][keep].float().sigmoid(), shape)
        union = (probs > self.mask_threshold).any(dim=0)
        return union.cpu().numpy().astype(np.float32)


def _input_size(config: Any) -> int:
    vision = getattr(config, "vision_config", None)
    backbone = getattr(vision, "backbone_config", None)
    size: Any = getattr(backbone, "image_size", None) or getattr(vision, "image_size", None) or 1008
    return int(size[0] if isinstance(size, (list, tuple)) else size)


def _normalisation(folder: Path | None) -> tuple[list[float], list[float]]:
    """Mean and std from a saved processor config, else SAM 3's (0.5, 0.5)."""
    mean, std = [0.5, 0.5, 0.5], [0.5, 0.5, 0.5]
    if folder is None:
        return mean, std
    for name in ("preprocessor_config.json", "processor_config.json"):
        p = folder / name
        if p.is_file():
            cfg = json.loads(p.read_text(encoding="utf-8"))
            cfg = cfg.get("image_processor", cfg)
            return list(cfg.get("image_mean", mean)), list(cfg.get("image_std", std))
    return mean, std


def load_sam3(
    model: str | Path = DEFAULT_MODEL,
    *,
    score_threshold: float = 0.3,
    mask_threshold: float = 0.5,
    batch_size: int = 4,
    device: str | None = None,
) -> Sam3Segmenter:
    """A :class:`Sam3Segmenter` from a local folder (offline) or a hub id (gated: needs access).

    Raises
    ------
    MissingDependencyError
        transformers or torch is not installed.
    SegmentationError
        The weights cannot be loaded (missing folder files, no hub access).
    """
    tf: Any = require("transformers", extra="sam3")
    folder = Path(model).expanduser()
    local = folder.is_dir()
    source = str(folder) if local else str(model)
    try:
        net = tf.Sam3Model.from_pretrained(source, local_files_only=local)
        tok = tf.AutoTokenizer.from_pretrained(source, local_files_only=local)
    except (OSError, ValueError) as exc:
        hint = (
            "" if local else
            f"; {DEFAULT_MODEL} is gated: accept its licence on the Hugging Face hub and log in "
            "(hf auth login), or pass a local folder"
        )  # fmt: skip
        raise SegmentationError(f"cannot load SAM 3 from {source!r}: {exc}{hint}") from None
    mean, std = _normalisation(folder if local else None)
    log.info("sam3: loaded %s", source)
    return Sam3Segmenter(
        net, tok, score_threshold=score_threshold, mask_threshold=mask_threshold,
        batch_size=batch_size, device=device, image_mean=mean, image_std=std,
    )  # fmt: skip


@segmenters.register("sam3")
def _make_sam3(params: PriorParams, gsd_m: float | None = None) -> Sam3Segmenter:
    return load_sam3(
        params.model or DEFAULT_MODEL,
        score_threshold=params.score_threshold,
        mask_threshold=params.mask_threshold,
        batch_size=params.batch_size,
        device=params.device,
    )
