"""Plots and the HTML report."""

from lmpath.report.context import ReportContext
from lmpath.report.html import render_report, write_report
from lmpath.report.overview import overview_figure, write_overview

__all__ = ["ReportContext", "overview_figure", "render_report", "write_overview", "write_report"]
