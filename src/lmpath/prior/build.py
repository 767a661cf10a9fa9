"""``build_prior``: segment the image over sliding windows and fuse the masks into the heatmap."""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lmpath.errors import SegmentationError
from lmpath.params import PriorParams
from lmpath.prior.base import Segmenter, check_masks, segmenters
from lmpath.prior.fusion import Fusion, MaskAccumulator, fuse, normalise
from lmpath.prior.objects import fuse_evidence, object_evidence
from lmpath.prior.windows import (
    WindowExecutor,
    WindowSpec,
    ground_pixel_size,
    make_executor,
    window_grid,
)
from lmpath.progress import ProgressFactory, get_progress
from lmpath.types import GeoRaster, Label, LabelSet
from lmpath.vocabulary import target_size

log = logging.getLogger("lmpath")


@dataclass(frozen=True, eq=False)
class Prior:
    """The exploration prior over an image.

    Attributes
    ----------
    heatmap
        float32 (H, W) on the image's grid; sums to 1 over the searchable pixels, 0 elsewhere.
    per_label
        The mean mask M_l of each served label, float32 (H, W) in [0, 1].
    weights_used
        The weight each served label had in the fusion.
    unsupported
        Labels the segmenter cannot serve (they got no mask and no weight).
    warnings
        Recoverable oddities, e.g. the uniform fallback of an empty prior.
    n_windows
        Windows segmented.
    evidence
        How target evidence entered (``params.target_evidence`` > 0): its weight, source
        (``"objects"`` or the segmenter's mask of the target word), target size and objects found.
    """

    heatmap: GeoRaster
    per_label: dict[str, GeoRaster]
    weights_used: dict[str, float]
    unsupported: tuple[str, ...]
    warnings: tuple[str, ...]
    n_windows: int
    evidence: dict[str, Any] = field(default_factory=dict)


Batch = list[tuple[WindowSpec, np.ndarray]]


@dataclass(frozen=True)
class _WindowTask:
    """Segment a batch of windows; a picklable callable so process pools and clusters can run it."""

    segmenter: Segmenter
    labels: tuple[str, ...]

    def __call__(self, batch: Batch) -> Batch:
        pixels = [p for _, p in batch]
        many = getattr(self.segmenter, "segment_batch", None)
        if many is not None:
            masks = list(many(pixels, self.labels))
        else:
            masks = [self.segmenter.segment(p, self.labels) for p in pixels]
        if len(masks) != len(batch):
            raise SegmentationError(
                f"segmenter returned {len(masks)} results for {len(batch)} windows"
            )
        who = getattr(self.segmenter, "name", "?")
        return [
            (spec, check_masks(m, p, self.labels, who))
            for (spec, p), m in zip(batch, masks, strict=True)
        ]


@dataclass(frozen=True)
class _Block:
    """One row of windows and the image pixels they span (sent once for all of them)."""

    row0: int
    col0: int
    pixels: np.ndarray
    specs: tuple[WindowSpec, ...]


@dataclass(frozen=True)
class _BlockTask:
    """Segment a row of windows through the segmenter's ``segment_block`` (shared pixel work)."""

    segmenter: Segmenter
    labels: tuple[str, ...]

    def __call__(self, block: _Block) -> Batch:
        boxes = [
            (slice(s.row0 - block.row0, s.row0 - block.row0 + s.height),
             slice(s.col0 - block.col0, s.col0 - block.col0 + s.width))
            for s in block.specs
        ]  # fmt: skip
        masks = list(self.segmenter.segment_block(block.pixels, boxes, self.labels))  # type: ignore[attr-defined]
        if len(masks) != len(boxes):
            raise SegmentationError(
                f"segmenter returned {len(masks)} results for {len(boxes)} windows"
            )
        who = getattr(self.segmenter, "name", "?")
        return [
            (spec, check_masks(m, block.pixels[box], self.labels, who))
            for spec, box, m in zip(block.specs, boxes, masks, strict=True)
        ]


def _blocks(image: GeoRaster, specs: Sequence[WindowSpec]) -> Iterator[_Block]:
    """The windows grouped by row (``window_grid`` lists them row by row), with their pixels."""
    i = 0
    while i < len(specs):
        j = i
        while j < len(specs) and specs[j].row0 == specs[i].row0:
            j += 1
        row = specs[i:j]
        r0, c0 = row[0].row0, min(s.col0 for s in row)
        r1 = max(s.row0 + s.height for s in row)
        c1 = max(s.col0 + s.width for s in row)
        yield _Block(r0, c0, image.data[r0:r1, c0:c1], tuple(row))
        i = j


def _search_mask(image: GeoRaster, mask: np.ndarray | None) -> np.ndarray:
    shape = (image.height, image.width)
    if mask is None:
        m = np.ones(shape, dtype=bool)
    else:
        m = np.asarray(mask)
        if m.shape != shape:
            raise SegmentationError(f"search mask has shape {m.shape}, the image {shape}")
        m = m.astype(bool)  # a copy: the caller's array is not aliased by the output
    if image.valid is not None:
        m = m & image.valid
    if not m.any():
        raise SegmentationError("the search mask holds no pixel of the image: nothing to search")
    return m


def _check_image(image: GeoRaster) -> None:
    d = image.data
    if d.ndim != 3 or d.shape[2] != 3 or d.dtype != np.uint8:
        raise SegmentationError(
            f"the prior needs an RGB uint8 image (H, W, 3), got shape {d.shape} dtype {d.dtype}; "
            "convert it with lmpath.prior.as_rgb8"
        )


def _batches(image: GeoRaster, specs: Sequence[WindowSpec], size: int) -> Iterator[Batch]:
    for i in range(0, len(specs), size):
        yield [(spec, image.data[spec.slices]) for spec in specs[i : i + size]]


def _executor(params: PriorParams, segmenter: Segmenter) -> WindowExecutor:
    if params.workers > 1 and getattr(segmenter, "single_process", False):
        log.warning(
            "segmenter %r runs in one process: ignoring workers = %d",
            segmenter.name,
            params.workers,
        )
        return make_executor(1)
    return make_executor(params.workers)


def _split_labels(
    labels: LabelSet, segmenter: Segmenter
) -> tuple[list[Label], tuple[str, ...], list[str]]:
    """(served labels, unsupported names, warnings); a repeated label is served once."""
    served: list[Label] = []
    unsupported: list[str] = []
    warnings: list[str] = []
    for lab in labels.labels:
        if any(lab.label == s.label for s in served) or lab.label in unsupported:
            warnings.append(f"label {lab.label!r} is given more than once; using the first")
        elif segmenter.supports(lab.label):
            served.append(lab)
        else:
            unsupported.append(lab.label)
    if unsupported:
        warnings.append(
            f"segmenter {segmenter.name!r} cannot serve label(s) {', '.join(unsupported)}"
        )
    for w in warnings:
        log.warning(w)
    return served, tuple(unsupported), warnings


def _batch_size(segmenter: Segmenter) -> int:
    return max(1, int(getattr(segmenter, "batch_size", 1)))


def _run_windows(
    runner: WindowExecutor,
    task: Callable[[Any], Batch],
    batches: Iterator[Any],
    acc: MaskAccumulator,
    progress: ProgressFactory | None,
    total: int,
) -> None:
    bar = get_progress(progress)(total, "windows")
    try:
        for done in runner.map(task, batches):
            for spec, masks in done:
                acc.add(spec, masks)
            bar.update(len(done))
    finally:
        bar.close()


def build_prior(
    image: GeoRaster,
    labels: LabelSet,
    params: PriorParams,
    *,
    mask: np.ndarray | None = None,
    segmenter: Segmenter | None = None,
    progress: ProgressFactory | None = None,
    executor: WindowExecutor | None = None,
) -> Prior:
    """The prior heatmap of ``labels`` over ``image`` (the paper's sliding-window fusion).

    Parameters
    ----------
    image
        RGB uint8 (H, W, 3) in any CRS; ``params.window_m`` is measured in ground metres.
    labels
        The context labels and their weights.
    params
        Window size, overlap, fusion rule, segmenter name and workers.
    mask
        (H, W) bool, True where the target may be; pixels outside carry no probability.
    segmenter
        A ready segmenter; None builds ``params.segmenter`` from the registry.
    progress
        Progress bar factory (one step per window).
    executor
        Runs the windows (in batches of the segmenter's ``batch_size``, if it has one, or one row
        of windows at a time for a segmenter with ``segment_block(block, boxes, labels)``, which
        returns the masks of the windows ``block[rows, cols]``); None is serial for
        ``params.workers == 1``, else a process pool.

    Raises
    ------
    SegmentationError
        The image is not RGB uint8, the mask is empty or mis-shaped, or the segmenter fails.
    """
    _check_image(image)
    search = _search_mask(image, mask)
    rule = Fusion.parse(params.fusion)
    gsd = ground_pixel_size(image)
    if segmenter is None:
        segmenter = segmenters.create(params.segmenter, params, gsd_m=float(np.mean(gsd)))
    served, unsupported, warnings = _split_labels(labels, segmenter)
    # A backend that can segment the target word itself (SAM 3, CLIPSeg) gives its evidence.
    word = labels.target.strip()
    by_mask = (
        params.target_evidence > 0
        and bool(word)
        and segmenter.supports(word)
        and all(lab.label != word for lab in served)
    )
    names = tuple(lab.label for lab in served) + ((word,) if by_mask else ())
    side_px = (max(1, round(params.window_m / gsd[1])), max(1, round(params.window_m / gsd[0])))
    specs = window_grid(search.shape, side_px, params.overlap, mask=search) if names else []
    log.info(
        "prior: %d windows of %dx%d px (%.0f m, %.2f m/px), %d label(s) via %s",
        len(specs), side_px[1], side_px[0], params.window_m, float(np.mean(gsd)),
        len(served), segmenter.name,
    )  # fmt: skip
    acc = MaskAccumulator(len(names), search.shape)
    runner = executor if executor is not None else _executor(params, segmenter)
    if getattr(segmenter, "segment_block", None) is not None:
        # Rows of windows share their pixel-wise work (the default segmenter's colour features).
        _run_windows(
            runner, _BlockTask(segmenter, names), _blocks(image, specs), acc, progress, len(specs)
        )
    else:
        task = _WindowTask(segmenter, names)
        batches = _batches(image, specs, _batch_size(segmenter))
        _run_windows(runner, task, batches, acc, progress, len(specs))
    all_means = acc.means()
    means = all_means[: len(served)]
    weights = [1.0 if rule is not Fusion.WEIGHTED else lab.weight for lab in served]
    heat, empty = normalise(fuse(means, weights, rule), search)
    if empty:
        warnings.append(
            "empty prior: no label was found anywhere in the search area; using a uniform prior"
        )
        log.warning(warnings[-1])
    evidence: dict[str, Any] = {}
    if params.target_evidence > 0:
        mask_ev = all_means[-1] if by_mask else None
        heat, evidence = _add_evidence(heat, image, search, word, params, segmenter, mask_ev)
        warnings += evidence.pop("warnings", [])
    per_label = {lab.label: image.with_data(means[i], valid=search) for i, lab in enumerate(served)}
    return Prior(
        heatmap=image.with_data(heat, valid=search),
        per_label=per_label,
        weights_used={lab.label: w for lab, w in zip(served, weights, strict=True)},
        unsupported=unsupported,
        warnings=tuple(warnings),
        n_windows=len(specs),
        evidence=evidence,
    )


def _add_evidence(
    heat: np.ndarray,
    image: GeoRaster,
    search: np.ndarray,
    word: str,
    params: PriorParams,
    segmenter: Segmenter,
    mask_evidence: np.ndarray | None,
) -> tuple[np.ndarray, dict[str, Any]]:
    """Fuse target evidence into ``heat``; (new heat, what was done for summary.json)."""
    info: dict[str, Any] = {"weight": params.target_evidence, "target": word}
    if mask_evidence is not None:
        ev, info["source"] = mask_evidence, f"{segmenter.name} mask of {word!r}"
    else:
        size = target_size(word)
        if size is None:
            msg = f"no known size for target {word!r}: target evidence left out"
            log.warning(msg)
            return heat, {**info, "source": None, "warnings": [msg]}
        gsd = float(np.mean(ground_pixel_size(image)))
        ev, n = object_evidence(image.data, gsd, size)
        info.update(source="objects", size_m=list(size), objects=n)
    out = fuse_evidence(heat, ev, search, params.target_evidence)
    log.info("prior: target evidence %s, weight %g", info["source"], params.target_evidence)
    return out, info
