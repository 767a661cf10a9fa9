from __future__ import annotations

import warnings

import pytest

from lmpath.cli import demo
from tests.cli.runner import run_cli


def test_a_library_warning_is_one_log_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def noisy(text: str) -> tuple[float, float]:
        warnings.warn("something a library says", RuntimeWarning, stacklevel=1)
        return 300.0, 300.0

    monkeypatch.setattr(demo, "_parse_size", noisy)
    with warnings.catch_warnings():
        warnings.simplefilter("always")  # as outside the tests, where warnings are not errors
        code, _, err = run_cli(
            ["demo", "--size", "x", "--layout", "nope", "--out", "/tmp/x"], capsys
        )
    assert "lmpath: WARNING: RuntimeWarning: something a library says" in err
    assert "test_init.py" not in err and "warnings.warn" not in err  # no source file or line
    assert code == 2  # the unknown layout, reported as usual
