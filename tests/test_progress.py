from __future__ import annotations

import io
import logging
from collections.abc import Iterator

import pytest

from lmpath import progress
from lmpath.progress import LogBar, log_stage, tqdm_progress


def _clock(step: float) -> Iterator[float]:
    t = 0.0
    while True:
        yield t
        t += step


def test_off_a_terminal_long_work_logs_a_line_per_10_percent(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setattr("sys.stderr", io.StringIO())  # not a TTY, as in a log file or a pipe
    monkeypatch.setattr(progress, "QUIET_S", 0.0)
    with caplog.at_level(logging.INFO, logger="lmpath.progress"):
        bar = tqdm_progress(1000, "windows")
        for _ in range(1000):
            bar.update(1)
        bar.close()
    assert isinstance(bar, LogBar)
    assert [r.getMessage() for r in caplog.records] == [
        f"windows: {p} % ({10 * p} of 1000)" for p in range(10, 101, 10)
    ]


def test_quick_work_logs_nothing_and_slow_work_logs_once_past_the_quiet_start() -> None:
    seen: list[str] = []
    quick = LogBar(10, "tiles", log=seen.append, clock=_clock(0.01).__next__)
    for _ in range(10):
        quick.update()
    quick.close()
    assert seen == []  # a quick run (or a quick user error) stays one line
    slow = LogBar(10, "tiles", log=seen.append, clock=_clock(0.5).__next__)
    for _ in range(10):
        slow.update()
    assert seen[0] == "tiles: 40 % (4 of 10)" and seen[-1] == "tiles: 100 % (10 of 10)"


def test_work_of_unknown_size_logs_its_end_with_its_time() -> None:
    seen: list[str] = []
    bar = LogBar(None, "planning (min-time)", log=seen.append, clock=_clock(3.0).__next__)
    bar.update(5)
    bar.close()
    bar.close()
    assert seen == ["planning (min-time): done in 3.0 s"]


def test_a_long_stage_logs_one_line(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.INFO, logger="lmpath.progress"):
        log_stage("prior", 0.5)
        log_stage("route", 12.34)
    assert [r.getMessage() for r in caplog.records] == ["stage route: done in 12.3 s"]
