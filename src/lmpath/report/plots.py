"""Report figures: the mission map, probability found against time and distance.

matplotlib's object API with the Agg canvas (no pyplot, no global state, no display needed).
"""

from __future__ import annotations

import contextlib
import io
import warnings
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np
import shapely
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from shapely.geometry.base import BaseGeometry

from lmpath.report.context import ReportContext
from lmpath.simulation.metrics import found_curve
from lmpath.types import GeoRaster

#: At most this many waypoints get their visit number written beside them.
MAX_ORDER_LABELS = 40


def figure_png(fig: Figure, *, dpi: int = 110) -> bytes:
    """PNG bytes of a figure, rendered on the Agg canvas."""
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    with missing_glyphs_ignored():
        fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


@contextlib.contextmanager
def missing_glyphs_ignored() -> Iterator[None]:
    """Silence matplotlib's warning for characters its font lacks (a target typed in emoji or
    CJK): the figure shows a box there, and the text itself is in the report and summary."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r"Glyph \d+ .*missing from", category=UserWarning)
        yield


def _extent(r: GeoRaster) -> tuple[float, float, float, float]:
    """(left, right, bottom, top) for imshow; from the transform's terms (north-up grid)."""
    t = r.transform
    x0, x1 = t.c, t.c + t.a * r.width
    y0, y1 = t.f, t.f + t.e * r.height
    return min(x0, x1), max(x0, x1), min(y0, y1), max(y0, y1)


def _polygons(geom: BaseGeometry) -> list[Any]:
    return [g for g in getattr(geom, "geoms", [geom]) if hasattr(g, "exterior") and not g.is_empty]


def _draw_route(ax: Axes, ctx: ReportContext) -> None:
    path = ctx.route_path_xy
    if path is None or len(path) == 0:
        return
    ax.plot(path[:, 0], path[:, 1], color="white", lw=2.4, alpha=0.9, zorder=2)
    ax.plot(path[:, 0], path[:, 1], color="#1f77b4", lw=1.2, zorder=2, label="route")
    # Arrows on a few legs show the direction; numbers show the search order.
    n_legs = len(path) - 1
    for j in range(0, n_legs, max(1, n_legs // 12)):
        a, b = path[j], path[j + 1]
        if np.hypot(*(b - a)) > 0:
            ax.annotate(
                "",
                xy=a + 0.6 * (b - a),
                xytext=a + 0.4 * (b - a),
                arrowprops={"arrowstyle": "->", "color": "#1f77b4", "lw": 1.4},
                zorder=3,
            )
    flags = ctx.route_is_waypoint
    photo = path[flags] if flags is not None else path[1:-1]
    step = max(1, int(np.ceil(len(photo) / MAX_ORDER_LABELS)))
    for k in range(0, len(photo), step):
        ax.annotate(
            str(k + 1),
            photo[k],
            xytext=(3, 3),
            textcoords="offset points",
            fontsize=7,
            zorder=5,
            color="black",
            bbox={"boxstyle": "round,pad=0.1", "fc": "white", "alpha": 0.7, "lw": 0},
        )


def map_figure(ctx: ReportContext) -> Figure:
    """The mission map: image, heatmap overlay, fence, no-fly zones, waypoints sized by p, route."""
    fig = Figure(figsize=(8.5, 7))
    ax = fig.add_subplot()
    if ctx.image is not None:
        d = ctx.image.data
        rgb = d[:, :, :3] if d.ndim == 3 else d
        ax.imshow(rgb, extent=_extent(ctx.image), cmap="gray", interpolation="bilinear")
    if ctx.heatmap is not None:
        h = np.asarray(ctx.heatmap.data, dtype=float)
        # Hide the faintest 5 % so the image shows through where the prior is near zero.
        h = np.ma.masked_less_equal(h, 0.05 * float(np.nanmax(h)) if h.size else 0.0)
        im = ax.imshow(
            h, extent=_extent(ctx.heatmap), cmap="inferno", alpha=0.55 if ctx.image else 1.0
        )
        fig.colorbar(im, ax=ax, shrink=0.7, label="prior H(x, y)")
    if ctx.fence is not None:
        for i, poly in enumerate(_polygons(ctx.fence)):
            xy = np.asarray(poly.exterior.coords)
            ax.plot(xy[:, 0], xy[:, 1], color="#00c8e0", lw=2, label="fence" if i == 0 else None)
    for i, poly in enumerate(p for z in ctx.no_fly for p in _polygons(z)):
        xy = np.asarray(poly.exterior.coords)
        ax.fill(
            xy[:, 0],
            xy[:, 1],
            fc="#ff2020",
            alpha=0.35,
            ec="#ff2020",
            hatch="//",
            label="no-fly zone" if i == 0 else None,
        )
    _draw_route(ax, ctx)
    if ctx.waypoints_xy is not None and ctx.waypoints_p is not None and len(ctx.waypoints_p):
        p = np.asarray(ctx.waypoints_p, dtype=float)
        # Marker area ~ p; the largest shrinks with the lattice so dense lattices stay readable.
        big = min(300.0, 30000.0 / len(p))
        size = 4 + big * p / max(float(p.max()), 1e-12)
        ax.scatter(
            ctx.waypoints_xy[:, 0],
            ctx.waypoints_xy[:, 1],
            s=size,
            fc="#7CFC00",
            ec="black",
            lw=0.5,
            zorder=4,
            label="waypoints (area ~ p_i)",
        )
    if ctx.launch_xy is not None:
        ax.scatter(
            [ctx.launch_xy[0]],
            [ctx.launch_xy[1]],
            marker="*",
            s=260,
            color="gold",
            ec="black",
            zorder=6,
            label="launch",
        )
    if ctx.fence is not None:
        minx, miny, maxx, maxy = shapely.bounds(ctx.fence)
        pad = 0.05 * max(maxx - minx, maxy - miny)
        ax.set_xlim(minx - pad, maxx + pad)
        ax.set_ylim(miny - pad, maxy + pad)
    ax.set_aspect("equal")
    ax.set_xlabel(f"easting (m{', ' + ctx.crs if ctx.crs else ''})")
    ax.set_ylabel("northing (m)")
    ax.ticklabel_format(useOffset=False, style="plain")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=8, framealpha=0.85)
    fig.tight_layout()
    return fig


def priors_figure(priors: tuple[tuple[str, GeoRaster], ...], fence: BaseGeometry | None) -> Figure:
    """The named priors side by side, each on its own colour scale, with the fence outline."""
    fig = Figure(figsize=(4.2 * len(priors), 4.0), layout="constrained")
    for i, (name, raster) in enumerate(priors):
        ax = fig.add_subplot(1, len(priors), i + 1)
        ax.imshow(np.asarray(raster.data, dtype=float), extent=_extent(raster), cmap="inferno")
        for poly in _polygons(fence) if fence is not None else []:
            xy = np.asarray(poly.exterior.coords)
            ax.plot(xy[:, 0], xy[:, 1], color="#00c8e0", lw=1)
        ax.set_title(name)
        ax.set_xticks([])
        ax.set_yticks([])
    return fig


def found_figure(
    values: Mapping[str, np.ndarray],
    *,
    xlabel: str = "time since take-off (s)",
    baseline: str | None = None,
    horizon: float | None = None,
) -> Figure:
    """Probability found against time (or distance), one step curve per planner.

    Unfound targets stay in the denominator, so a curve ends at the planner's found fraction.
    """
    fig = Figure(figsize=(8, 4.2))
    ax = fig.add_subplot()
    finite = [v[np.isfinite(v)] for v in values.values()]
    top = horizon or max((float(f.max()) for f in finite if f.size), default=1.0)
    grid = np.linspace(0.0, max(1.05 * top, 1e-9), 400)
    for name, v in values.items():
        is_base = name == baseline
        ax.step(
            grid,
            found_curve(v, grid),
            where="post",
            lw=2.4 if not is_base else 1.8,
            ls="--" if is_base else "-",
            label=f"{name} (baseline)" if is_base else name,
        )
    ax.set_xlim(0, grid[-1])
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("P(target found)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=9)
    fig.tight_layout()
    return fig
