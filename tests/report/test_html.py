from __future__ import annotations

import base64
import io
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from lmpath.report import ReportContext, render_report, write_report
from lmpath.report.html import CSP, comparison_rows, fmt


def images(page: str) -> list[np.ndarray]:
    """Decode every inline PNG of a page."""
    found = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)
    return [imread(io.BytesIO(base64.b64decode(b)), format="png") for b in found]


def test_full_report_has_every_section_and_inline_images(report_context: ReportContext) -> None:
    page = render_report(report_context)
    for heading in (
        "Key numbers",
        "Mission map",
        "Context labels for “car”",
        "Planner comparison",
        "Probability found",
        "Imagery",
    ):
        assert heading in page
    assert "parking lot" in page and "offline" in page and "synthetic test pattern" in page
    pics = images(page)
    assert len(pics) == 3  # map, found vs time, found vs distance
    assert all(p.shape[0] > 100 and p.shape[1] > 100 for p in pics)
    # Self-contained: nothing is fetched from anywhere.
    assert CSP in page
    assert not re.search(r'(src|href)="(?!data:)', page)
    assert "<script" not in page


def test_text_is_escaped(report_context: ReportContext) -> None:
    page = render_report(report_context)
    assert "Test report &lt;&amp;&gt;" in page
    assert "<&>" not in page


def test_comparison_table_ratios_against_the_baseline(report_context: ReportContext) -> None:
    comp = report_context.comparison
    assert comp is not None
    rows, classes = comparison_rows(comp)
    names = [r[0] for r in rows]
    assert classes[names.index("coverage-tsp")] == "baseline"
    mt, base = comp["planners"]["min-time"], comp["planners"]["coverage-tsp"]
    assert rows[names.index("min-time")][2] == fmt(mt["mean_time_s"] / base["mean_time_s"])
    assert rows[names.index("coverage-tsp")][2] == "1"


def test_empty_context_leaves_sections_out(tmp_path: Path) -> None:
    out = write_report(tmp_path / "sub" / "report.html", context=ReportContext(title="bare"))
    page = out.read_text(encoding="utf-8")
    assert out.name == "report.html"
    assert "<title>bare</title>" in page
    assert "Mission map" not in page and "Planner comparison" not in page
    assert images(page) == []


def test_given_overview_png_is_used_instead_of_drawing(tmp_path: Path) -> None:
    from matplotlib.figure import Figure

    from lmpath.report.plots import figure_png

    fig = Figure(figsize=(2, 1))
    fig.add_subplot().plot([0, 1])
    png = figure_png(fig, dpi=50)
    page = render_report(ReportContext(overview_png=png))
    assert base64.b64encode(png).decode() in page
    assert images(page)[0].shape[:2] == (50, 100)


def test_context_checks_paired_arrays() -> None:
    with pytest.raises(ValueError, match="go together"):
        ReportContext(waypoints_xy=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="one p per waypoint"):
        ReportContext(waypoints_xy=np.zeros((2, 2)), waypoints_p=np.ones(3))
    with pytest.raises(ValueError, match="one flag per path vertex"):
        ReportContext(route_path_xy=np.zeros((3, 2)), route_is_waypoint=np.ones(2, bool))


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")


@pytest.mark.skipif(
    CHROMIUM is None or CHROMEDRIVER is None,
    reason="headless Chromium not installed (apt-get install -y chromium chromium-driver)",
)
def test_report_loads_in_headless_chromium(report_context: ReportContext, tmp_path: Path) -> None:
    webdriver = pytest.importorskip("selenium.webdriver", reason="selenium not installed")
    out = write_report(tmp_path / "report.html", context=report_context)
    opts = webdriver.ChromeOptions()
    opts.binary_location = str(CHROMIUM)
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"):
        opts.add_argument(arg)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = webdriver.ChromeService(executable_path=str(CHROMEDRIVER))
    driver = webdriver.Chrome(options=opts, service=service)
    try:
        driver.get(out.as_uri())
        # get() can return before the large inline images finish decoding: wait (bounded) for
        # the load event rather than racing it.
        from selenium.webdriver.support.ui import WebDriverWait

        WebDriverWait(driver, 30).until(
            lambda d: d.execute_script("return document.readyState") == "complete"
        )
        state = driver.execute_script(
            "return {ready: document.readyState, title: document.title,"
            " widths: Array.from(document.images).map(i => i.complete ? i.naturalWidth : 0)}"
        )
        logs = driver.get_log("browser")
    finally:
        driver.quit()
    assert state["ready"] == "complete"
    assert state["title"] == "Test report <&>"
    assert len(state["widths"]) == 3 and all(w > 0 for w in state["widths"])
    errors = [e for e in logs if e.get("level") in ("SEVERE", "ERROR")]
    assert errors == []
