from __future__ import annotations

import io
import logging

import pytest

from lmpath.progress import LogBar, tqdm_progress


def test_off_a_terminal_progress_is_a_log_line_per_10_percent(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setattr("sys.stderr", io.StringIO())  # not a TTY, as in a log file or a pipe
    with caplog.at_level(logging.INFO, logger="lmpath.progress"):
        bar = tqdm_progress(1000, "windows")
        for _ in range(1000):
            bar.update(1)
        bar.close()
    assert isinstance(bar, LogBar)
    lines = [r.getMessage() for r in caplog.records]
    assert lines[0] == "windows: 0 of 1000 ..."
    assert lines[1:] == [f"windows: {p} % ({10 * p} of 1000)" for p in range(10, 101, 10)]


def test_work_of_unknown_size_logs_its_start_and_end() -> None:
    seen: list[str] = []
    bar = LogBar(None, "planning (min-time)", log=seen.append)
    bar.update(5)
    bar.close()
    bar.close()
    assert seen == ["planning (min-time) ...", "planning (min-time): done (5)"]
