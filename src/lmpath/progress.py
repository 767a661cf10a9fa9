"""Progress reporting through callbacks; the CLI supplies a tqdm bar, libraries never print.

A stage that does long work accepts ``progress: ProgressFactory | None``. It calls
``bar = progress(total, "tiles")`` once, then ``bar.update(n)`` and finally ``bar.close()``.
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable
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


#: Progress lines off a terminal (the CLI shows them at INFO unless ``-q``).
progress_log = logging.getLogger("lmpath.progress")


class LogBar:
    """Progress as log lines: one when the work starts, one per 10 % done, one at the end.

    For logs and pipes, where a redrawn bar would print nothing or a mess.

    Examples
    --------
    >>> bar = LogBar(200, "windows", log=lambda msg: print(msg))
    windows: 0 of 200 ...
    >>> for _ in range(4):
    ...     bar.update(50)
    windows: 25 % (50 of 200)
    windows: 50 % (100 of 200)
    windows: 75 % (150 of 200)
    windows: 100 % (200 of 200)
    >>> bar.close()
    """

    def __init__(
        self, total: int | None, desc: str, *, log: Callable[[str], None] | None = None
    ) -> None:
        self.total, self.desc, self.n = total, desc, 0
        self._log = log or progress_log.info
        self._next = 10  # the next percentage to report
        self._done = False
        self._log(f"{desc}: 0 of {total} ..." if total else f"{desc} ...")

    def update(self, n: int = 1) -> None:
        """Count ``n`` more units; log when a 10 % step is passed."""
        self.n += n
        if not self.total:
            return
        pct = 100 * self.n // self.total
        if pct >= self._next:
            self._log(f"{self.desc}: {min(pct, 100)} % ({self.n} of {self.total})")
            self._next = (pct // 10 + 1) * 10
            self._done = self.n >= self.total

    def set_postfix_str(self, s: str) -> None:
        """Postfixes are for bars on a terminal."""

    def close(self) -> None:
        """Log the end of work whose size was not known (or not reached)."""
        if not self._done:
            self._log(f"{self.desc}: done ({self.n})" if self.n else f"{self.desc}: done")
            self._done = True


def tqdm_progress(total: int | None, desc: str) -> ProgressBar:
    """A tqdm bar on a terminal; off one (a log file, a pipe), a :class:`LogBar`."""
    if not sys.stderr.isatty():
        return LogBar(total, desc)
    from tqdm import tqdm

    bar: ProgressBar = tqdm(total=total, desc=desc, leave=False, dynamic_ncols=True)
    return bar


def get_progress(progress: ProgressFactory | None) -> ProgressFactory:
    """``progress`` or the null factory."""
    return null_progress if progress is None else progress
