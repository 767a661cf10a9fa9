"""The ``lmpath`` command line: a click group; each command lives in its own module here.

User errors (:class:`~lmpath.errors.LmpathError`, bad options) print one line on stderr and exit 2.
"""

from __future__ import annotations

import sys

import click

from lmpath.cli.app import cli
from lmpath.errors import LmpathError

# Each command module registers itself on ``cli`` when imported.
from lmpath.cli import commands_core  # noqa: F401  isort: skip
from lmpath.cli import tiles  # noqa: F401  isort: skip
from lmpath.cli import simulate  # noqa: F401  isort: skip
from lmpath.cli import prior  # noqa: F401  isort: skip
from lmpath.cli import labels  # noqa: F401  isort: skip
from lmpath.cli import export  # noqa: F401  isort: skip


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point."""
    try:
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
