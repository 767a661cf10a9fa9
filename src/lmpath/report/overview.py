"""The mission overview PNG of ``lmpath plan``: the report's map figure, written on its own."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from lmpath.atomic import atomic_path
from lmpath.report.context import ReportContext
from lmpath.report.plots import map_figure, missing_glyphs_ignored
from lmpath.types import GeoRaster, Route, SearchArea, Waypoints


def overview_figure(
    *,
    area: SearchArea,
    heatmap: GeoRaster | None = None,
    image: GeoRaster | None = None,
    waypoints: Waypoints | None = None,
    route: Route | None = None,
    title: str = "",
    attribution: str | None = None,
) -> Figure:
    """Image, heatmap, fence, no-fly zones, waypoints (size ~ p), route with its order, launch."""
    ctx = ReportContext(
        title=title or "lmpath search mission",
        crs=area.frame.crs,
        image=image,
        heatmap=heatmap,
        fence=area.fence,
        no_fly=tuple(area.no_fly),
        launch_xy=area.launch_xy,
        waypoints_xy=None if waypoints is None else waypoints.xy,
        waypoints_p=None if waypoints is None else waypoints.p,
        route_path_xy=None if route is None else route.path_xy,
        route_is_waypoint=None if route is None else route.path_is_waypoint,
        route_planner="" if route is None else route.planner,
    )
    fig = map_figure(ctx)
    if title:
        fig.axes[0].set_title(title)
    if attribution:  # imagery and map credits (OSM data: "© OpenStreetMap contributors")
        fig.text(0.99, 0.005, attribution, ha="right", va="bottom", fontsize=7, color="0.3")
    return fig


def write_overview(
    path: str | Path,
    *,
    area: SearchArea,
    heatmap: GeoRaster | None = None,
    image: GeoRaster | None = None,
    waypoints: Waypoints | None = None,
    route: Route | None = None,
    title: str = "",
    attribution: str | None = None,
    missions: list[tuple[int, Route]] | None = None,
) -> Path:
    """Render :func:`overview_figure` to a PNG, atomically.

    ``missions`` (drone number, route) draws each fleet mission instead of ``route``, one colour
    per drone.
    """
    fig = overview_figure(
        area=area,
        heatmap=heatmap,
        image=image,
        waypoints=waypoints,
        route=None if missions else route,
        title=title,
        attribution=attribution,
    )
    if missions:
        draw_missions(fig.axes[0], missions)
    with atomic_path(path) as tmp, missing_glyphs_ignored():
        fig.savefig(tmp, format="png", dpi=110)
    return Path(path)


def draw_missions(ax: Any, missions: list[tuple[int, Route]]) -> None:
    """Each mission's path on ``ax`` (local coordinates), coloured by drone, one legend entry each."""
    colours = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2")
    seen: set[int] = set()
    for uav, r in missions:
        c = colours[(uav - 1) % len(colours)]
        path = r.path_xy
        ax.plot(path[:, 0], path[:, 1], color="white", lw=2.4, alpha=0.9, zorder=2)
        ax.plot(
            path[:, 0], path[:, 1], color=c, lw=1.2, zorder=2,
            label=None if uav in seen else f"uav {uav}",
        )  # fmt: skip
        seen.add(uav)
    ax.legend(loc="upper right", fontsize=8, framealpha=0.85)
