"""The sliding-window grid over an image, and the executors that run a function over its windows.

Window side
    ``window_m`` is the side of a square window in ground metres. The paper's "sub-region size of
    100 square meters" is read as 100 m x 100 m: a 10 m x 10 m window (the literal 100 m^2) would hold
    a few cars' worth of pixels, far too little context for a text-prompted segmenter.
Overlap
    The stride is ``side * (1 - overlap)`` (25 m for 100 m at 0.75), and the last row and column of
    windows sit flush with the edge of the covered box, so every pixel is in at least one window.

Executors
    A :class:`WindowExecutor` maps a picklable function over items in order. Here there is a serial
    one and a process pool. A Dask cluster implements the same Protocol with
    ``client.map(fn, items)`` followed by ``client.gather`` per future in submission order (scatter
    the segmenter first with ``client.scatter``); Ray with ``ray.remote(fn)`` and ``ray.get`` over a
    bounded queue of object refs. Results must come back in the order of the items (the fusion sums
    in that order, which keeps float32 results reproducible), and only a bounded number of windows
    should be in flight at once, which keeps memory bounded.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from typing import Protocol, TypeVar

import numpy as np
from pyproj import CRS, Geod, Transformer

from lmpath.errors import ConfigError, SegmentationError
from lmpath.types import GeoRaster

A = TypeVar("A")
R = TypeVar("R")

_GEOD = Geod(ellps="WGS84")


@dataclass(frozen=True)
class WindowSpec:
    """One window: pixel rows ``row0:row0+height`` and columns ``col0:col0+width`` of the image."""

    index: int
    row0: int
    col0: int
    height: int
    width: int

    @property
    def slices(self) -> tuple[slice, slice]:
        """(row slice, column slice) into the image."""
        return slice(self.row0, self.row0 + self.height), slice(self.col0, self.col0 + self.width)


def ground_pixel_size(image: GeoRaster) -> tuple[float, float]:
    """True ground metres of one pixel (x, y) at the image centre, in any CRS.

    In Web Mercator (EPSG:3857) a CRS metre is ``1 / cos(lat)`` ground metres long, and in a
    geographic CRS a pixel is in degrees; both are measured here on the WGS84 ellipsoid, so
    ``window_m`` always means ground metres.

    Examples
    --------
    >>> from affine import Affine
    >>> import numpy as np
    >>> img = GeoRaster(np.zeros((10, 10), np.uint8), Affine(1, 0, 0, 0, -1, 6_000_000), "EPSG:3857")
    >>> sx, sy = ground_pixel_size(img)  # latitude ~47.4 degrees: cos = 0.677
    >>> round(sx, 2), round(sy, 2)
    (0.68, 0.68)
    """
    crs = CRS.from_user_input(image.crs)
    cx, cy = image.transform @ (image.width / 2, image.height / 2)
    t = image.transform
    pts = np.array([[cx, cy], [cx + t.a, cy], [cx, cy + t.e]], dtype=np.float64)
    if not crs.is_geographic:
        to_ll = Transformer.from_crs(crs, "EPSG:4326", always_xy=True)
        lon, lat = to_ll.transform(pts[:, 0], pts[:, 1])
        pts = np.column_stack([lon, lat])
    _, _, dx = _GEOD.inv(pts[0, 0], pts[0, 1], pts[1, 0], pts[1, 1])
    _, _, dy = _GEOD.inv(pts[0, 0], pts[0, 1], pts[2, 0], pts[2, 1])
    if not (math.isfinite(dx) and math.isfinite(dy) and dx > 0 and dy > 0):
        raise SegmentationError(f"cannot measure the ground size of a pixel in {image.crs}")
    return float(dx), float(dy)


def _starts(lo: int, hi: int, side: int, stride: int) -> list[int]:
    """Window starts covering [lo, hi) with the last window flush with ``hi``."""
    span = hi - lo
    if side >= span:
        return [lo]
    starts = list(range(lo, hi - side + 1, stride))
    if starts[-1] != hi - side:
        starts.append(hi - side)
    return starts


def window_grid(
    shape: tuple[int, int],
    side_px: tuple[int, int],
    overlap: float,
    *,
    mask: np.ndarray | None = None,
) -> list[WindowSpec]:
    """Windows of ``side_px`` (rows, cols) covering ``shape``, or only the bounding box of ``mask``.

    Windows that hold no True pixel of ``mask`` are left out; every True pixel is still covered.

    Examples
    --------
    >>> [(w.row0, w.col0) for w in window_grid((8, 6), (4, 4), 0.5)]
    [(0, 0), (0, 2), (2, 0), (2, 2), (4, 0), (4, 2)]
    """
    if not 0 <= overlap < 1:
        raise ConfigError(f"overlap must be in [0, 1), got {overlap}")
    h, w = shape
    r_lo, r_hi, c_lo, c_hi = 0, h, 0, w
    if mask is not None:
        rows = np.flatnonzero(mask.any(axis=1))
        cols = np.flatnonzero(mask.any(axis=0))
        if not len(rows):
            return []
        r_lo, r_hi, c_lo, c_hi = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
    sh, sw = min(max(1, side_px[0]), h), min(max(1, side_px[1]), w)
    # Keep a window of full size where the box is smaller than one window.
    r_lo, c_lo = min(r_lo, h - sh), min(c_lo, w - sw)
    r_hi, c_hi = max(r_hi, r_lo + sh), max(c_hi, c_lo + sw)
    stride_r = max(1, round(sh * (1 - overlap)))
    stride_c = max(1, round(sw * (1 - overlap)))
    specs: list[WindowSpec] = []
    for r0 in _starts(r_lo, r_hi, sh, stride_r):
        for c0 in _starts(c_lo, c_hi, sw, stride_c):
            if mask is not None and not mask[r0 : r0 + sh, c0 : c0 + sw].any():
                continue
            specs.append(WindowSpec(len(specs), r0, c0, sh, sw))
    return specs


class WindowExecutor(Protocol):
    """Runs ``fn`` over ``items`` and yields the results in the items' order."""

    def map(self, fn: Callable[[A], R], items: Iterable[A]) -> Iterator[R]:
        """Results of ``fn(item)`` for each item, in order."""
        ...


class SerialExecutor:
    """Runs every window in this process, one after the other."""

    def map(self, fn: Callable[[A], R], items: Iterable[A]) -> Iterator[R]:
        """Results of ``fn(item)`` for each item, in order."""
        for item in items:
            yield fn(item)


class ProcessPoolWindowExecutor:
    """Runs windows in a :class:`concurrent.futures.ProcessPoolExecutor` of ``workers`` processes.

    At most ``in_flight`` items are submitted ahead of the one being yielded, so a large image never
    has all its windows pickled at once (``ProcessPoolExecutor.map`` would submit them all).
    ``fn`` and the items must be picklable.
    """

    def __init__(self, workers: int, *, in_flight: int | None = None) -> None:
        if workers < 1:
            raise ConfigError(f"workers must be >= 1, got {workers}")
        self.workers = workers
        self.in_flight = in_flight or 2 * workers

    def map(self, fn: Callable[[A], R], items: Iterable[A]) -> Iterator[R]:
        """Results of ``fn(item)`` for each item, in order."""
        with ProcessPoolExecutor(max_workers=self.workers) as pool:
            queue: deque[Future[R]] = deque()
            for item in items:
                queue.append(pool.submit(fn, item))
                if len(queue) >= self.in_flight:
                    yield queue.popleft().result()
            while queue:
                yield queue.popleft().result()


def make_executor(workers: int) -> WindowExecutor:
    """A serial executor for one worker, else a process pool of ``workers`` processes."""
    return SerialExecutor() if workers <= 1 else ProcessPoolWindowExecutor(workers)
