from __future__ import annotations

import io

from matplotlib.figure import Figure
from matplotlib.image import imread

from lmpath.report.plots import figure_png


def test_a_title_in_emoji_or_cjk_renders_without_a_glyph_warning() -> None:
    fig = Figure(figsize=(2, 1))
    fig.suptitle("car \N{AUTOMOBILE} \u8f66")  # DejaVu Sans has neither: matplotlib would warn
    png = figure_png(fig, dpi=50)
    assert imread(io.BytesIO(png), format="png").shape[:2] == (50, 100)
