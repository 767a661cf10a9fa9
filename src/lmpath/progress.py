"""Progress reporting through callbacks; the CLI supplies a tqdm bar, libraries never print.

A stage that does long work accepts ``progress: ProgressFactory | None``. It calls
``bar = progress(total, "tiles")`` once, then ``bar.update(n)`` and finally ``bar.close()``.
"""

from __future__ import annotations

import sys
from typing import Protocol


class ProgressBar(Protocol):
    """The part of a tqdm bar that lmpath uses."""

    def update(self, n: int = 1) -> object: ...

    def set_postfix_str(self, s: str) -> object: ...

    def close(self) -> None: ...


class ProgressFactory(Protocol):
    """Makes a progress bar for ``total`` units of work described by ``desc``."""

    def __call__(self, total: int | None, desc: str) -> ProgressBar: ...


class NullBar:
    """A bar that shows nothing."""

    def update(self, n: int = 1) -> None:
        """Ignore progress."""

    def set_postfix_str(self, s: str) -> None:
        """Ignore the postfix."""

    def close(self) -> None:
        """Nothing to close."""


def null_progress(total: int | None, desc: str) -> ProgressBar:
    """A :class:`ProgressFactory` that reports nothing."""
    return NullBar()


def tqdm_progress(total: int | None, desc: str) -> ProgressBar:
    """A tqdm bar on stderr that switches itself off when stderr is not a terminal."""
    from tqdm import tqdm

    bar: ProgressBar = tqdm(
        total=total, desc=desc, disable=not sys.stderr.isatty(), leave=False, dynamic_ncols=True
    )
    return bar


def get_progress(progress: ProgressFactory | None) -> ProgressFactory:
    """``progress`` or the null factory."""
    return null_progress if progress is None else progress
