"""The mission overview plot: image, heatmap, fence, no-fly zones, waypoints, route and launch."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import shapely
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from shapely.geometry.base import BaseGeometry

from lmpath.atomic import atomic_path
from lmpath.types import GeoRaster, Route, SearchArea, Waypoints


def _extent(r: GeoRaster) -> tuple[float, float, float, float]:
    x0, y0, x1, y1 = r.bounds
    return x0, x1, y0, y1


def _outline(ax: Axes, geom: BaseGeometry, **style: Any) -> None:
    for poly in getattr(geom, "geoms", [geom]):
        if poly.is_empty or not hasattr(poly, "exterior"):
            continue
        for ring in [poly.exterior, *poly.interiors]:
            xy = np.asarray(ring.coords)
            ax.plot(xy[:, 0], xy[:, 1], **style)


def overview_figure(
    *,
    area: SearchArea,
    heatmap: GeoRaster | None = None,
    image: GeoRaster | None = None,
    waypoints: Waypoints | None = None,
    route: Route | None = None,
    title: str = "",
) -> Figure:
    """A matplotlib figure of the mission in the local frame (axes in metres)."""
    fig = Figure(figsize=(9, 7), dpi=110)  # no pyplot: no global state, safe in threads
    ax = fig.add_subplot()
    if image is not None:
        rgb = image.data if image.data.ndim == 3 else np.repeat(image.data[:, :, None], 3, axis=2)
        ax.imshow(rgb[:, :, :3], extent=_extent(image), interpolation="bilinear")
    if heatmap is not None:
        h = np.ma.masked_less_equal(heatmap.data, 0)
        ax.imshow(
            h, extent=_extent(heatmap), cmap="inferno", alpha=0.55 if image is not None else 1.0
        )
    _outline(ax, area.fence, color="#00e0ff", lw=2, label="fence")
    for i, nf in enumerate(area.no_fly):
        for poly in getattr(nf, "geoms", [nf]):
            xy = np.asarray(poly.exterior.coords)
            ax.fill(
                xy[:, 0],
                xy[:, 1],
                facecolor="#ff2020",
                alpha=0.35,
                edgecolor="#ff2020",
                lw=1.5,
                label="no-fly zone" if i == 0 else None,
            )
    if route is not None:
        path = route.path_xy
        ax.plot(path[:, 0], path[:, 1], color="white", lw=2.2, alpha=0.9)
        ax.plot(path[:, 0], path[:, 1], color="#1f77b4", lw=1.2, label=f"route ({route.planner})")
    if waypoints is not None and len(waypoints):
        size = 8 + 400 * waypoints.p / max(float(waypoints.p.max()), 1e-12)
        ax.scatter(
            waypoints.xy[:, 0],
            waypoints.xy[:, 1],
            s=size,
            facecolor="#7CFC00",
            edgecolor="black",
            lw=0.5,
            zorder=3,
            label="waypoints (size ~ p)",
        )
    ax.scatter(
        [area.launch_xy[0]],
        [area.launch_xy[1]],
        marker="*",
        s=260,
        color="gold",
        edgecolor="black",
        zorder=4,
        label="launch",
    )
    minx, miny, maxx, maxy = shapely.bounds(area.fence)
    pad = 0.05 * max(maxx - minx, maxy - miny)
    ax.set_xlim(minx - pad, maxx + pad)
    ax.set_ylim(miny - pad, maxy + pad)
    ax.set_aspect("equal")
    ax.set_xlabel(f"easting (m, {area.frame.crs})")
    ax.set_ylabel("northing (m)")
    ax.ticklabel_format(useOffset=False, style="plain")
    ax.legend(loc="upper right", fontsize=8, framealpha=0.85)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return fig


def write_overview(path: str | Path, **kwargs: object) -> Path:
    """Render :func:`overview_figure` to a PNG, atomically."""
    fig = overview_figure(**kwargs)  # type: ignore[arg-type]
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    return Path(path)
