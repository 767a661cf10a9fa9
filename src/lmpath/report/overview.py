"""The mission overview PNG of ``lmpath plan``: the report's map figure, written on its own."""

from __future__ import annotations

from pathlib import Path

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
) -> Path:
    """Render :func:`overview_figure` to a PNG, atomically."""
    fig = overview_figure(
        area=area,
        heatmap=heatmap,
        image=image,
        waypoints=waypoints,
        route=route,
        title=title,
        attribution=attribution,
    )
    with atomic_path(path) as tmp, missing_glyphs_ignored():
        fig.savefig(tmp, format="png", dpi=110)
    return Path(path)
