"""The exploration prior: text-prompted segmentation over sliding windows, fused into a heatmap.

:func:`build_prior` is the pure heart (image + labels in, :class:`Prior` out); :func:`write_prior`
writes it. Segmenters sit behind :class:`Segmenter` and the :data:`segmenters` registry
(``default``: offline colour/texture/shape; ``learned``: an offline per-pixel network;
``sam3``: Hugging Face SAM 3; ``clipseg``; ``context``: a learned context prior from a model file).
"""

from __future__ import annotations

from lmpath.prior import clipseg_model as _clipseg  # noqa: F401  registers "clipseg" (lazy torch)
from lmpath.prior import context_model as _context  # noqa: F401  registers "context" (a model file)
from lmpath.prior import default as _default  # noqa: F401  registers "default"
from lmpath.prior import learned as _learned  # noqa: F401  registers "learned" (numpy weights)
from lmpath.prior import sam3_model as _sam3  # noqa: F401  registers "sam3" (imports torch lazily)
from lmpath.prior.base import Segmenter, segmenters
from lmpath.prior.build import Prior, build_prior
from lmpath.prior.convert import as_rgb8
from lmpath.prior.default import DefaultSegmenter
from lmpath.prior.fusion import Fusion
from lmpath.prior.output import write_prior
from lmpath.prior.windows import (
    ProcessPoolWindowExecutor,
    SerialExecutor,
    WindowExecutor,
    WindowSpec,
    ground_pixel_size,
    window_grid,
)

__all__ = [
    "DefaultSegmenter",
    "Fusion",
    "Prior",
    "ProcessPoolWindowExecutor",
    "Segmenter",
    "SerialExecutor",
    "WindowExecutor",
    "WindowSpec",
    "as_rgb8",
    "build_prior",
    "ground_pixel_size",
    "segmenters",
    "window_grid",
    "write_prior",
]
