"""Window preprocessing for the transformers backends, in torch (no torchvision needed)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def pixel_batch(
    torch: Any,
    windows: Sequence[np.ndarray],
    size: int,
    mean: Sequence[float],
    std: Sequence[float],
) -> Any:
    """(B, 3, size, size) float32: each window resized (bilinear, antialiased), in [0, 1], normalised."""
    f = torch.nn.functional
    batch = []
    for w in windows:
        t = torch.from_numpy(np.ascontiguousarray(w)).permute(2, 0, 1)[None].float() / 255.0
        batch.append(f.interpolate(t, size=(size, size), mode="bilinear", antialias=True))
    m = torch.tensor(mean, dtype=torch.float32).view(1, 3, 1, 1)
    s = torch.tensor(std, dtype=torch.float32).view(1, 3, 1, 1)
    return (torch.cat(batch) - m) / s


def resize_probs(torch: Any, probs: Any, shape: tuple[int, int]) -> Any:
    """(N, h0, w0) probabilities resized bilinearly to (N, *shape)."""
    return torch.nn.functional.interpolate(
        probs[None].float(), size=shape, mode="bilinear", align_corners=False
    )[0]
