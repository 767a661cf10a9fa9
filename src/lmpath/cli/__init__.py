"""The ``lmpath`` command line: a click group; each command lives in its own module here.

User errors (:class:`~lmpath.errors.LmpathError`, bad options) print one line on stderr and exit 2.
"""

from __future__ import annotations

import logging
import sys
import warnings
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


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point."""
    try:
        # a library's warning that lmpath does not handle itself is one "lmpath: WARNING:" line
        with warnings.catch_warnings():
            warnings.showwarning = _log_warning
            cli.main(args=argv, standalone_mode=False, prog_name="lmpath")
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


__all__ = ["cli", "main"]
