"""Printing for ``bench/real_scenes.py``: the per-row table and the per-metric pivot with goals.

Split out of ``bench/real_scenes.py`` (which builds the priors and scores them); same output.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

PROTOCOLS = ("context", "visible")
TRIVIAL = ("uniform", "grey", "not-veg", "threshold")


def _f(v: Any, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def print_table(rows: list[dict[str, Any]], sources: list[str], markdown: bool) -> None:
    """One line per scene x protocol x source, then means per protocol x source."""
    cols = ["scene", "protocol", "source", "lift", "rank", "spot", "ratio", "win", "found", "alt m"]
    cols.append("cells")
    sep = " | " if markdown else "  "
    if markdown:
        print("| " + " | ".join(cols) + " | note |")
        print("|" + "---|" * (len(cols) + 1))
    else:
        print(f"{'scene':<32}{'protocol':<9}{'source':<10}{'lift':>6}{'rank':>7}{'spot':>6}{'ratio':>7}"
              f"{'win':>6}{'found':>6}{'alt m':>6}{'cells':>6}  note")  # fmt: skip

    def line(r: dict[str, Any]) -> None:
        vals = [
            _f(r.get("lift"), ".2f"), _f(r.get("rank"), ".3f"), _f(r.get("spot"), ".2f"),
            _f(r.get("ratio"), ".2f"),
            _f(r.get("win_rate"), ".0%"), _f(r.get("found"), ".0%"),
            _f(r.get("altitude_m"), ".1f"), _f(r.get("cells"), "d"),
        ]  # fmt: skip
        if markdown:
            print(
                "| "
                + sep.join([r["scene"], r["protocol"], r["source"], *vals, r.get("note", "")])
                + " |"
            )
        else:
            print(f"{r['scene']:<32}{r['protocol']:<9}{r['source']:<10}{vals[0]:>6}{vals[1]:>7}"
                  f"{vals[2]:>6}{vals[3]:>7}{vals[4]:>6}{vals[5]:>6}{vals[6]:>6}{vals[7]:>6}"
                  f"  {r.get('note', '')}")  # fmt: skip

    for r in rows:
        line(r)
    for protocol, source in itertools.product(PROTOCOLS, sources):
        sel = [r for r in rows if r["protocol"] == protocol and r["source"] == source]
        if not sel:
            continue
        mean: dict[str, Any] = {"scene": f"MEAN ({len(sel)} scenes)", "protocol": protocol}
        mean["source"] = source
        for k in ("lift", "rank", "spot", "ratio", "win_rate", "found"):
            vals = [r[k] for r in sel if r.get(k) is not None]
            mean[k] = float(np.mean(vals)) if vals else None
        line(mean)


#: The issue's goals: (protocol, metric) -> the mean to reach.
GOALS = {("context", "lift"): 2.0, ("context", "rank"): 0.5, ("context", "ratio"): 0.8,
         ("visible", "lift"): 4.0}  # fmt: skip


def print_pivot(rows: list[dict[str, Any]], sources: list[str]) -> None:
    """Markdown: per protocol and metric, one row per scene, a column per source, means below.

    ``best trivial`` is the best of the trivial priors on that scene; ``default - best`` the
    margin of the default over it (negative: below the obvious).
    """
    trivial = [s for s in sources if s in TRIVIAL and s != "uniform"]
    for protocol in PROTOCOLS:
        for metric in ("lift", "rank", "ratio", "win_rate"):
            sel = [r for r in rows if r["protocol"] == protocol and r.get(metric) is not None]
            if not sel:
                continue
            better_low = metric == "ratio"
            goal = GOALS.get((protocol, metric))
            print(
                f"\n{protocol} protocol, {metric}"
                + (f" (goal: mean {'<=' if better_low else '>='} {goal:g})" if goal else "")
            )
            cols = [*sources, "best trivial", "default - best"]
            print("| scene | " + " | ".join(cols) + " |")
            print("|---|" + "---:|" * len(cols))
            by: dict[str, dict[str, float]] = {}
            for r in sel:
                by.setdefault(r["scene"], {})[r["source"]] = float(r[metric])
            cells: dict[str, list[float]] = {c: [] for c in cols}
            for scene, vals in by.items():
                tv = [vals[t] for t in trivial if t in vals]
                if tv:
                    vals["best trivial"] = min(tv) if better_low else max(tv)
                    if "default" in vals:
                        vals["default - best"] = vals["default"] - vals["best trivial"]
                for c in cols:
                    if c in vals:
                        cells[c].append(vals[c])
                print(f"| {scene} | " + " | ".join(_f(vals.get(c), ".2f") for c in cols) + " |")
            means = {c: float(np.mean(v)) for c, v in cells.items() if v}
            print("| **mean** | " + " | ".join(_f(means.get(c), ".2f") for c in cols) + " |")
            if goal is not None:
                gap = {
                    c: (goal - m if not better_low else m - goal)
                    for c, m in means.items()
                    if c in sources
                }
                print("| gap to goal | " + " | ".join(
                    ("reached" if gap[c] <= 0 else f"{gap[c]:.2f} short") if c in gap else ""
                    for c in cols) + " |")  # fmt: skip
