"""The self-contained HTML report: one file, images inline as base64 PNG, no scripts, no CDN.

A Content-Security-Policy meta tag forbids every external load, so a report that renders in a
browser is known to be self-contained.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from lmpath import __version__
from lmpath.atomic import write_text
from lmpath.report.context import ReportContext
from lmpath.report.plots import figure_png, found_figure, map_figure, priors_figure

CSP = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0 auto;max-width:1000px;
padding:1.5rem;color:#1d2330;background:#fbfbfd;line-height:1.45}
h1{font-size:1.6rem;margin:.2rem 0 1rem}h2{font-size:1.15rem;margin:2rem 0 .6rem;
border-bottom:1px solid #d8dce6;padding-bottom:.2rem}
table{border-collapse:collapse;font-size:.9rem;margin:.4rem 0}
th,td{padding:.3rem .7rem;border-bottom:1px solid #e4e7ee;text-align:right}
th:first-child,td:first-child{text-align:left}th{background:#eef1f6}
tr.baseline td{color:#56607a;font-style:italic}
img{max-width:100%;height:auto;border:1px solid #d8dce6;background:#fff}
.kv td,.kv th{text-align:left}.muted{color:#69718a;font-size:.85rem}
.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(180px,1fr));gap:.6rem}
.card{background:#fff;border:1px solid #e0e3ea;border-radius:6px;padding:.5rem .7rem}
.card b{display:block;font-size:1.15rem}.card span{color:#69718a;font-size:.8rem}
"""

_COLUMNS = (
    ("mean_time_s", "mean time-to-find (s)"),
    ("ratio", "ratio to baseline"),
    ("median_time_s", "median (s)"),
    ("p90_time_s", "p90 (s)"),
    ("found_fraction", "found"),
    ("penalised_mean_time_s", "penalised mean (s)"),
    ("win_rate_vs_baseline", "win rate vs baseline"),
    ("auc_found_vs_time", "AUC found-vs-time"),
)


def fmt(value: Any) -> str:
    """A value for a table cell: 4 significant digits for floats, a dash for None/NaN.

    Examples
    --------
    >>> fmt(1234.5678), fmt(0.000123456), fmt(None), fmt(3), fmt("a<b")
    ('1235', '0.0001235', '–', '3', 'a&lt;b')
    """
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return "∞" if math.isinf(value) else f"{value:.4g}"
    if isinstance(value, Sequence) and not isinstance(value, str):
        return "[" + ", ".join(fmt(v) for v in value) + "]"
    return html.escape(str(value))


def _img(png: bytes, alt: str) -> str:
    b64 = base64.b64encode(png).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{b64}">'


def _table(
    header: Iterable[str],
    rows: Iterable[Iterable[str]],
    classes: Sequence[str] = (),
    *,
    table_class: str = "",
) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = []
    for i, row in enumerate(rows):
        cls = f' class="{classes[i]}"' if i < len(classes) and classes[i] else ""
        body.append(f"<tr{cls}>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>")
    cls_attr = f' class="{table_class}"' if table_class else ""
    return f"<table{cls_attr}><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _key_numbers(ctx: ReportContext) -> str:
    if not ctx.key_numbers and not ctx.stage_seconds:
        return ""
    cards = "".join(
        f'<div class="card"><b>{fmt(v)}</b><span>{html.escape(k.replace("_", " "))}</span></div>'
        for k, v in ctx.key_numbers.items()
    )
    out = f'<h2>Key numbers</h2><div class="grid">{cards}</div>'
    if ctx.stage_seconds:
        total = sum(ctx.stage_seconds.values())
        rows = [[html.escape(k), fmt(float(v))] for k, v in ctx.stage_seconds.items()]
        rows.append(["<b>total</b>", f"<b>{fmt(float(total))}</b>"])
        out += "<h3>Stage seconds</h3>" + _table(["stage", "seconds"], rows)
    return out


def _labels(ctx: ReportContext) -> str:
    if not ctx.labels:
        return ""
    rows = [
        [fmt(lab.get("label")), fmt(lab.get("weight")), fmt(lab.get("rationale", ""))]
        for lab in ctx.labels
    ]
    src = (
        f' <span class="muted">source: {fmt(ctx.labels_source)}</span>' if ctx.labels_source else ""
    )
    target = f" for “{fmt(ctx.target)}”" if ctx.target else ""
    return f"<h2>Context labels{target}</h2>{src}" + _table(
        ["label", "weight", "rationale"], rows, table_class="kv"
    )


def comparison_rows(comparison: Mapping[str, Any]) -> tuple[list[list[str]], list[str]]:
    """Table cells (planner + the report's columns) and row classes of a ``Comparison.to_dict()``."""
    base = comparison.get("baseline")
    planners: Mapping[str, Mapping[str, Any]] = comparison.get("planners", {})
    base_mean = planners.get(base, {}).get("mean_time_s") if base else None
    rows, classes = [], []
    for name, rec in planners.items():
        mean = rec.get("mean_time_s")
        ratio = mean / base_mean if mean is not None and base_mean else None
        cells = {**rec, "ratio": ratio}
        win = fmt(cells.get("win_rate_vs_baseline"))
        ci = rec.get("win_rate_ci95")
        cells_out = [fmt(name)]
        for key, _ in _COLUMNS:
            if key == "win_rate_vs_baseline":
                cells_out.append(win + (f' <span class="muted">{fmt(ci)}</span>' if ci else ""))
            else:
                cells_out.append(fmt(cells.get(key)))
        rows.append(cells_out)
        classes.append("baseline" if name == base else "")
    return rows, classes


def _comparison(ctx: ReportContext) -> str:
    if not ctx.comparison:
        return ""
    rows, classes = comparison_rows(ctx.comparison)
    c = ctx.comparison
    note = (
        f'<p class="muted">Baseline: {fmt(c.get("baseline"))}. Means, medians and p90 are over the '
        "targets found; “found” is the share found; the penalised mean charges each unfound target "
        f"{fmt(c.get('horizon_s'))} s (the longest mission), a lower bound on its true mean. The win "
        "rate is the share of targets found strictly sooner than by the baseline (ties and targets "
        "neither finds are not wins), with a 95 % bootstrap interval.</p>"
    )
    header = ["planner", *(label for _, label in _COLUMNS)]
    return "<h2>Planner comparison</h2>" + _table(header, rows, classes) + note


def _curves(ctx: ReportContext) -> str:
    if not ctx.found_times:
        return ""
    base = ctx.comparison.get("baseline") if ctx.comparison else None
    out = "<h2>Probability found</h2>"
    out += _img(figure_png(found_figure(ctx.found_times, baseline=base)), "found against time")
    if ctx.found_distances:
        fig = found_figure(ctx.found_distances, baseline=base, xlabel="distance flown (m)")
        out += _img(figure_png(fig), "found against distance")
    return out


def render_report(ctx: ReportContext) -> str:
    """The report as one HTML string."""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f'<meta http-equiv="Content-Security-Policy" content="{CSP}">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{fmt(ctx.title)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{fmt(ctx.title)}</h1>",
    ]
    if ctx.target or ctx.route_planner:
        bits = [f"target: <b>{fmt(ctx.target)}</b>" if ctx.target else ""]
        bits.append(f"planner: <b>{fmt(ctx.route_planner)}</b>" if ctx.route_planner else "")
        parts.append(f"<p>{' · '.join(b for b in bits if b)}</p>")
    parts.append(_key_numbers(ctx))
    parts.extend(f'<p class="muted">{fmt(n)}</p>' for n in ctx.notes)
    if ctx.has_map:
        png = ctx.overview_png if ctx.overview_png is not None else figure_png(map_figure(ctx))
        parts.append("<h2>Mission map</h2>" + _img(png, "mission map"))
        parts.append(
            '<p class="muted">Heatmap overlay: the prior; green discs: waypoints, area ~ p_i; '
            "numbers: search order; red hatched: no-fly zones; star: launch.</p>"
        )
    if ctx.priors:
        names = ", ".join(name for name, _ in ctx.priors)
        parts.append(
            "<h2>Priors</h2>"
            + _img(figure_png(priors_figure(ctx.priors, ctx.fence)), f"priors: {names}")
            + f'<p class="muted">Left to right: {fmt(names)}; each on its own colour scale.</p>'
        )
    parts.extend([_labels(ctx), _comparison(ctx), _curves(ctx)])
    if ctx.attribution:
        parts.append(f'<h2>Imagery and map data</h2><p class="muted">{fmt(ctx.attribution)}</p>')
    parts.append(f'<p class="muted">Made by lmpath {__version__}.</p></body></html>')
    return "\n".join(p for p in parts if p) + "\n"


def write_report(path: Path, *, context: ReportContext) -> Path:
    """Write the self-contained report for ``context`` to ``path`` (atomically) and return it.

    Examples
    --------
    >>> import tempfile
    >>> out = write_report(Path(tempfile.mkdtemp()) / "report.html", context=ReportContext())
    >>> "Content-Security-Policy" in out.read_text()
    True
    """
    return write_text(path, render_report(context))
