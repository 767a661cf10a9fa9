"""The click group and the options every command shares."""

from __future__ import annotations

import logging
import sys
from collections.abc import Iterable

import click

from lmpath import __version__


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.option("-v", "--verbose", count=True, help="More log output (repeat for debug).")
@click.option("-q", "--quiet", is_flag=True, help="Only errors.")
@click.version_option(__version__, prog_name="lmpath")
def cli(verbose: int, quiet: bool) -> None:
    """Plan UAV search missions from a semantic prior."""
    level = (
        logging.ERROR if quiet else (logging.WARNING, logging.INFO, logging.DEBUG)[min(verbose, 2)]
    )
    logger = logging.getLogger("lmpath")
    logger.setLevel(level)
    _shown.clear()  # one invocation's log lines (in-process runs and tests invoke several)
    # off a terminal the progress bars become log lines (lmpath.progress), shown unless -q
    off_tty = not sys.stderr.isatty()
    logging.getLogger("lmpath.progress").setLevel(
        logging.ERROR if quiet else (logging.INFO if off_tty else logging.NOTSET)
    )
    if not logger.handlers:
        handler = _StderrHandler()
        handler.setFormatter(logging.Formatter("lmpath: %(levelname)s: %(message)s"))
        logger.addHandler(handler)


#: The WARNING (and worse) messages the log has shown in this invocation: see :func:`echo_warnings`.
_shown: set[str] = set()


def echo_warnings(warnings: Iterable[str]) -> None:
    """Print a run's warnings on stderr, one ``warning:`` line each, none with ``-q``.

    A warning the log already showed as an ``lmpath: WARNING:`` line is not printed again.
    """
    if not logging.getLogger("lmpath").isEnabledFor(logging.WARNING):
        return
    for w in warnings:
        if w not in _shown:
            click.echo(f"warning: {w}", err=True)


class _StderrHandler(logging.Handler):
    """Log lines to whatever ``sys.stderr`` is when they are emitted (in-process runs and tests
    swap it; a handler holding the first stream would write into a closed one)."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            if record.levelno >= logging.WARNING:
                _shown.add(record.getMessage())
            sys.stderr.write(self.format(record) + "\n")
        except Exception:  # pragma: no cover - logging must never raise
            self.handleError(record)
