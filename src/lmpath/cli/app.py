"""The click group and the options every command shares."""

from __future__ import annotations

import logging
import sys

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
    # off a terminal the progress bars become log lines (lmpath.progress), shown unless -q
    off_tty = not sys.stderr.isatty()
    logging.getLogger("lmpath.progress").setLevel(
        logging.ERROR if quiet else (logging.INFO if off_tty else logging.NOTSET)
    )
    if not logger.handlers:
        handler = _StderrHandler()
        handler.setFormatter(logging.Formatter("lmpath: %(levelname)s: %(message)s"))
        logger.addHandler(handler)


class _StderrHandler(logging.Handler):
    """Log lines to whatever ``sys.stderr`` is when they are emitted (in-process runs and tests
    swap it; a handler holding the first stream would write into a closed one)."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            sys.stderr.write(self.format(record) + "\n")
        except Exception:  # pragma: no cover - logging must never raise
            self.handleError(record)
