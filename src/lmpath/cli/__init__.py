"""The ``lmpath`` command line: a click group; each command lives in its own module here.

User errors (:class:`~lmpath.errors.LmpathError`, bad options) print one line on stderr and exit 2.
"""

from __future__ import annotations

import logging
import os
import signal
import sys
import warnings
from types import FrameType
from typing import TextIO

import click

from lmpath.cli.app import cli
from lmpath.errors import LmpathError

# Each command module registers itself on ``cli`` when imported.
from lmpath.cli import commands_core  # noqa: F401  isort: skip
from lmpath.cli import demo  # noqa: F401  isort: skip
from lmpath.cli import tiles  # noqa: F401  isort: skip
from lmpath.cli import simulate  # noqa: F401  isort: skip
from lmpath.cli import prior  # noqa: F401  isort: skip
from lmpath.cli import labels  # noqa: F401  isort: skip
from lmpath.cli import export  # noqa: F401  isort: skip
from lmpath.cli import replan  # noqa: F401  isort: skip


def _log_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """``warnings.showwarning`` for the CLI: one log line, no source file or code line."""
    logging.getLogger("lmpath").warning("%s: %s", category.__name__, message)


class _Terminated(BaseException):
    """SIGTERM (``kill``, a job scheduler's time limit), raised where the program is."""


_MAIN_PID: list[int] = []  # the process that installed the handler (workers fork it)


def _on_sigterm(signum: int, frame: FrameType | None) -> None:
    if os.getpid() not in _MAIN_PID:  # a forked worker (the default segmenter's pool): die
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGTERM)
        return
    # as an exception, not Python's silent death: the output set's staging folder is removed
    # and the previous outputs stay, as after Ctrl-C
    raise _Terminated


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point."""
    import threading

    handle = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if handle else None
    _MAIN_PID[:] = [os.getpid()]
    try:
        # a library's warning that lmpath does not handle itself is one "lmpath: WARNING:" line
        with warnings.catch_warnings():
            warnings.showwarning = _log_warning
            cli.main(args=argv, standalone_mode=False, prog_name="lmpath")
    except _Terminated:
        click.echo("lmpath: terminated", err=True)
        sys.exit(128 + signal.SIGTERM)
    except LmpathError as exc:
        click.echo(f"lmpath: error: {exc}", err=True)
        sys.exit(2)
    except click.exceptions.Abort:
        click.echo("lmpath: aborted", err=True)
        sys.exit(130)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.ClickException as exc:
        click.echo(f"lmpath: error: {exc.format_message()}", err=True)
        sys.exit(2)
    finally:
        if handle:
            signal.signal(signal.SIGTERM, previous)


__all__ = ["cli", "main"]
