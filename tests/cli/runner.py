"""Run the CLI in-process the way the console script does (exit codes and stderr included)."""

from __future__ import annotations

import pytest

from lmpath.cli import main


def run_cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``lmpath ARGS``."""
    try:
        main(args)
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    out = capsys.readouterr()
    return code, out.out, out.err


def run_ok(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    """stdout of ``lmpath ARGS``; fails the test with the error line when it exits non-zero."""
    code, out, err = run_cli(args, capsys)
    if code:
        pytest.fail(f"exit {code}: {err}")
    return out
