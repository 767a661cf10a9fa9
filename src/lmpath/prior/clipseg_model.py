"""CLIPSeg (Hugging Face transformers) as a segmenter; this module holds the model-weight I/O.

A lighter, openly licensed alternative to SAM 3 (``CIDAS/clipseg-rd64-refined``, ~600 MB). Each
window goes through the CLIP vision encoder once; its activations serve every label through the
small decoder, conditioned on each label's text embedding (computed once per label). The masks are
soft: the decoder's per-pixel probabilities, resized back to the window.
"""

from __future__ import annotations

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

DEFAULT_MODEL = "CIDAS/clipseg-rd64-refined"
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


class ClipSegSegmenter(PromptedBackend):
    """Text-prompted CLIPSeg segmentation of windows (soft masks).

    Parameters
    ----------
    model
        A ``transformers.CLIPSegForImageSegmentation``.
    tokenizer
        The matching tokenizer.
    batch_size, device
        Windows per forward pass; ``"cuda"``/``"cpu"`` (None: CUDA when present).
    """

    name = "clipseg"

    def __init__(
        self, model: Any, tokenizer: Any, *, batch_size: int = 8, device: str | None = None
    ) -> None:
        torch: Any = require("torch", extra="sam3")
        if batch_size < 1:
            raise SegmentationError(f"batch_size must be >= 1, got {batch_size}")
        self._torch = torch
        self.device = device or ("cuda" if torch.cuda.is_available() else "cpu")
        self.model = model.to(self.device).eval()
        self.tokenizer = tokenizer
        self.batch_size = batch_size
        self.image_size = int(model.config.vision_config.image_size)
        self._text: dict[str, Any] = {}
        self.vision_encodings = 0

    def segment_batch(
        self, windows: Sequence[np.ndarray], labels: Sequence[str]
    ) -> list[np.ndarray]:
        """Masks for several windows, each encoded once for all labels."""
        torch = self._torch
        out = blank_masks(windows, labels)
        with torch.inference_mode():
            for start in range(0, len(windows) if labels else 0, self.batch_size):
                chunk = windows[start : start + self.batch_size]
                px = pixel_batch(torch, chunk, self.image_size, IMAGENET_MEAN, IMAGENET_STD)
                vision = self.model.clip.get_image_features(
                    pixel_values=px.to(self.device), output_hidden_states=True
                )
                self.vision_encodings += len(chunk)
                acts = [vision.hidden_states[i + 1] for i in self.model.extract_layers]
                for li, label in enumerate(labels):
                    cond = self._embedding(label).expand(len(chunk), -1)
                    logits = self.model.decoder(acts, cond).logits.reshape(
                        len(chunk), *px.shape[2:]
                    )
                    for bi, w in enumerate(chunk):
                        probs = resize_probs(torch, logits[bi : bi + 1].sigmoid(), w.shape[:2])[0]
                        out[start + bi][li] = probs.clamp(0, 1).cpu().numpy()
        return out

    def _embedding(self, label: str) -> Any:
        if label not in self._text:
            tok = self.tokenizer([label], padding=True, return_tensors="pt")
            ids, mask = tok["input_ids"].to(self.device), tok["attention_mask"].to(self.device)
            self._text[label] = self.model.clip.get_text_features(
                ids, attention_mask=mask
            ).pooler_output
        return self._text[label]


def load_clipseg(
    model: str | Path = DEFAULT_MODEL, *, batch_size: int = 8, device: str | None = None
) -> ClipSegSegmenter:
    """A :class:`ClipSegSegmenter` from a local folder (offline) or a hub id."""
    tf: Any = require("transformers", extra="sam3")
    folder = Path(model).expanduser()
    local = folder.is_dir()
    source = str(folder) if local else str(model)
    try:
        net = tf.CLIPSegForImageSegmentation.from_pretrained(source, local_files_only=local)
        tok = tf.AutoTokenizer.from_pretrained(source, local_files_only=local)
    except (OSError, ValueError) as exc:
        raise SegmentationError(f"cannot load CLIPSeg from {source!r}: {exc}") from None
    log.info("clipseg: loaded %s", source)
    return ClipSegSegmenter(net, tok, batch_size=batch_size, device=device)


@segmenters.register("clipseg")
def _make_clipseg(params: PriorParams, gsd_m: float | None = None) -> ClipSegSegmenter:
    return load_clipseg(
        params.model or DEFAULT_MODEL, batch_size=params.batch_size, device=params.device
    )
