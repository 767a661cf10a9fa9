"""Progress reporting through callbacks; the CLI supplies a tqdm bar, libraries never print.

A stage that does long work accepts ``progress: ProgressFactory | None``. It calls
``bar = progress(total, "tiles")`` once, then ``bar.update(n)`` and finally ``bar.close()``.
"""

from __future__ import annotations

import logging
import sys
import time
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
#: Work shorter than this logs no progress line: a quick run, or a quick user error, stays quiet.
QUIET_S = 2.0


class LogBar:
    """Progress as log lines, for logs and pipes where a redrawn bar prints nothing or a mess.

    Once the work has run :data:`QUIET_S` seconds, every 10 % passed is one line, and the end of
    work of unknown size is one line with its time.

    Examples
    --------
    >>> clock = iter([0.0, 1.0, 3.0, 4.0, 5.0, 6.0]).__next__  # seconds at each call
    >>> bar = LogBar(200, "windows", log=print, clock=clock)
    >>> for _ in range(4):
    ...     bar.update(50)
    windows: 50 % (100 of 200)
    windows: 75 % (150 of 200)
    windows: 100 % (200 of 200)
    >>> bar.close()
    """

    def __init__(
        self,
        total: int | None,
        desc: str,
        *,
        log: Callable[[str], None] | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.total, self.desc, self.n = total, desc, 0
        self._log = log or progress_log.info
        self._clock = clock
        self._t0 = clock()
        self._next = 10  # the next percentage to report
        self._closed = False

    def update(self, n: int = 1) -> None:
        """Count ``n`` more units; log when a 10 % step is passed (after the quiet start)."""
        self.n += n
        if not self.total:
            return
        pct = 100 * self.n // self.total
        if pct >= self._next:
            self._next = (pct // 10 + 1) * 10
            if self._clock() - self._t0 >= QUIET_S:
                self._log(f"{self.desc}: {min(pct, 100)} % ({self.n} of {self.total})")

    def set_postfix_str(self, s: str) -> None:
        """Postfixes are for bars on a terminal."""

    def close(self) -> None:
        """Log the end of long work whose size was not known."""
        if self._closed:
            return
        self._closed = True
        elapsed = self._clock() - self._t0
        if not self.total and elapsed >= QUIET_S:
            self._log(f"{self.desc}: done in {elapsed:.1f} s")


def log_stage(name: str, seconds: float) -> None:
    """One progress line for a pipeline stage that took :data:`QUIET_S` seconds or more."""
    if seconds >= QUIET_S:
        progress_log.info("stage %s: done in %.1f s", name, seconds)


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
