"""Plots and the HTML report."""

from lmpath.report.overview import overview_figure, write_overview

__all__ = ["overview_figure", "write_overview"]
